
#include "plane/attempt.h"

#include "cap_check.h"
#include "common/timing.h"
#include "engine/mesh_measures.h"
#include "flat_map.h"
#include "plane/cap_flips.h"
#include "plane/places_on_edge.h"
#include "plane/polygon.h"
#include "plane/solids.h"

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

// Area of the part of triangle (p, with signed distances s) where s > 0: the paper's side rule for
// elements that lie within rho of the plane.
double areaAbove(const Vec3 p[3], const double s[3]) {
  Vec3 poly[4];
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    if (s[i] > 0) poly[n++] = p[i];
    if ((s[i] > 0) != (s[j] > 0)) poly[n++] = p[i] + (s[i] / (s[i] - s[j])) * (p[j] - p[i]);
  }
  double area = 0;
  for (int i = 1; i + 1 < n; ++i) area += 0.5 * glm::length(glm::cross(poly[i] - poly[0], poly[i + 1] - poly[0]));
  return area;
}

// Whether p-b is the Delaunay diagonal of the convex quad p a b q (counter-clockwise, in one plane), so
// that its triangles are p a b and p b q; ties give true. It is when the angles at a and q across it
// add up to at most 180 degrees: sin(angle a + angle q) >= 0, from unnormalised sines (along the quad's
// normal) and cosines, without roots. (Comparing both choices' smallest angles gave the same diagonals
// on the 1M skull's bench planes and took 3.5 times as long: a third of the split.)
bool diagonalFromFirstIsDelaunay(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& q) {
  const Vec3 normal = glm::cross(a - p, b - p) + glm::cross(b - p, q - p);
  const Vec3 ab = b - a, ap = p - a, qp = p - q, qb = b - q;
  const double sineA = glm::dot(glm::cross(ab, ap), normal), cosineA = glm::dot(ab, ap);
  const double sineQ = glm::dot(glm::cross(qp, qb), normal), cosineQ = glm::dot(qp, qb);
  return sineA * cosineQ + cosineA * sineQ >= 0.0;
}

std::optional<SectionCut> attempt(Section& s, const CutTarget& target, const InputVerticesNear& inputNear,
                                  const Vec3& n, double rho, bool capped, const std::vector<uint8_t>& released,
                                  size_t nReleased, bool releaseAll, SectionCapper& capper,
                                  const std::vector<uint8_t>* changed, std::vector<uint32_t>& retry, bool& leftAsItWas,
                                  PlaneCutReport& report, std::map<std::string, double>& timings, int restarts) {
  const double tAttempt = nowMs();
  const engine::Components& inputComponents = target.components();
  SectionCut out;
  report.releasedVertices = nReleased;
  // Counted anew by each attempt, and by a restart of one.
  report.straddlingTriangles = report.collapsedEdges = report.capFlips = report.capRegions = report.chordsFlipped = 0;
  const uint32_t nv = s.nInput;
  std::vector<Vec3>& positions = s.positions;
  const std::vector<double>& dist = s.dist;

  // === Label every section vertex above (+1), below (-1) or on the plane (0).
  std::vector<int8_t> label(nv);
  for (uint32_t v = 0; v < nv; ++v) {
    label[v] = dist[v] > rho ? 1 : (dist[v] < -rho ? -1 : 0);
    if (label[v] == 0 && dist[v] != 0.0 && (releaseAll || released[v])) {
      label[v] = dist[v] > 0 ? 1 : -1;
      report.releasedVertices += !released[v];  // releaseAll
    }
  }
  const double t1 = nowMs();

  // === Split: each edge from above to below once, each straddling triangle into two or three.
  constexpr uint32_t kNoVertex = 0xffffffffu;
  positions.resize(nv);                             // an earlier attempt may have appended to them
  detail::FlatMap<uint64_t, uint32_t> splitVertex;  // at most two split edges per section triangle
  splitVertex.reset(2 * s.triangles.size());
  std::vector<std::pair<uint32_t, uint32_t>> newFrom;  // per new vertex, the edge it splits
  // Per local input vertex: a released vertex that an edge of it is split at, rather than at a new vertex
  // (collapsed on it): the edge has no point within rho of the plane that is rho from both its ends, the
  // split point came within rho of this end, and it may be a border vertex (within rho of the plane, and
  // no crossing of the cap at it made it go back: released 2).
  std::vector<uint8_t> collapsed(nv, 0);
  auto collapsesOn = [&](uint32_t a, uint32_t b, const Vec3& point) {
    auto may = [&](uint32_t v) {
      return !releaseAll && released[v] == 1 && std::abs(dist[v]) <= rho && glm::length(positions[v] - point) < rho;
    };
    if (!may(a) && !may(b)) return kNoVertex;
    const double now = glm::dot(point - positions[a], positions[b] - positions[a]) /
                       glm::dot(positions[b] - positions[a], positions[b] - positions[a]);
    if (placesOnEdge(positions[a], positions[b], dist[a], dist[b], rho, now,
                     [&](auto&& f) { f(positions[a]), f(positions[b]); })[0] >= 0.0)
      return kNoVertex;
    if (!may(b) || (may(a) && std::abs(dist[a]) <= std::abs(dist[b]))) return a;
    return b;
  };
  auto splitPoint = [&](uint32_t a, uint32_t b) {
    const auto [vertex, inserted] = splitVertex.emplace(edgeKey(a, b), uint32_t(positions.size()));
    if (inserted) {
      // The same point from both triangles: interpolate from the vertex of smaller input index.
      const bool aFirst = s.globalOf[a] < s.globalOf[b];
      const uint32_t lo = aFirst ? a : b, hi = aFirst ? b : a;
      const double t = std::clamp(dist[lo] / (dist[lo] - dist[hi]), 0.0, 1.0);
      const Vec3 point = positions[lo] + t * (positions[hi] - positions[lo]);
      if (const uint32_t end = collapsesOn(a, b, point); end != kNoVertex) {
        collapsed[end] = 1, ++report.collapsedEdges;
        return *vertex = end;
      }
      newFrom.emplace_back(a, b);
      positions.push_back(point);
    }
    return *vertex;
  };
  std::vector<Tri>& tris = out.tris;
  std::vector<int8_t>& side = out.side;
  std::vector<uint32_t>& parent = out.parent;
  std::vector<char>& isNew = out.isNew;
  const size_t expected = 2 * s.triangles.size();  // a straddling triangle gives two or three
  tris.reserve(expected), side.reserve(expected), parent.reserve(expected), isNew.reserve(expected);
  auto emit = [&](const Tri& t, int8_t sd, uint32_t from, bool created) {
    tris.push_back(t);
    side.push_back(sd);
    parent.push_back(from);
    isNew.push_back(created);
  };
  // Emits the polygon of corners (split points collapsed on a corner repeat it) as triangles on side sd:
  // none where fewer than three corners are left, the input triangle itself where it is all that is.
  auto emitPart = [&](std::initializer_list<uint32_t> corners, int8_t sd, uint32_t from) {
    uint32_t c[4];
    int m = 0;
    for (uint32_t x : corners)
      if (m == 0 || c[m - 1] != x) c[m++] = x;
    if (m > 1 && c[m - 1] == c[0]) --m;
    if (m == 3) emit({c[0], c[1], c[2]}, sd, from, c[0] >= nv || c[1] >= nv || c[2] >= nv);
    if (m != 4) return;
    // p v1 v2 q with p or q collapsed on the lone corner v0: the other split point lies on the side
    // between its neighbours, and the diagonal starts at it.
    const int k = c[0] < nv ? 3 : 0;
    emit({c[k], c[(k + 1) % 4], c[(k + 2) % 4]}, sd, from, true);
    emit({c[k], c[(k + 2) % 4], c[(k + 3) % 4]}, sd, from, true);
  };
  std::vector<std::pair<uint32_t, uint32_t>> flatElements;  // (element, section triangle) wholly within rho
  for (size_t k = 0; k < s.triangles.size(); ++k) {
    const Tri& tri = s.local[k];
    const uint32_t t = s.triangles[k];
    const int8_t l[3] = {label[tri[0]], label[tri[1]], label[tri[2]]};
    const bool hasAbove = l[0] > 0 || l[1] > 0 || l[2] > 0, hasBelow = l[0] < 0 || l[1] < 0 || l[2] < 0;
    if (!(hasAbove && hasBelow)) {
      int8_t sd = hasAbove ? 1 : -1;
      if (!hasAbove && !hasBelow) {  // within rho of the plane: the side with more of its area
        int8_t& byArea = s.sideByArea[k];
        if (byArea == 0) {
          const Vec3 p[3] = {positions[tri[0]], positions[tri[1]], positions[tri[2]]};
          const double d[3] = {dist[tri[0]], dist[tri[1]], dist[tri[2]]};
          byArea = areaAbove(p, d) >= 0.5 * engine::triangleArea(target.mesh(), t) ? 1 : -1;
        }
        sd = byArea;
      }
      if (!hasAbove && !hasBelow) flatElements.emplace_back(uint32_t(tris.size()), uint32_t(k));
      emit(tri, sd, t, false);
      continue;
    }
    ++report.straddlingTriangles;
    // Rotate so that corner 0 is the one on the plane (one zero) or the lone side (no zero).
    int r = 0;
    const int zeros = (l[0] == 0) + (l[1] == 0) + (l[2] == 0);
    for (int i = 0; i < 3; ++i)
      if (zeros == 1 ? l[i] == 0 : (l[i] != l[(i + 1) % 3] && l[i] != l[(i + 2) % 3])) r = i;
    const uint32_t v0 = tri[r], v1 = tri[(r + 1) % 3], v2 = tri[(r + 2) % 3];
    if (zeros == 1) {
      const uint32_t p = splitPoint(v1, v2);
      if (p < nv) {
        emitPart({v0, v1, p}, label[v1], t), emitPart({v0, p, v2}, label[v2], t);
        continue;
      }
      emit({v0, v1, p}, label[v1], t, true);
      emit({v0, p, v2}, label[v2], t, true);
    } else {
      const uint32_t p = splitPoint(v0, v1), q = splitPoint(v0, v2);
      if (p < nv || q < nv) {
        emitPart({v0, p, q}, label[v0], t), emitPart({p, v1, v2, q}, label[v1], t);
        continue;
      }
      emit({v0, p, q}, label[v0], t, true);
      // The quad p v1 v2 q: its Delaunay diagonal (the one with the larger smallest angle).
      if (diagonalFromFirstIsDelaunay(positions[p], positions[v1], positions[v2], positions[q])) {
        emit({p, v1, v2}, label[v1], t, true);
        emit({p, v2, q}, label[v1], t, true);
      } else {
        emit({p, v1, q}, label[v1], t, true);
        emit({q, v1, v2}, label[v1], t, true);
      }
    }
  }
  report.splitEdges = positions.size() - nv;
  const uint32_t nSplit = uint32_t(positions.size());  // [nv, nSplit): the split points
  const double t2 = nowMs();

  // === The border edges between the sides, chained into loops.
  auto onPlane = [&](uint32_t v) { return v >= nv || label[v] == 0 || collapsed[v]; };
  // An input vertex a later attempt can release: on the plane here, and off it.
  auto releasable = [&](uint32_t v) { return v < nv && dist[v] != 0.0 && std::abs(dist[v]) <= rho && !released[v]; };
  // How many new vertices within rho of v releasing it would make: its edges to vertices on the other
  // side that the plane meets within rho of it, by the labels as they stand (with the vertices chosen
  // for release in this attempt on their sides). (All triangles at v are section triangles.)
  auto nearSplitsOf = [&](uint32_t v) {
    if (s.trianglesBegin.empty()) trianglesAtVertices(s.local, nv, s.trianglesBegin, s.trianglesAt);
    int count = 0;
    for (uint32_t k = s.trianglesBegin[v]; k < s.trianglesBegin[v + 1]; ++k) {
      const Tri& t = s.local[s.trianglesAt[k]];
      const uint32_t w = t[0] == v ? t[1] : (t[1] == v ? t[2] : t[0]);  // each edge at v once
      if (label[w] == 0 || (label[w] > 0) == (dist[v] > 0)) continue;
      count += dist[v] / (dist[v] - dist[w]) * glm::length(positions[w] - positions[v]) < rho;
    }
    return count;
  };
  // Of the given vertices, the releasable one to release, or kNoVertex: the one with the fewest
  // nearSplitsOf, then one of the first nFirst, then the one furthest from the plane (its tilt moves the
  // cap or the surface most).
  auto toRelease = [&](std::initializer_list<uint32_t> vertices, size_t nFirst) {
    uint32_t best = kNoVertex;
    std::tuple<int, bool, double> bestKey;
    size_t k = 0;
    for (uint32_t v : vertices) {
      const bool first = k++ < nFirst;
      if (!releasable(v)) continue;
      const std::tuple<int, bool, double> key{nearSplitsOf(v), !first, -std::abs(dist[v])};
      if (best == kNoVertex || key < bestKey) best = v, bestKey = key;
    }
    return best;
  };
  // Names v for the next attempt to release, and labels it on its side now, so that the choices after it
  // in this attempt count the edges its release makes cross.
  auto release = [&](uint32_t v) {
    retry.push_back(v);
    label[v] = dist[v] > 0 ? 1 : -1;
  };
  // Where a vertex an edge collapsed on is one of the given ones, names it for the next attempt to split
  // its edges at new vertices again (the caller marks it released 2), rather than release another.
  auto uncollapse = [&](std::initializer_list<uint32_t> vertices) {
    for (uint32_t v : vertices)
      if (v < nv && collapsed[v]) {
        if (std::find(retry.begin(), retry.end(), v) == retry.end()) retry.push_back(v);
        return true;
      }
    return false;
  };
  // Every use of an edge between two vertices on the plane, then per edge its uses by each side.
  struct BandUse {
    int8_t side;
    uint32_t from, to, element;  // as the triangle runs the edge; the triangle
  };
  struct EdgeUse {
    uint64_t key = 0;
    int above = 0, below = 0;
    uint32_t from = 0, to = 0;  // as the above triangle runs it
    uint32_t parent = 0;        // the input triangle of the above triangle
  };
  std::vector<std::pair<uint64_t, BandUse>> bandUses;
  std::vector<EdgeUse> bandEdges;
  for (size_t t = 0; t < tris.size(); ++t) {
    const Tri& tri = tris[t];
    if (int(onPlane(tri[0])) + onPlane(tri[1]) + onPlane(tri[2]) < 2) continue;
    for (int i = 0; i < 3; ++i) {
      const uint32_t a = tri[i], b = tri[(i + 1) % 3];
      if (onPlane(a) && onPlane(b)) bandUses.push_back({edgeKey(a, b), {side[t], a, b, uint32_t(t)}});
    }
  }
  sortByEdge(bandUses, positions.size());
  for (size_t i = 0; i < bandUses.size(); ++i) {
    if (i == 0 || bandUses[i].first != bandUses[i - 1].first) bandEdges.push_back({bandUses[i].first});
    EdgeUse& e = bandEdges.back();
    const BandUse& u = bandUses[i].second;
    if (u.side > 0) {
      ++e.above;
      e.from = u.from;
      e.to = u.to;
      e.parent = parent[u.element];
    } else {
      ++e.below;
    }
  }
  // Groups of triangles wholly within rho of the plane that only border edges join to their side
  // (lone groups): where the cap covers such a group, the two make a piece of next to no volume.
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> loneGroups;  // as flatElements
  if (!flatElements.empty()) {
    constexpr uint32_t kNotFlat = 0xffffffffu;
    std::vector<uint32_t> group(tris.size(), kNotFlat);
    for (const auto& [e, k] : flatElements) group[e] = e;
    auto root = [&](uint32_t x) {
      while (group[x] != x) x = group[x] = group[group[x]];
      return x;
    };
    // Anchored: joined on its side to a triangle with a corner off the plane. A flat triangle's edges
    // all have both ends on the plane, so every join of one is through a band edge.
    std::vector<uint8_t> anchored(tris.size(), 0);
    for (size_t i = 0, j = 0; i < bandUses.size(); i = j) {
      while (j < bandUses.size() && bandUses[j].first == bandUses[i].first) ++j;
      for (size_t a = i; a < j; ++a)
        for (size_t b = a + 1; b < j; ++b) {
          const BandUse &x = bandUses[a].second, &y = bandUses[b].second;
          if (x.side != y.side) continue;
          const bool flatX = group[x.element] != kNotFlat, flatY = group[y.element] != kNotFlat;
          if (flatX && flatY)
            group[root(x.element)] = root(y.element);
          else if (flatX)
            anchored[x.element] = 1;
          else if (flatY)
            anchored[y.element] = 1;
        }
    }
    for (const auto& [e, k] : flatElements) anchored[root(e)] |= anchored[e];
    std::map<uint32_t, size_t> indexOf;
    for (const auto& [e, k] : flatElements)
      if (!anchored[root(e)]) {
        auto [it, fresh] = indexOf.emplace(root(e), loneGroups.size());
        if (fresh) loneGroups.emplace_back();
        loneGroups[it->second].emplace_back(e, k);
      }
  }
  // The border: edges between an above and a below triangle, as the above side runs them. Where the
  // plane touches a saddle, a vertex carries two passages of the border; that is allowed (each part
  // gets one copy of the vertex per fan), but every border vertex must be entered as often as it is left.
  std::vector<std::pair<uint32_t, uint32_t>> border;
  std::vector<uint32_t> borderComponent;  // the input component each border edge belongs to
  std::vector<uint32_t> borderVertices;
  std::vector<int> balance(positions.size(), 0);  // out - in
  std::vector<uint8_t> isBorder(positions.size(), 0), outDegree(positions.size(), 0);
  for (const EdgeUse& e : bandEdges) {
    if (e.above != 1 || e.below != 1) continue;
    border.emplace_back(e.from, e.to);
    borderComponent.push_back(inputComponents.ofTriangle[e.parent]);
    for (uint32_t v : {e.from, e.to})
      if (!isBorder[v]) isBorder[v] = 1, borderVertices.push_back(v);
    ++balance[e.from];
    --balance[e.to];
    out.saddle |= ++outDegree[e.from] > 1;
  }
  for (uint32_t v : borderVertices)
    if (balance[v] != 0 && capped)
      throw CutError("a border of the section does not close near (" + std::to_string(positions[v].x) + ", " +
                     std::to_string(positions[v].y) + ", " + std::to_string(positions[v].z) + ")");
  auto onBorder = [&](uint32_t v) { return v < isBorder.size() && isBorder[v]; };

  const double t3 = nowMs();

  // === Cap the section: one triangulation, used by both sides with opposite orientations.
  std::vector<Tri>& cap = out.cap;
  std::vector<uint8_t> capIsNew;
  if (capped && !border.empty()) {
    // One triangulation of the whole section first: nested loops (outer and inner table) are holes and
    // islands of each other. If the loops cross, the input holds several solids that overlap (separate
    // bones of one segmentation): cap each solid on its own, a cavity going with the solid around it.
    try {
      cap = capper.cap(positions, border, &capIsNew);
    } catch (const engine::GeometryError&) {
      capIsNew.clear();
      std::map<uint32_t, std::vector<std::pair<uint32_t, uint32_t>>> bySolid;
      std::map<uint32_t, uint32_t> solidOf;
      for (size_t i = 0; i < border.size(); ++i) {
        auto [it, fresh] = solidOf.emplace(borderComponent[i], 0);
        if (fresh) it->second = solidOfComponent(target, borderComponent[i]);
        bySolid[it->second].push_back(border[i]);
        out.borderSolid.push_back(it->second);
      }
      for (const auto& [id, edges] : bySolid) {
        try {
          const std::vector<Tri> part = capSection(positions, edges, n);
          cap.insert(cap.end(), part.begin(), part.end());
        } catch (const engine::GeometryError& e) {
          // Where the border folds within rho (crossing edges with a vertex off the plane), release
          // one such vertex of each pair and cut again, rather than every vertex off the plane at the
          // last attempt.
          for (const auto& [x, y] : crossingBorderEdges(positions, edges, n)) {
            if (uncollapse({edges[x].first, edges[x].second, edges[y].first, edges[y].second})) continue;
            const uint32_t v = toRelease({edges[x].first, edges[x].second, edges[y].first, edges[y].second}, 4);
            if (v != kNoVertex) release(v);
          }
          if (retry.empty()) throw CutError(std::string(e.what()) + "; move the plane by more than rho");
          leftAsItWas = true;  // no cap to compare the next one with
          return std::nullopt;
        }
      }
    }
  }
  const double tCapped = nowMs();
  auto bandEdgeAt = [&](uint32_t a, uint32_t b) -> const EdgeUse* {  // bandEdges are in key order
    const uint64_t key = edgeKey(a, b);
    const auto it = std::lower_bound(bandEdges.begin(), bandEdges.end(), key,
                                     [](const EdgeUse& e, uint64_t k) { return e.key < k; });
    return it != bandEdges.end() && it->key == key ? &*it : nullptr;
  };
  auto isBandEdge = [&](uint32_t a, uint32_t b) { return bandEdgeAt(a, b) != nullptr; };
  auto isBorderEdge = [&](uint32_t a, uint32_t b) {
    const EdgeUse* e = bandEdgeAt(a, b);
    return e && e->above == 1 && e->below == 1;
  };
  // The section triangles wholly within rho of the plane at the chord a b whose two other edges are
  // border edges (ears of the border), in flatEars: they go to the other side, and the attempt begins
  // again, so that the border runs along the chord instead of around them. True if there was one.
  std::vector<uint32_t> flatEars;
  auto earsAt = [&](uint32_t a, uint32_t b) {
    const size_t before = flatEars.size();
    for (const auto& [e, k] : flatElements)
      for (int i = 0; i < 3; ++i) {
        const uint32_t x = tris[e][i], y = tris[e][(i + 1) % 3], c = tris[e][(i + 2) % 3];
        if (edgeKey(x, y) == edgeKey(a, b) && isBorderEdge(x, c) && isBorderEdge(y, c)) flatEars.push_back(k);
      }
    return flatEars.size() > before;
  };

  // Chords: an edge inside one side whose two ends are both on the border. Where the cap takes the
  // same two vertices as one of its edges, that edge would have three triangles. If the cap's two
  // triangles at it make a convex quad seen along n (or do once a side of the quad is flipped), the cap
  // takes the quad's other diagonal instead (unless that is an edge of the surface or of the cap
  // already); else the chord is split at its midpoint (it stays within rho of the plane, the surface is
  // unchanged), which a chord shorter than 2 rho puts within rho of an input vertex, and a longer one may
  // put near a third corner. The others stay whole, and settling makes no cap edge of them (out.chords).
  // (Flipping only chords shorter than 2 rho left 54 new vertices near input ones over the property
  // test, against 50; flipping no side first, 49 against 38.)
  if (capped) {
    std::vector<uint64_t> chords;
    for (const EdgeUse& e : bandEdges) {
      const uint32_t a = uint32_t(e.key >> 32), b = uint32_t(e.key & 0xffffffffu);
      if (!(e.above == 1 && e.below == 1) && onBorder(a) && onBorder(b)) chords.push_back(e.key);
    }
    std::optional<CapFlips> flips;
    if (!chords.empty()) flips.emplace(cap, positions, n, isBandEdge);
    // Where the chord's quad is not convex (or its other diagonal is taken), flipping one of the quad's
    // sides first may make it so; that flip is undone where the chord's still fails.
    auto flipWithASideFirst = [&](uint32_t a, uint32_t b) {
      std::vector<std::pair<uint32_t, uint32_t>> sides;
      for (uint32_t c : flips->at(a, b))
        for (int i = 0; i < 3; ++i) {
          const uint32_t x = cap[c][i], y = cap[c][(i + 1) % 3];
          if (edgeKey(x, y) != edgeKey(a, b)) sides.emplace_back(x, y);
        }
      for (const auto& [x, y] : sides) {
        const size_t mark = flips->log().size();
        if (!flips->flip(x, y)) continue;
        if (flips->flip(a, b)) return true;
        flips->undoTo(mark);
      }
      return false;
    };
    // Else the polygon of the cap triangles at the chord and up to four rings around them, triangulated
    // anew (largest smallest angle) without an edge of the surface inside it. (Four rings left 23 new
    // vertices near input ones over the property test, two 24, one 30, six 26.)
    std::vector<uint32_t> region;
    auto triangulateAroundChord = [&](uint32_t a, uint32_t b) {
      region = flips->at(a, b);
      return region.size() == 2 && flips->triangulateRegion(region, 4, std::numeric_limits<uint32_t>::max(), {});
    };
    std::unordered_map<uint64_t, uint32_t> chordMidpoint;
    for (const uint64_t key : chords) {
      const uint32_t a = uint32_t(key >> 32), b = uint32_t(key & 0xffffffffu);
      const bool taken = !flips->at(a, b).empty();
      if (!taken || flips->flip(a, b) || flipWithASideFirst(a, b) || triangulateAroundChord(a, b)) {
        report.chordsFlipped += taken;
        out.chords.push_back(key);  // in key order, as bandEdges
        continue;
      }
      if (restarts < 2 && earsAt(a, b)) continue;
      chordMidpoint.emplace(key, uint32_t(positions.size()));
      positions.push_back(0.5 * (positions[a] + positions[b]));
      newFrom.emplace_back(a, b);
    }
    // The capper forgets what the flips replaced, and the next attempt tests their triangles again.
    if (flips)
      for (const auto& [c, before] : flips->log()) {
        capper.forget(positions, before);
        if (capIsNew.size() == cap.size()) capIsNew[c] = 1;
      }
    report.chordsKeptWhole = out.chords.size();
    report.splitEdges += chordMidpoint.size();
    if (!chordMidpoint.empty()) {
      const size_t count = tris.size();
      auto chordAt = [&](uint32_t a, uint32_t b) {
        return onBorder(a) && onBorder(b) && chordMidpoint.count(edgeKey(a, b));
      };
      for (size_t t = 0; t < count; ++t) {
        const Tri& here = tris[t];
        if (!chordAt(here[0], here[1]) && !chordAt(here[1], here[2]) && !chordAt(here[2], here[0])) continue;
        std::vector<Tri> pending{tris[t]}, done;
        while (!pending.empty()) {
          const Tri tri = pending.back();
          pending.pop_back();
          int i = 0;
          while (i < 3 && !chordMidpoint.count(edgeKey(tri[i], tri[(i + 1) % 3]))) ++i;
          if (i == 3) {
            done.push_back(tri);
            continue;
          }
          const uint32_t a = tri[i], b = tri[(i + 1) % 3], c = tri[(i + 2) % 3], m = chordMidpoint[edgeKey(a, b)];
          pending.push_back({a, m, c});
          pending.push_back({m, b, c});
        }
        if (done.size() == 1) continue;
        tris[t] = done[0];
        isNew[t] = 1;
        for (size_t k = 1; k < done.size(); ++k) emit(done[k], side[t], parent[t], true);
      }
    }
  }

  // Loops, for the report: connected groups of border edges (a pinch joins two loops into one).
  {
    std::vector<uint32_t> root(positions.size());
    for (uint32_t v : borderVertices) root[v] = v;
    auto find = [&](uint32_t v) {
      while (root[v] != v) v = root[v] = root[root[v]];
      return v;
    };
    for (const auto& [a, b] : border) {
      const uint32_t ra = find(a), rb = find(b);
      if (ra != rb) root[ra] = rb;
    }
    report.borderLoops = 0;
    report.maxBorderDistance = 0;
    for (uint32_t v : borderVertices) {
      report.borderLoops += find(v) == v;
      report.maxBorderDistance = std::max(report.maxBorderDistance, v < nv ? std::abs(dist[v]) : 0.0);
    }
  }
  // A lone group goes to the other side when the cap covers it (or there is no cap): the cap triangle
  // at one of its border edges lies on the group's side of that edge, in the plane. Where the cap has
  // a hole for it instead (a dimple within rho, nested in the section), it stays.
  auto coveredByCap = [&](const std::vector<std::pair<uint32_t, uint32_t>>& group) {
    for (const auto& [e, k] : group)
      for (int j = 0; j < 3; ++j) {
        const uint32_t a = tris[e][j], b = tris[e][(j + 1) % 3], c = tris[e][(j + 2) % 3];
        for (const Tri& ct : cap)
          for (int m = 0; m < 3; ++m)
            if ((ct[m] == a && ct[(m + 1) % 3] == b) || (ct[m] == b && ct[(m + 1) % 3] == a)) {
              const Vec3 ab = positions[b] - positions[a];
              return glm::dot(glm::cross(ab, positions[c] - positions[a]), n) *
                         glm::dot(glm::cross(ab, positions[ct[(m + 2) % 3]] - positions[a]), n) >
                     0.0;
            }
      }
    return cap.empty();  // no cap (an open cut): the group would be a piece of its own
  };
  if ((!loneGroups.empty() && restarts == 0) || !flatEars.empty()) {
    bool flipped = false;
    for (const auto& group : loneGroups) {
      if (restarts > 0 || !coveredByCap(group)) continue;
      for (const auto& [e, k] : group) s.sideByArea[k] = int8_t(-s.sideByArea[k]);
      flipped = true;
    }
    for (const uint32_t k : flatEars) s.sideByArea[k] = int8_t(-s.sideByArea[k]), flipped = true;
    s.flatEarsMoved += flatEars.size();
    if (flipped)
      return attempt(s, target, inputNear, n, rho, capped, released, nReleased, releaseAll, capper, nullptr, retry,
                     leftAsItWas, report, timings, restarts + 1);
  }
  if (!cap.empty()) {
    // A vertex left up to rho off the plane tilts the cap's triangles at it, or dips a surface triangle
    // through the cap; where the surface next to the border is shallow, cap and surface can cross.
    // Release the vertices within rho of both triangles from the band and cut again.
    std::vector<Tri> nearBorder;
    for (const Tri& t : tris)
      if (onBorder(t[0]) || onBorder(t[1]) || onBorder(t[2])) nearBorder.push_back(t);
    std::vector<uint8_t> tilted(positions.size(), 0);
    for (uint32_t v = 0; v < nv; ++v) tilted[v] = (label[v] == 0 && dist[v] != 0.0) || collapsed[v];
    // A triangle that has no changed vertex is the same as in the last attempt (its corners kept their
    // labels, so its split did not change), and so is a new vertex on an edge between unchanged ones.
    std::vector<uint8_t> surfaceIsNew;
    const bool incremental = changed && capIsNew.size() == cap.size();
    if (incremental) {
      std::vector<uint8_t> vertexChanged(changed->begin(), changed->end());
      vertexChanged.resize(positions.size());
      for (size_t k = 0; k < newFrom.size(); ++k)
        vertexChanged[nv + k] = vertexChanged[newFrom[k].first] || vertexChanged[newFrom[k].second];
      surfaceIsNew.reserve(nearBorder.size());
      for (const Tri& t : nearBorder)
        surfaceIsNew.push_back(vertexChanged[t[0]] || vertexChanged[t[1]] || vertexChanged[t[2]]);
    }
    // On one thread: the other core runs the searches beside the attempts.
    auto crossing = detail::crossingCapTriangles(positions, tilted, nearBorder, cap, incremental ? &capIsNew : nullptr,
                                                 incremental ? &surfaceIsNew : nullptr, false);
    // Cap edges flipped where that holds the cap off the surface; the pairs left release a vertex.
    if (!crossing.empty()) {
      std::vector<Tri> replaced;
      std::vector<uint8_t> flippedHere;
      crossing = flipCapOffSurface(positions, n, tilted, nearBorder, isBandEdge, cap, crossing, replaced, flippedHere,
                                   report.capFlips, report.capRegions);
      for (const Tri& t : replaced) capper.forget(positions, t);
      if (capIsNew.size() == cap.size())
        for (size_t c = 0; c < cap.size(); ++c) capIsNew[c] |= flippedHere[c];
    }
    // One vertex per crossing pair: of its six corners, one whose release makes the fewest new vertices
    // within rho of it, the surface triangle's before the cap triangle's, then the furthest from the
    // plane. In the property test's cuts, releasing every corner of the pair released 2,734 vertices and
    // left 764 new vertices near input ones; the surface triangle's corner furthest from the plane (else
    // the cap triangle's), 1,659 and 374; this, 1,551 and 291 (2026-12-22). Fewest first with no
    // preference for the surface triangle gave 241, for 27 more attempts and a third one on the 1M
    // skull's small piece. A vertex chosen here is labelled on its side at once, so that the choices
    // after it count the edges it makes cross (two ends of a short edge, released for two pairs, left
    // a split point no move could take rho from both): with chords flipped, 252 -> 231 (2026-12-22).
    // Leaving out the pairs that a vertex chosen already touches released fewer (1,391 for 1,507) and
    // left 212, but gave the small piece a third attempt. Before the cap flips (2026-12-23), counting
    // twice the splits that no point of their edge could be settled at took 228 to 208, and putting a
    // clean vertex across such a split back on the plane took it to 195 (for a fourth attempt on the
    // small piece); with the flips, which leave about 100 vertices to release, the count gave 49 against
    // 50, and went.
    for (const auto& [c, t] : crossing) {
      const Tri &surface = nearBorder[t], &capTriangle = cap[c];
      if (uncollapse({surface[0], surface[1], surface[2], capTriangle[0], capTriangle[1], capTriangle[2]})) continue;
      const uint32_t v =
          toRelease({surface[0], surface[1], surface[2], capTriangle[0], capTriangle[1], capTriangle[2]}, 3);
      if (v != kNoVertex)
        release(v);
      else
        leftAsItWas = true;  // nothing of this pair is released: it may cross again
    }
    if (!crossing.empty()) {
      if (retry.empty()) {
        const Vec3& p = positions[cap[crossing[0].first][0]];
        throw CutError("the cap would cross the surface near (" + std::to_string(p.x) + ", " + std::to_string(p.y) +
                       ", " + std::to_string(p.z) + "); move the plane by more than rho");
      }
      return std::nullopt;
    }
    out.nearBorder = std::move(nearBorder);
    out.tilted = std::move(tilted);
  }
  out.nSplit = nSplit;
  out.newFrom = std::move(newFrom);
  out.border = std::move(border);
  report.capTriangles = cap.size();
  const double t4 = nowMs();
  timings["label"] = t1 - tAttempt;
  timings["split"] = t2 - t1;
  timings["border"] = t3 - t2;
  timings["cap"] = tCapped - t3;
  timings["cap_check"] = t4 - tCapped;
  return out;
}

}  // namespace cut::plane
