// Section 3.3.6's region search, used by the planar cut to separate its pieces: simultaneous breadth-first
// searches from the section's far neighbours, beside the attempts on a second thread, and after them
// the section's elements joined on each side by a union-find, which tells the searches that are one
// piece's. The searches stop when at most one runs: the largest piece is what no finished search took.

#include "plane/one_cut.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>
#include <limits>
#include <memory>
#include <string>

#include "common/timing.h"
#include "common/union_find.h"
#include "plane/solids.h"

namespace cut::plane {

using detail::nowMs;

// === Separate, first part, beside the cut of the section (section 3.3.6's searches). Who took each
// triangle (kNear: the section's) and each patch (kNear: those of the components the plane does not
// reach, where no search goes): see Floods. Each far triangle next to the section (a far use: it
// shares an edge with a section triangle) seeds a search of its own; searches that meet merge, so
// each is one connected region away from the plane. None of this depends on the attempts, so it
// runs on a second thread while they do: the searches in turns until those still running are all
// of one class (one solid, one side: the largest piece is among them), then the regions of the
// classes that ended copied when small enough. After the attempts, the section's elements tell
// which regions are one piece, and the searches go on from there (see "Separate, second part").
void OneCut::searchBeside() {
  const double tBegin = nowMs();
  ownership->patches = target.sharedPatches();
  patchOwner.assign(patches.count(), Floods::kFree);
  ownership->nearBase.assign(patches.count(), Ownership::kNone);
  uint32_t nearTriangles = 0;
  for (uint32_t t : s.triangles) {
    uint32_t& base = ownership->nearBase[patches.of[t]];
    if (base == Ownership::kNone) base = nearTriangles, nearTriangles += patches.size(patches.of[t]);
  }
  ownership->owner.assign(nearTriangles, Floods::kFree);
  for (uint32_t t : s.triangles) ownership->triangleOwner(t) = Floods::kNear;
  for (uint32_t c = 0; c < target.components().count; ++c)
    if (!touched[c])
      for (uint32_t k = patches.componentBegin[c]; k < patches.componentBegin[c + 1]; ++k)
        patchOwner[patches.componentPatches[k]] = Floods::kNear;
  std::vector<uint32_t> solidOf(target.components().count, Floods::kFree);
  for (size_t k = 0; k < s.triangles.size(); ++k) {
    const uint32_t t = s.triangles[k];
    for (uint32_t i = 0; i < 3; ++i) {
      const uint32_t o = adjacency.opposite(3 * t + i);
      if (o >= engine::kNonManifold || ownership->of(engine::triangleOf(o)) == Floods::kNear) continue;
      const uint32_t a = s.local[k][i], b = s.local[k][(i + 1) % 3];
      // The far triangle runs the shared edge b -> a; a is beyond rho on its side.
      farUses.push_back({engine::triangleOf(o), edgeKey(a, b), b < a, int8_t(s.dist[a] > 0 ? 1 : -1)});
      uint32_t& solid = solidOf[target.components().ofTriangle[t]];
      if (solid == Floods::kFree) solid = solidOfComponent(target, target.components().ofTriangle[t]);
      classOf.push_back(2 * solid + (farUses.back().side > 0));
    }
  }
  nFar = uint32_t(farUses.size());
  Floods& floods = searches.emplace(adjacency, *ownership, nFar);
  for (uint32_t u = 0; u < nFar; ++u) floods.seed(u, farUses[u].triangle);
  std::vector<uint32_t> ended;
  floods.runByClass(classOf, failed, [&](uint32_t f) { ended.push_back(f); });
  if (failed.load(std::memory_order_relaxed)) return;
  // Copy the regions of the classes that ended: the one still running holds the largest piece, and a
  // class of more than a quarter of the mesh may be one piece, which is left as marks (see below).
  std::vector<uint8_t> classRunning(2 * target.components().count, 0);
  for (uint32_t f = 0; f < nFar; ++f)
    if (floods.running(f)) classRunning[classOf[f]] = 1;
  std::vector<size_t> classSize(2 * target.components().count, 0);
  for (uint32_t f : ended) classSize[classOf[f]] += floods.size(f);
  for (uint32_t f : ended) {
    if (classRunning[classOf[f]] || classSize[classOf[f]] > nt / 4) continue;
    RegionCopy& r = copies.emplace_back();
    r.search = f;
    std::vector<uint32_t> cells;  // below nt a triangle, else nt + patch
    floods.forEachCell(
        f, [&](uint32_t q) { cells.push_back(nt + q); }, [&](uint32_t t) { cells.push_back(t); });
    // Room for the section's elements, which the piece appends (a split section triangle gives at
    // most three and two new vertices; the cap has about as many triangles as the border has vertices).
    copyRegion(mesh, patches, cells, 5 * s.triangles.size(), s.nInput + 2 * s.triangles.size(), copyId, r);
  }
  besideMs = nowMs() - tBegin;
}

Tri OneCut::capFor(uint32_t c, int8_t sd) const {
  const SectionCut& sc = *cutSection;
  return (sd > 0) != insideOut ? Tri{sc.cap[c][0], sc.cap[c][2], sc.cap[c][1]} : sc.cap[c];
}

void OneCut::groupElements() {
  // === Separate, second part. Section elements are the local elements and the cap triangles once per
  // side, and the far uses (whose searches ran beside the attempts); a union-find joins those that
  // share an edge on the same side. Checking that each section edge has two uses of opposite direction
  // per side shows the pieces are closed and oriented (the far region inherits that from the input).
  SectionCut& sc = *cutSection;
  const std::vector<Vec3>& positions = s.positions;
  Floods& floods = *searches;
  nLocal = uint32_t(sc.tris.size()), nCap = uint32_t(sc.cap.size());
  capBase = nLocal, farBase = nLocal + 2 * nCap;  // cap above, cap below, then far uses
  // The cap faces out of each part: the above part's cap faces -n, the below part's +n (capSection gives
  // +n), or the other way round when the whole input is inside out (negative volume).
  insideOut = target.volume() < 0;
  struct Use {
    uint32_t element;
    int8_t side;
    bool forward;  // runs the edge from its smaller vertex to its larger
  };
  // Sorted by edge below: no allocation per edge. Written through a pointer (appends took twice as long).
  std::vector<std::pair<uint64_t, Use>> uses(3 * (size_t(nLocal) + 2 * nCap) + nFar);
  std::pair<uint64_t, Use>* use = uses.data();
  auto addUses = [&](const Tri& t, uint32_t element, int8_t sd) {
    for (int i = 0; i < 3; ++i) *use++ = {edgeKey(t[i], t[(i + 1) % 3]), {element, sd, t[i] < t[(i + 1) % 3]}};
  };
  for (uint32_t e = 0; e < nLocal; ++e) addUses(sc.tris[e], e, sc.side[e]);
  for (uint32_t c = 0; c < nCap; ++c) {
    addUses(capFor(c, 1), capBase + c, 1);
    addUses(capFor(c, -1), capBase + nCap + c, -1);
  }
  for (uint32_t u = 0; u < nFar; ++u) *use++ = {farUses[u].edge, {farBase + u, farUses[u].side, farUses[u].forward}};
  nElements = farBase + nFar;
  detail::UnionFind elements(nElements);  // a group's root is its smallest element
  sortByEdge(uses, positions.size());
  for (size_t begin = 0; begin < uses.size();) {
    const uint64_t key = uses[begin].first;
    size_t end = begin;
    while (end < uses.size() && uses[end].first == key) ++end;
    // Per side (0 below, 1 above): the uses, those running the edge forward, and the first element,
    // which the others of that side join.
    int count[2] = {0, 0}, forward[2] = {0, 0};
    uint32_t firstOf[2] = {Floods::kFree, Floods::kFree};
    for (size_t i = begin; i < end; ++i) {
      const Use& u = uses[i].second;
      const int k = u.side > 0;
      ++count[k], forward[k] += u.forward;
      if (firstOf[k] == Floods::kFree)
        firstOf[k] = u.element;
      else
        elements.unite(firstOf[k], u.element);
    }
    begin = end;
    if (!capped) continue;
    for (int k = 0; k < 2; ++k) {
      if (count[k] != 0 && (count[k] != 2 || forward[k] != 1)) {
        settled.wait(false, std::memory_order_acquire);  // the vertex may be a split point being moved
        const Vec3& p = positions[key >> 32];
        throw CutError("the cut would leave a piece that is not a closed, oriented solid near (" + std::to_string(p.x) +
                       ", " + std::to_string(p.y) + ", " + std::to_string(p.z) + "); move the plane by more than rho");
      }
    }
  }
  // The groups: elements joined through the section on one side (far uses are elements too).
  groupOf.resize(nElements);
  std::vector<uint32_t> groupIndex(nElements, Floods::kFree);
  for (uint32_t e = 0; e < nElements; ++e) {
    uint32_t& g = groupIndex[elements.find(e)];
    if (g == Floods::kFree) {
      g = uint32_t(groupSide.size());
      const uint32_t first = elements.find(e);  // the group's smallest element: local, cap above, cap below or far
      groupSide.push_back(first < nLocal
                              ? sc.side[first]
                              : (first < capBase + nCap ? 1 : (first < farBase ? -1 : farUses[first - farBase].side)));
    }
    groupOf[e] = g;
  }
  // The searches of each group are one (its far regions are one piece's), and go on in turns until
  // at most one is still running, the largest piece's.
  searchOfGroup.assign(groupSide.size(), Floods::kFree);  // one of its far uses
  for (uint32_t u = 0; u < nFar; ++u) {
    uint32_t& first = searchOfGroup[groupOf[farBase + u]];
    if (first == Floods::kFree)
      first = u;
    else
      floods.join(first, u);
  }
  largest = floods.run();
  report.diagnostics.searchedTriangles = floods.searched();
  tFlood = nowMs();
}

}  // namespace cut::plane
