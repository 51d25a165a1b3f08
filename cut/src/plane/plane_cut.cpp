
#include "cut/plane_cut.h"

#include <exception>

#include "common/timing.h"
#include "cut/section_cap.h"
#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"
#include "plane/attempt.h"
#include "plane/clean_vertices.h"
#include "plane/copy_region.h"
#include "plane/id_map.h"
#include "plane/marked_piece.h"
#include "plane/near_input.h"
#include "plane/places_on_edge.h"
#include "plane/section.h"
#include "plane/separate.h"
#include "plane/settle_split_points.h"
#include "plane/solids.h"
#include "run_both.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <optional>
#include <string>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

namespace cut::plane {

using detail::nowMs;

using detail::runBoth;
using engine::triangleMinAngleTan;


// One cut of target, with the input vertices alsoReleased (within rho of the plane) cut as above or below
// from the first attempt. Names in toRelease the input vertices on the plane whose release may free a
// split point near them that no place held (Settling::stuckAt).
PlaneCutResult cutOnce(const CutTarget& target, const Plane& plane, const PlaneCutParams& params,
                       const std::vector<uint32_t>& alsoReleased, std::vector<uint32_t>& toRelease) {
  const double t0 = nowMs();
  const TriMesh& mesh = target.mesh();
  const engine::MeshAdjacency& adjacency = target.adjacency();
  if (!(params.rho > 0.0) || !std::isfinite(params.rho)) throw CutError("rho must be a positive number of mm");
  const double normalLength = glm::length(plane.normal);
  if (!(normalLength > 0.0) || !std::isfinite(normalLength) || !std::isfinite(glm::dot(plane.point, plane.point)))
    throw CutError("the plane needs a finite point and a non-zero normal");
  if (mesh.empty()) throw CutError("the mesh is empty");
  const Vec3 n = plane.normal / normalLength;
  const double offset = glm::dot(n, plane.point), rho = params.rho;
  if (adjacency.nNonManifoldEdges() > 0)
    throw CutError("the mesh has " + std::to_string(adjacency.nNonManifoldEdges()) +
                   " non-manifold edges; repair it first (skullcut repair)");
  if (!adjacency.isConsistentlyOriented())
    throw CutError("the mesh is not consistently oriented; repair it first (skullcut repair)");
  const bool capped = adjacency.isClosed() && !params.open;
  const uint32_t nv = uint32_t(mesh.nVertices()), nt = uint32_t(mesh.nTriangles());
  auto distanceOf = [&](uint32_t v) { return glm::dot(n, mesh.positions[v]) - offset; };

  // === Find the section: the triangles within rho of the plane (a corner within rho, or corners on
  // both sides), through the tree when the target has one, and their vertices.
  Section s;
  InputVerticesNear inputNear(target, rho);
  if (target.tree()) {
    s.triangles = target.tree()->trianglesNearPlane(n, offset, rho);
    std::sort(s.triangles.begin(), s.triangles.end());
  } else {
    std::vector<double> d(nv);
    for (uint32_t v = 0; v < nv; ++v) d[v] = distanceOf(v);
    inputNear.keepNearPlane(d);
    for (uint32_t t = 0; t < nt; ++t) {
      const Tri& tri = mesh.triangles[t];
      const double a = d[tri[0]], b = d[tri[1]], c = d[tri[2]];
      if (!((a > rho && b > rho && c > rho) || (a < -rho && b < -rho && c < -rho))) s.triangles.push_back(t);
    }
  }
  thread_local IdMap localOf;
  localOf.begin(nv);
  s.local.reserve(s.triangles.size());
  for (uint32_t t : s.triangles) {
    Tri l;
    for (int i = 0; i < 3; ++i) {
      const uint32_t v = mesh.triangles[t][i];
      if (!localOf.has(v)) {
        localOf.set(v, uint32_t(s.globalOf.size()));
        s.globalOf.push_back(v);
        s.dist.push_back(distanceOf(v));
        s.positions.push_back(mesh.positions[v]);
      }
      l[i] = localOf.get(v);
    }
    s.local.push_back(l);
  }
  s.nInput = uint32_t(s.globalOf.size());
  s.sideByArea.assign(s.triangles.size(), 0);
  // Components the plane does not reach lie wholly beyond rho on one side: a piece each.
  std::vector<uint8_t> touched(target.components().count, 0);
  for (uint32_t t : s.triangles) touched[target.components().ofTriangle[t]] = 1;
  std::vector<int8_t> componentSide(target.components().count, 0);
  size_t nAbove = 0, nBelow = 0;
  for (uint32_t c = 0; c < target.components().count; ++c) {
    if (touched[c]) continue;
    componentSide[c] = distanceOf(mesh.triangles[target.componentTriangles(c)[0]][0]) > 0 ? 1 : -1;
    (componentSide[c] > 0 ? nAbove : nBelow) += 1;
  }
  for (double d : s.dist) nAbove += d > rho, nBelow += d < -rho;
  if (nAbove == 0 || nBelow == 0)
    throw CutError(std::string("the plane misses the mesh: every vertex is ") + (nAbove ? "above" : "below") +
                   " it or within rho of it");
  const double tFound = nowMs();

  // === Separate, first part, beside the cut of the section (section 3.3.6's searches). Who took each
  // triangle (kNear: the section's) and each patch (kNear: those of the components the plane does not
  // reach, where no search goes): see Floods. Each far triangle next to the section (a far use: it
  // shares an edge with a section triangle) seeds a search of its own; searches that meet merge, so
  // each is one connected region away from the plane. None of this depends on the attempts, so it
  // runs on a second thread while they do: the searches in turns until those still running are all
  // of one class (one solid, one side: the largest piece is among them), then the regions of the
  // classes that ended copied when small enough. After the attempts, the section's elements tell
  // which regions are one piece, and the searches go on from there (see "Separate, second part").
  const CutTarget::Patches& patches = target.patches();
  const auto ownership = std::make_shared<Ownership>();
  std::vector<uint32_t>& patchOwner = ownership->patchOwner;
  struct FarUse {
    uint32_t triangle;  // the far triangle
    uint64_t edge;      // the edge it shares with the section triangle, in local ids
    bool forward;       // the far triangle runs it from its smaller vertex to its larger
    int8_t side;
  };
  std::vector<FarUse> farUses;
  std::vector<uint32_t> classOf;  // per far use: 2 solid + (above)
  uint32_t nFar = 0;
  std::optional<Floods> searches;  // made on the second thread
  std::vector<RegionCopy> copies;
  thread_local IdMap regionId;  // this thread's, lent to the other while the attempts run
  IdMap& copyId = regionId;
  std::atomic<bool> failed{false};  // the attempts threw: the searches beside stop
  double besideMs = 0.0;
  auto searchBeside = [&] {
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
  };

  // === Cut the section. A few attempts at most: each releases, per crossing, a vertex whose tilt made
  // the cap cross the surface (up to six rounds, as one vertex per crossing may take more than the four
  // that sufficed when every corner went). Should the section still fold within rho (its border crossing
  // itself once projected, or the cap still crossing the surface), the last attempt releases every
  // vertex off the plane: the border then runs through points on the plane only and cannot fold, at the
  // price of new vertices near input ones, which the report counts.
  PlaneCutResult result;
  PlaneCutReport& report = result.report;
  std::map<std::string, double>& timings = report.timingsMs;
  std::optional<SectionCut> cutSection;
  // Per local input vertex: not snapped to the plane. The clean vertices from the start; nReleased counts
  // the others, released where the cap crossed the surface.
  std::vector<uint8_t> released = cleanVertices(s, rho);
  const size_t nClean = size_t(std::count(released.begin(), released.end(), uint8_t(1)));
  size_t nReleased = 0;
  for (uint32_t v = 0; v < s.nInput && !alsoReleased.empty(); ++v)
    if (!released[v] && s.dist[v] != 0.0 && std::abs(s.dist[v]) <= rho &&
        std::binary_search(alsoReleased.begin(), alsoReleased.end(), s.globalOf[v]))
      released[v] = 1, ++nReleased;
  size_t attempts = 0;
  double tLast = tFound;
  SectionCapper capper(n);
  std::vector<uint8_t> changed;  // per local input vertex: at a vertex released since the last attempt
  bool leftAsItWas = false;      // the last attempt had a crossing that no release changes
  auto run = [&](bool releaseAll, std::vector<uint32_t>& retry) {
    report = PlaneCutReport{};
    tLast = nowMs();
    ++attempts;
    const std::vector<uint8_t>* since = attempts > 1 && !releaseAll && !leftAsItWas ? &changed : nullptr;
    leftAsItWas = false;
    return attempt(s, target, inputNear, n, rho, capped, released, nReleased, releaseAll, capper, since, retry,
                   leftAsItWas, report, timings);
  };
  auto cutTheSection = [&] {
    // The searches beside stop early only when this throws: when and where they stop must not
    // depend on how fast the attempts are, so that a cut gives the same pieces every time.
    struct Failed {
      std::atomic<bool>& flag;
      ~Failed() {
        if (std::uncaught_exceptions() > 0) flag.store(true, std::memory_order_relaxed);
      }
    } guard{failed};
    try {
      for (int round = 0; round < 6 && !cutSection; ++round) {
        std::vector<uint32_t> retry;
        cutSection = run(false, retry);
        if (cutSection) break;
        // Release the vertices the attempt named (one per crossing pair), not their neighbours in the
        // band as well: those that release cleanly already are, and the others would leave more new
        // vertices near input ones.
        // A vertex named that was released already had an edge collapsed on it: that edge is split at a
        // new vertex again (released 2). A vertex may be named twice.
        std::vector<uint32_t> fresh;
        for (uint32_t v : retry)
          if (released[v] == 1) released[v] = 2;
        for (uint32_t v : retry)
          if (!released[v]) released[v] = 1, ++nReleased;
        for (uint32_t v : retry)
          if (std::find(fresh.begin(), fresh.end(), v) == fresh.end()) fresh.push_back(v);
        // What the next attempt changes: the triangles at the vertices released now, and their corners.
        changed.assign(s.nInput, 0);
        for (uint32_t v : fresh) changed[v] = 2;
        for (const Tri& t : s.local)
          if (changed[t[0]] == 2 || changed[t[1]] == 2 || changed[t[2]] == 2)
            for (uint32_t v : t) changed[v] = std::max<uint8_t>(changed[v], 1);
      }
    } catch (const CutError&) {
      // fall through to the last attempt; a plane that misses fails the same way there
    }
    if (!cutSection) {
      std::vector<uint32_t> retry;
      try {
        cutSection = run(true, retry);
      } catch (const CutError& e) {
        // With every vertex off the plane released, the border is the exact section: if it still crosses
        // itself, the surface does.
        if (std::string(e.what()).find("crosses itself") != std::string::npos)
          throw CutError(
              "the section crosses itself: the surface intersects itself at the plane; repair the mesh "
              "first (skullcut repair) or move the plane");
        throw;
      }
      if (!cutSection)
        throw CutError(
            "the cap keeps crossing the surface next to it (the plane grazes it); move the plane by more "
            "than rho");
    }
  };
  runBoth(searchBeside, cutTheSection);
  Floods& floods = *searches;
  SectionCut& sc = *cutSection;
  const std::vector<Vec3>& positions = s.positions;
  const double tCut = nowMs();
  report.rho = rho;
  report.capped = capped;
  report.attempts = attempts;
  report.cleanVertices = nClean;
  report.flatEarsMoved = s.flatEarsMoved;

  // === Measures of what the cut created, on a second thread while this one separates (they read the
  // section's cut only and write report fields of their own).
  double measureMs = 0.0;
  // The split points near input vertices settle first (separate does not read the new vertices' places;
  // the pieces wait for them).
  std::atomic<bool> settled{false};
  double settleMs = 0.0;
  std::vector<Tri> settledCap;  // the cap as settling left it, where it triangulated a fan anew (else empty)
  std::optional<BandVertices> band;
  detail::Beside measuring([&] {
    {
      struct Done {
        std::atomic<bool>& flag;
        ~Done() {
          flag.store(true, std::memory_order_release);
          flag.notify_all();
        }
      } done{settled};
      const double tSettle = nowMs();
      band.emplace(s.positions, s.dist, s.nInput, n, rho);
      if (sc.tilted.empty()) sc.tilted.assign(positions.size(), 0);
      const Settling settling = settleSplitPoints(s.positions, s.nInput, sc.nSplit, sc.newFrom, s.dist, rho, n, sc.tris,
                                                  sc.nearBorder, sc.cap, sc.border, sc.borderSolid, sc.chords,
                                                  inputNear, *band, sc.tilted, sc.offPlane, settledCap);
      report.maxBorderDistance = std::max(report.maxBorderDistance, settling.largestDistance);
      report.settledVertices = sc.offPlane.size();
      report.settledWithNewFan = settling.newFans;
      for (uint32_t c : settling.stuckAt)
        if (!released[c] && s.dist[c] != 0.0) toRelease.push_back(s.globalOf[c]);
      for (uint32_t v = sc.nSplit; v < positions.size(); ++v) sc.offPlane.push_back(v);  // chord midpoints
      settleMs = nowMs() - tSettle;
    }
    const double tMeasure = nowMs();
    // Of the new vertices near input ones, those no cut could keep off input vertices: split points of an
    // edge whose ends lie further than rho from the plane on either side of it, so that it must be split
    // within rho of the plane, where every such point of it lies within rho of an input vertex.
    auto unavoidable = [&](uint32_t v) {
      if (v >= sc.nSplit) return false;  // a chord's midpoint
      const auto [a, b] = sc.newFrom[v - s.nInput];
      const double da = s.dist[a], db = s.dist[b];
      if (!(std::abs(da) > rho && std::abs(db) > rho && (da > 0) != (db > 0))) return false;
      const Vec3 &A = positions[a], &B = positions[b];
      const double lo = std::clamp((rho - da) / (db - da), 0.0, 1.0),
                   hi = std::clamp((-rho - da) / (db - da), 0.0, 1.0);
      const auto corners = [&](auto&& f) { inputNear.forEachNearSegment(A + lo * (B - A), A + hi * (B - A), f); };
      return placesOnEdge(A, B, da, db, rho, 0.5 * (lo + hi), corners)[0] < 0.0;
    };
    // A new vertex on the plane within rho of an input vertex can only be near one within rho of the
    // plane (band); those off the plane (up to rho) may be near input vertices further off it: ask inputNear.
    {
      std::vector<uint8_t> offPlane(positions.size() - s.nInput, 0);
      for (uint32_t v : sc.offPlane) offPlane[v - s.nInput] = 1;
      for (uint32_t v = s.nInput; v < positions.size(); ++v)
        if (offPlane[v - s.nInput] ? inputNear.any(positions[v]) : band->any(positions[v])) {
          ++report.newVerticesNearInput;
          report.unavoidablyNearInput += unavoidable(v);
        }
    }
    report.newTriangles = size_t(std::count(sc.isNew.begin(), sc.isNew.end(), char(1)));
    double shortest = 1e300, smallestTan = std::numeric_limits<double>::infinity();
    auto measure = [&](const Tri& t, bool capTriangle) {
      const Vec3 &a = positions[t[0]], &b = positions[t[1]], &c = positions[t[2]];
      smallestTan = std::min(smallestTan, triangleMinAngleTan(a, b, c));
      for (int i = 0; i < 3; ++i) {
        const uint32_t u = t[i], w = t[(i + 1) % 3];
        if (capTriangle || u >= s.nInput || w >= s.nInput)
          shortest = std::min(shortest, glm::length(positions[u] - positions[w]));
      }
    };
    for (size_t t = 0; t < sc.tris.size(); ++t)
      if (sc.isNew[t]) measure(sc.tris[t], false);
    for (const Tri& c : settledCap.empty() ? sc.cap : settledCap) {
      measure(c, true);
      report.capArea +=
          0.5 * glm::length(glm::cross(positions[c[1]] - positions[c[0]], positions[c[2]] - positions[c[0]]));
    }
    report.shortestNewEdge = shortest < 1e300 ? shortest : 0.0;
    report.smallestNewAngleDeg = std::isinf(smallestTan) ? 180.0 : std::atan(smallestTan) * 180.0 / M_PI;
    report.inputVolume = target.volume();
    report.inputArea = target.area();
    measureMs = nowMs() - tMeasure;
  });

  // === Separate, second part. Section elements are the local elements and the cap triangles once per
  // side, and the far uses (whose searches ran beside the attempts); a union-find joins those that
  // share an edge on the same side. Checking that each section edge has two uses of opposite direction
  // per side shows the pieces are closed and oriented (the far region inherits that from the input).
  const uint32_t nLocal = uint32_t(sc.tris.size()), nCap = uint32_t(sc.cap.size());
  const uint32_t capBase = nLocal, farBase = nLocal + 2 * nCap;  // cap above, cap below, then far uses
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
  // The cap faces out of each part: the above part's cap faces -n, the below part's +n (capSection gives
  // +n), or the other way round when the whole input is inside out (negative volume).
  const bool insideOut = target.volume() < 0;
  auto capFor = [&](uint32_t c, int8_t sd) {
    return (sd > 0) != insideOut ? Tri{sc.cap[c][0], sc.cap[c][2], sc.cap[c][1]} : sc.cap[c];
  };
  for (uint32_t c = 0; c < nCap; ++c) {
    addUses(capFor(c, 1), capBase + c, 1);
    addUses(capFor(c, -1), capBase + nCap + c, -1);
  }
  for (uint32_t u = 0; u < nFar; ++u) *use++ = {farUses[u].edge, {farBase + u, farUses[u].side, farUses[u].forward}};
  const uint32_t nElements = farBase + nFar;
  std::vector<uint32_t> root(nElements);
  std::iota(root.begin(), root.end(), 0u);
  auto find = [&](uint32_t x) {
    while (root[x] != x) x = root[x] = root[root[x]];
    return x;
  };
  auto unite = [&](uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) root[std::max(a, b)] = std::min(a, b);
  };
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
        unite(firstOf[k], u.element);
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
  std::vector<uint32_t> groupOf(nElements);
  std::vector<uint32_t> groupIndex(nElements, Floods::kFree);
  std::vector<int8_t> groupSide;
  for (uint32_t e = 0; e < nElements; ++e) {
    uint32_t& g = groupIndex[find(e)];
    if (g == Floods::kFree) {
      g = uint32_t(groupSide.size());
      const uint32_t first = find(e);  // the group's smallest element: local, cap above, cap below or far
      groupSide.push_back(first < nLocal
                              ? sc.side[first]
                              : (first < capBase + nCap ? 1 : (first < farBase ? -1 : farUses[first - farBase].side)));
    }
    groupOf[e] = g;
  }
  // The searches of each group are one (its far regions are one piece's), and go on in turns until
  // at most one is still running, the largest piece's.
  std::vector<uint32_t> searchOfGroup(groupSide.size(), Floods::kFree);  // one of its far uses
  for (uint32_t u = 0; u < nFar; ++u) {
    uint32_t& first = searchOfGroup[groupOf[farBase + u]];
    if (first == Floods::kFree)
      first = u;
    else
      floods.join(first, u);
  }
  const uint32_t largest = floods.run();
  report.searchedTriangles = floods.searched();
  const double tFlood = nowMs();

  settled.wait(false, std::memory_order_acquire);
  if (!settledCap.empty()) sc.cap = settledCap;  // separate read the cap as the attempt left it
  // === The pieces: one per search, and one per component the plane does not reach. The largest, and
  // any other that is a large part of the input, stay marks on the input (MarkedPiece) until their
  // mesh is first asked for; the others are copied here, vertices renumbered in order of first use.
  auto globalId = [&](uint32_t l) { return l < s.nInput ? s.globalOf[l] : nv + (l - s.nInput); };
  auto positionOf = [&](uint32_t g) -> const Vec3& {
    return g < nv ? mesh.positions[g] : positions[s.nInput + g - nv];
  };
  std::vector<PlaneCutPiece> pieces;
  std::vector<size_t> pieceTriangles;                                   // per piece, without compacting the largest
  std::vector<uint32_t> pieceOfSearch(nFar, Floods::kFree);             // per search (a root)
  std::vector<uint32_t> pieceOfGroup(groupSide.size(), Floods::kFree);  // per group without a search
  std::vector<std::vector<uint32_t>> sectionElements;                   // per piece: local and cap elements
  std::vector<std::shared_ptr<MarkedPiece>> deferredOf;                 // per piece left as marks: the marks
  auto newPiece = [&](bool above) {
    deferredOf.emplace_back();
    pieces.emplace_back().side = above ? Side::Above : Side::Below;
    pieces.back().storage = std::make_shared<PlaneCutPiece::Storage>();
    sectionElements.emplace_back();
    pieceTriangles.push_back(0);
    return uint32_t(pieces.size() - 1);
  };
  auto pieceOf = [&](uint32_t group) {
    const uint32_t search = searchOfGroup[group];
    uint32_t& p = search == Floods::kFree ? pieceOfGroup[group] : pieceOfSearch[floods.find(search)];
    if (p == Floods::kFree) p = newPiece(groupSide[group] > 0);
    return p;
  };
  for (uint32_t e = 0; e < farBase; ++e) sectionElements[pieceOf(groupOf[e])].push_back(e);
  for (uint32_t e = farBase; e < nElements; ++e) pieceOf(groupOf[e]);
  // An element as a triangle of input ids (new vertices from nv on) and its parent.
  auto sectionTriangle = [&](uint32_t e, uint32_t& from) {
    const bool local = e < nLocal;
    const uint32_t c = e - capBase < nCap ? e - capBase : e - capBase - nCap;
    const Tri t = local ? sc.tris[e] : capFor(c, e - capBase < nCap ? 1 : -1);
    from = local ? sc.parent[e] : kCapTriangle;
    return Tri{globalId(t[0]), globalId(t[1]), globalId(t[2])};
  };
  // Copies of triangles into piece p, its vertices numbered in order of first use: every add to one
  // piece comes between two calls of startPiece (one piece at a time).
  thread_local IdMap newId;
  auto startPiece = [&] { newId.begin(nv + (positions.size() - s.nInput)); };
  auto add = [&](uint32_t p, Tri t, uint32_t from) {
    PlaneCutPiece::Storage& piece = *pieces[p].storage;
    for (uint32_t& v : t) {
      if (!newId.has(v)) {
        newId.set(v, uint32_t(piece.mesh.positions.size()));
        piece.mesh.positions.push_back(positionOf(v));
      }
      v = newId.get(v);
    }
    piece.mesh.triangles.push_back(t);
    piece.parent.push_back(from);
  };
  const uint32_t largestPiece = largest == Floods::kFree ? Floods::kFree : pieceOfSearch[floods.find(largest)];
  std::vector<uint32_t> searchRoot(nFar);  // found once: find() compresses paths
  for (uint32_t f = 0; f < nFar; ++f) searchRoot[f] = floods.find(f);
  // Components the plane does not reach: a solid is a piece of its own; a cavity (capped cuts) goes
  // into the piece around it, below, and is a piece of its own only when none holds it.
  std::vector<uint32_t> untouchedSolid, untouchedCavity;
  for (uint32_t c = 0; c < target.components().count; ++c)
    if (!touched[c]) (capped && target.componentVolume(c) < 0 ? untouchedCavity : untouchedSolid).push_back(c);
  const uint32_t firstUntouched = uint32_t(pieces.size());
  for (uint32_t c : untouchedSolid) newPiece(componentSide[c] > 0);
  // Piece p as marks on the input (see MarkedPiece).
  const auto newPositions = std::make_shared<const std::vector<Vec3>>(positions.begin() + s.nInput, positions.end());
  auto marked = [&](uint32_t p, bool keepFree) {
    MarkedPiece m;
    m.mesh = &mesh;
    m.nInputVertices = nv;
    m.saddle = sc.saddle;
    m.ownership = ownership;
    m.keepFree = keepFree;
    m.newPositions = newPositions;
    m.keepSearch.resize(nFar);
    for (uint32_t f = 0; f < nFar; ++f) m.keepSearch[f] = pieceOfSearch[searchRoot[f]] == p;
    for (uint32_t e : sectionElements[p]) {
      uint32_t from;
      m.section.push_back(sectionTriangle(e, from));
      m.sectionParent.push_back(from);
    }
    return m;
  };
  // Piece p left as marks, compacted when its mesh is asked for.
  auto defer = [&](uint32_t p, MarkedPiece&& m) {
    const auto d = deferredOf[p] = std::make_shared<MarkedPiece>(std::move(m));
    PlaneCutPiece::Storage& storage = *pieces[p].storage;
    storage.made.store(false);
    storage.make = [d](PlaneCutPiece::Storage& into) { d->compact(into); };
  };
  std::vector<Aabb> markBox(pieces.size());  // of the pieces left as marks but the largest
  // The other pieces with their volumes (the largest's is the input's less theirs: the pieces
  // partition the solid), so that no pass goes over the largest piece. One that is a large part of the
  // input is left as marks, like the largest.
  size_t othersFar = 0;
  for (uint32_t f = 0; f < nFar; ++f)
    if (searchRoot[f] == f && pieceOfSearch[f] != largestPiece) othersFar += floods.size(f);
  for (uint32_t p = 0; p < pieces.size(); ++p) {
    if (p == largestPiece) continue;
    PlaneCutPiece::Storage& piece = *pieces[p].storage;
    startPiece();
    double knownVolume = std::nan("");  // from the copies made beside the attempts
    if (p >= firstUntouched) {
      for (uint32_t t : target.componentTriangles(untouchedSolid[p - firstUntouched])) add(p, mesh.triangles[t], t);
    } else {
      size_t far = 0;
      for (uint32_t f = 0; f < nFar; ++f)
        if (searchRoot[f] == f && pieceOfSearch[f] == p) far += floods.size(f);
      if (far > nt / 4) {  // left as marks too, its volume and box from the patches
        double sixVolume = 0.0;
        auto addTriangle = [&](const Tri& t) {
          sixVolume += glm::dot(positionOf(t[0]), glm::cross(positionOf(t[1]), positionOf(t[2])));
          for (uint32_t v : t) markBox[p].extend(positionOf(v));
        };
        for (uint32_t f = 0; f < nFar; ++f)
          if (searchRoot[f] == f && pieceOfSearch[f] == p)
            floods.forEachCell(
                f,
                [&](uint32_t q) {
                  sixVolume += patches.sixVolume[q];
                  markBox[p].extend(patches.bounds[q]);
                },
                [&](uint32_t t) { addTriangle(mesh.triangles[t]); });
        defer(p, marked(p, false));
        for (const Tri& t : deferredOf[p]->section) addTriangle(t);
        pieces[p].volume = sixVolume / 6.0;
        pieceTriangles[p] = far + deferredOf[p]->section.size();
        continue;
      }
      // Its far triangles: the regions copied beside the attempts when they are all of them (the first
      // taken over as it is, the others renumbered into it), else copied now.
      std::vector<RegionCopy*> copied;
      size_t copiedTriangles = 0;
      for (RegionCopy& r : copies)
        if (pieceOfSearch[searchRoot[r.search]] == p) copied.push_back(&r), copiedTriangles += r.mesh.nTriangles();
      const bool fromCopies = !copied.empty() && copiedTriangles == far;
      if (fromCopies) {
        knownVolume = 0.0;
        for (RegionCopy* r : copied) {
          knownVolume += r->volume;
          if (piece.mesh.positions.empty()) {
            for (uint32_t j = 0; j < r->globalOf.size(); ++j) newId.set(r->globalOf[j], j);
            piece.mesh = std::move(r->mesh);
            piece.parent = std::move(r->parent);
            continue;
          }
          std::vector<uint32_t> remap(r->globalOf.size());
          for (uint32_t j = 0; j < r->globalOf.size(); ++j) {
            const uint32_t g = r->globalOf[j];
            if (!newId.has(g)) {
              newId.set(g, uint32_t(piece.mesh.positions.size()));
              piece.mesh.positions.push_back(r->mesh.positions[j]);
            }
            remap[j] = newId.get(g);
          }
          for (const Tri& t : r->mesh.triangles)
            piece.mesh.triangles.push_back({remap[t[0]], remap[t[1]], remap[t[2]]});
          piece.parent.insert(piece.parent.end(), r->parent.begin(), r->parent.end());
        }
      } else {
        for (uint32_t f = 0; f < nFar; ++f) {
          if (searchRoot[f] != f || pieceOfSearch[f] != p) continue;
          piece.mesh.triangles.reserve(floods.size(f) + sectionElements[p].size());
          floods.forEachTaken(f, [&](uint32_t t) { add(p, mesh.triangles[t], t); });
        }
      }
      const size_t farTriangles = piece.mesh.nTriangles();
      for (uint32_t e : sectionElements[p]) {
        uint32_t from;
        const Tri t = sectionTriangle(e, from);
        add(p, t, from);
      }
      if (fromCopies) knownVolume += engine::signedVolume(piece.mesh, farTriangles, piece.mesh.nTriangles());
    }
    if (sc.saddle) engine::splitNonManifoldVertices(piece.mesh);  // one copy of a saddle vertex per fan
    pieces[p].volume = std::isnan(knownVolume) ? engine::signedVolume(piece.mesh) : knownVolume;
    pieceTriangles[p] = piece.mesh.nTriangles();
  }
  // The largest piece: what to copy once asked for. Its triangles are the far ones of the components
  // the plane reaches that no finished search took, and its section elements.
  if (largestPiece != Floods::kFree) {
    defer(largestPiece, marked(largestPiece, true));
    const MarkedPiece& d = *deferredOf[largestPiece];
    size_t touchedTriangles = 0;
    for (uint32_t c = 0; c < target.components().count; ++c)
      if (touched[c]) touchedTriangles += target.componentTriangles(c).size();
    pieceTriangles[largestPiece] = touchedTriangles - s.triangles.size() - othersFar + d.section.size();
    double othersVolume = 0.0;
    for (uint32_t p = 0; p < pieces.size(); ++p)
      if (p != largestPiece) othersVolume += pieces[p].volume;
    for (uint32_t c : untouchedCavity) othersVolume += target.componentVolume(c);
    pieces[largestPiece].volume = target.volume() - othersVolume;
  }
  const double tBuilt = nowMs();

  // === Cavities: a piece of negative volume (the inside of a bone's inner table, an air cell) that no
  // longer touches its solid after the cut belongs to the smallest positive piece on its side that
  // encloses it, so every piece is a solid. When one positive piece on its side has a box holding the
  // cavity's box, that is the one (a valid solid nests every cavity in a solid); when several do, the
  // parity of a ray through each (O(#T) of the candidate) decides. The largest piece's box is taken as
  // that of the components the plane reaches (it holds the piece's); a cavity the plane does not reach
  // goes into it without a copy (its patches are marked kKept).
  if (capped) {
    Aabb largestBox;
    for (uint32_t c = 0; c < target.components().count; ++c)
      if (touched[c]) largestBox.extend(target.componentBounds(c));
    auto boxOf = [&](uint32_t p) {
      return p == largestPiece ? largestBox : (deferredOf[p] ? markBox[p] : pieces[p].storage->mesh.bounds());
    };
    std::vector<Aabb> boxes(pieces.size());
    for (uint32_t p = 0; p < pieces.size(); ++p) boxes[p] = boxOf(p);
    auto holds = [](const Aabb& outer, const Aabb& inner) {
      return glm::all(glm::lessThanEqual(outer.lo, inner.lo)) && glm::all(glm::greaterThanEqual(outer.hi, inner.hi));
    };
    // The piece a cavity (box, side, a point of it) goes into, or kFree.
    auto home = [&](const Aabb& box, Side sd, const Vec3& p, uint32_t self) {
      std::vector<uint32_t> candidates;
      for (uint32_t o = 0; o < pieces.size(); ++o)
        if (o != self && pieces[o].volume > 0.0 && pieces[o].side == sd && holds(boxes[o], box))
          candidates.push_back(o);
      if (candidates.size() == 1) return candidates[0];
      uint32_t best = Floods::kFree;
      for (uint32_t o : candidates) {
        if (best != Floods::kFree && pieces[o].volume >= pieces[best].volume) continue;
        if (insideByParity(pieces[o].mesh(), p)) best = o;  // compacts the largest piece if it is a candidate
      }
      return best;
    };
    auto append = [&](uint32_t into, const PlaneCutPiece::Storage& from) {
      const bool intoMarks = deferredOf[into] && pieces[into].sharesInput();
      TriMesh& m = intoMarks ? deferredOf[into]->extra : pieces[into].storage->mesh;
      std::vector<uint32_t>& parent = intoMarks ? deferredOf[into]->extraParent : pieces[into].storage->parent;
      const uint32_t base = uint32_t(m.positions.size());
      m.positions.insert(m.positions.end(), from.mesh.positions.begin(), from.mesh.positions.end());
      for (const Tri& t : from.mesh.triangles) m.triangles.push_back({base + t[0], base + t[1], base + t[2]});
      parent.insert(parent.end(), from.parent.begin(), from.parent.end());
      pieceTriangles[into] += from.mesh.nTriangles();
    };
    // Cavities the plane does not reach.
    for (uint32_t c : untouchedCavity) {
      const std::span<const uint32_t> triangles = target.componentTriangles(c);
      const Side sd = componentSide[c] > 0 ? Side::Above : Side::Below;
      const uint32_t into =
          home(target.componentBounds(c), sd, mesh.positions[mesh.triangles[triangles[0]][0]], Floods::kFree);
      if (into == largestPiece && pieces[into].sharesInput()) {
        for (uint32_t k = patches.componentBegin[c]; k < patches.componentBegin[c + 1]; ++k)
          patchOwner[patches.componentPatches[k]] = MarkedPiece::kKept;
        pieceTriangles[into] += triangles.size();
        pieces[into].volume += target.componentVolume(c);
        continue;
      }
      const uint32_t p = newPiece(sd == Side::Above);
      boxes.push_back(target.componentBounds(c));
      startPiece();
      for (uint32_t t : triangles) add(p, mesh.triangles[t], t);
      pieces[p].volume = target.componentVolume(c);
      pieceTriangles[p] = triangles.size();
      if (into == Floods::kFree) continue;  // held by no piece: a piece of its own
      append(into, *pieces[p].storage);
      pieces[into].volume += pieces[p].volume;
      pieces[p].storage.reset();
    }
    // Cavities the cut made (pieces of a cavity component the plane reaches).
    for (uint32_t p = 0; p < firstUntouched; ++p) {
      if (!(pieces[p].volume < 0.0) || p == largestPiece) continue;
      pieces[p].mesh();  // compacted, if it was left as marks
      const PlaneCutPiece::Storage& cavity = *pieces[p].storage;
      if (cavity.mesh.positions.empty()) continue;
      const uint32_t into = home(boxes[p], pieces[p].side, cavity.mesh.positions[cavity.mesh.triangles[0][0]], p);
      if (into == Floods::kFree) continue;
      append(into, cavity);
      pieces[into].volume += pieces[p].volume;
      pieces[p].storage.reset();
    }
  }
  std::vector<uint32_t> order;
  for (uint32_t p = 0; p < pieces.size(); ++p)
    if (pieces[p].storage) order.push_back(p);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    if (pieces[a].side != pieces[b].side) return pieces[a].side == Side::Above;
    return pieceTriangles[a] > pieceTriangles[b];
  });
  for (uint32_t p : order) {
    const bool above = pieces[p].side == Side::Above;
    ++(above ? report.piecesAbove : report.piecesBelow);
    (above ? report.volumeAbove : report.volumeBelow) += pieces[p].volume;
    result.pieces.push_back(std::move(pieces[p]));
  }
  const double tPieces = nowMs();

  measuring.join();
  const double tEnd = nowMs();
  timings["find"] = tFound - t0;
  timings["retries"] = tLast - tFound;
  timings["beside"] = besideMs;
  timings["separate"] = tFlood - tCut;
  timings["pieces"] = tBuilt - tFlood;
  timings["cavities"] = tPieces - tBuilt;
  timings["measure"] = measureMs;
  timings["settle"] = settleMs;  // beside separate, before measure
  timings["cut"] = tEnd - t0;
  return result;
}

}  // namespace cut::plane

namespace cut {

using detail::nowMs;
using engine::Tri;
using engine::TriMesh;
using engine::Vec3;
using plane::cutOnce;

PlaneCutResult cutByPlane(const TriMesh& mesh, const Plane& plane, const PlaneCutParams& params) {
  const double t0 = nowMs();
  const CutTarget target(mesh);
  const double prepare = nowMs() - t0;
  PlaneCutResult result = cutByPlane(target, plane, params);
  // The target goes with this call, and the mesh may too (a temporary): no piece may refer to them.
  const double tCompact = nowMs();
  for (const PlaneCutPiece& p : result.pieces) p.mesh();
  result.report.timingsMs["compact"] = nowMs() - tCompact;
  result.report.timingsMs["prepare"] = prepare;  // part of this call's "cut"
  result.report.timingsMs["cut"] += prepare + result.report.timingsMs["compact"];
  return result;
}

PlaneCutResult cutByPlane(const CutTarget& target, const Plane& plane, const PlaneCutParams& params) {
  std::vector<uint32_t> toRelease, none;
  PlaneCutResult first = cutOnce(target, plane, params, {}, toRelease);
  // A split point near an input vertex on the plane, a corner of its triangles, that no place on its edge
  // held: where the second cut, with such corners released, leaves fewer new vertices near input ones,
  // it is the cut (the property test's cuts: one such, on bull.off). Not where every one left is
  // unavoidable: no labels change those.
  if (toRelease.empty() || first.report.newVerticesNearInput == first.report.unavoidablyNearInput) return first;
  std::sort(toRelease.begin(), toRelease.end());
  toRelease.erase(std::unique(toRelease.begin(), toRelease.end()), toRelease.end());
  std::optional<PlaneCutResult> second;
  try {
    second = cutOnce(target, plane, params, toRelease, none);
  } catch (const CutError&) {
    return first;  // the first stands
  }
  PlaneCutResult& kept = second->report.newVerticesNearInput < first.report.newVerticesNearInput ? *second : first;
  kept.report.attempts = first.report.attempts + second->report.attempts;
  kept.report.timingsMs["cut"] = first.report.timingsMs["cut"] + second->report.timingsMs["cut"];
  return std::move(kept);
}

TriMesh mergePieces(const PlaneCutResult& result, Side side) {
  TriMesh merged;
  for (const PlaneCutPiece& p : result.pieces) {
    if (p.side != side) continue;
    const uint32_t base = uint32_t(merged.positions.size());
    merged.positions.insert(merged.positions.end(), p.mesh().positions.begin(), p.mesh().positions.end());
    for (const Tri& t : p.mesh().triangles) merged.triangles.push_back({base + t[0], base + t[1], base + t[2]});
  }
  return merged;
}

}  // namespace cut
