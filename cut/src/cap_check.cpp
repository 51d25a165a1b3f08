// Exact tests between cap and surface triangles: CGAL's 3D kernel, kept in this one translation unit.
#include "cap_check.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <glm/geometric.hpp>

#include "run_both.h"

namespace cut::detail {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

K::Point_3 point(const engine::Vec3& p) { return {p.x, p.y, p.z}; }

// A triangle's plane for the float test of cross(): its (unnormalised) normal and the margin below
// which a distance along it is not trusted.
struct TrianglePlane {
  engine::Vec3 normal{0.0};
  double margin = 0.0;
};
TrianglePlane planeOf(const std::vector<engine::Vec3>& pos, const engine::Tri& t) {
  const engine::Vec3 &p0 = pos[t[0]], &p1 = pos[t[1]], &p2 = pos[t[2]];
  const engine::Vec3 nrm = glm::cross(p1 - p0, p2 - p0);
  return {nrm, glm::length(nrm) * (glm::length(p1 - p0) + glm::length(p2 - p0)) * 1e-9};
}

// planeA, planeB: planeOf(pos, a) and planeOf(pos, b).
bool cross(const std::vector<engine::Vec3>& pos, const engine::Tri& a, const TrianglePlane& planeA,
           const engine::Tri& b, const TrianglePlane& planeB) {
  int shared = 0, ia = -1, ib = -1;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (a[i] == b[j]) ++shared, ia = i, ib = j;
  if (shared == 1) {
    // A quick float test first: when one triangle's opposite edge lies well on one side of the other
    // triangle's plane, that triangle meets the plane in the shared vertex only, so the two meet
    // there only; only the rest go to the exact test. (A degenerate triangle has a zero normal and
    // never passes it.)
    auto clearOf = [&](const engine::Tri& edgeOf, int corner, const engine::Tri& on, const TrianglePlane& plane) {
      const engine::Vec3& p0 = pos[on[0]];
      const double d1 = glm::dot(plane.normal, pos[edgeOf[(corner + 1) % 3]] - p0),
                   d2 = glm::dot(plane.normal, pos[edgeOf[(corner + 2) % 3]] - p0);
      return (d1 > plane.margin && d2 > plane.margin) || (d1 < -plane.margin && d2 < -plane.margin);
    };
    if (clearOf(b, ib, a, planeA) || clearOf(a, ia, b, planeB)) return false;
    // Then seen along a's normal d: the plane through the shared vertex that holds d and one of the four
    // edges at it, with that edge's triangle's other corner clearly on one side and the other
    // triangle's two clearly on the other, meets the other triangle in the shared vertex only; the
    // two triangles then meet there only. (Margins against |d| |edge| |corner|, so a direction d
    // nearly along the edge never passes.)
    const engine::Vec3& d = planeA.normal;
    const engine::Vec3& v = pos[a[ia]];
    const engine::Vec3 toA[2] = {pos[a[(ia + 1) % 3]] - v, pos[a[(ia + 2) % 3]] - v};
    const engine::Vec3 toB[2] = {pos[b[(ib + 1) % 3]] - v, pos[b[(ib + 2) % 3]] - v};
    auto splits = [&](const engine::Vec3& edge, const engine::Vec3& own, const engine::Vec3(&other)[2]) {
      const engine::Vec3 m = glm::cross(d, edge);
      const double scale = 1e-9 * glm::length(d) * glm::length(edge);
      const double so = glm::dot(m, own), s1 = glm::dot(m, other[0]), s2 = glm::dot(m, other[1]);
      const double mo = scale * glm::length(own), m1 = scale * glm::length(other[0]),
                   m2 = scale * glm::length(other[1]);
      return (so < -mo && s1 > m1 && s2 > m2) || (so > mo && s1 < -m1 && s2 < -m2);
    };
    if (splits(toA[0], toA[1], toB) || splits(toA[1], toA[0], toB) || splits(toB[0], toB[1], toA) ||
        splits(toB[1], toB[0], toA))
      return false;
  }
  if (shared == 2) {
    // Only coplanar pairs can fold onto each other: a clearly non-zero orientation of the shared
    // edge and both third corners settles it in floating point.
    engine::Vec3 ends[2]{}, third[2]{};
    int k = 0;
    for (int i = 0; i < 3; ++i) {
      if (std::find(b.begin(), b.end(), a[i]) == b.end())
        third[0] = pos[a[i]];
      else if (k < 2)
        ends[k++] = pos[a[i]];
    }
    for (int i = 0; i < 3; ++i)
      if (std::find(a.begin(), a.end(), b[i]) == a.end()) third[1] = pos[b[i]];
    const engine::Vec3 e = ends[1] - ends[0], fa = third[0] - ends[0], fb = third[1] - ends[0];
    const double det = glm::dot(glm::cross(e, fa), fb);
    if (std::abs(det) > 1e-9 * glm::length(e) * glm::length(fa) * glm::length(fb)) return false;
  }
  const K::Triangle_3 ta(point(pos[a[0]]), point(pos[a[1]]), point(pos[a[2]]));
  const K::Triangle_3 tb(point(pos[b[0]]), point(pos[b[1]]), point(pos[b[2]]));
  if (ta.is_degenerate() || tb.is_degenerate()) return false;
  if (shared == 1) {
    // Opposite edges against the other triangle.
    const K::Segment_3 ea(point(pos[a[(ia + 1) % 3]]), point(pos[a[(ia + 2) % 3]]));
    const K::Segment_3 eb(point(pos[b[(ib + 1) % 3]]), point(pos[b[(ib + 2) % 3]]));
    return CGAL::do_intersect(ea, tb) || CGAL::do_intersect(eb, ta);
  }
  if (shared == 2) {
    // Crossing only when coplanar with both third corners on the same side of the shared edge.
    int oa = 0, ob = 0;
    for (int i = 0; i < 3; ++i) {
      if (std::find(b.begin(), b.end(), a[i]) == b.end()) oa = i;
      if (std::find(a.begin(), a.end(), b[i]) == a.end()) ob = i;
    }
    const K::Point_3 &p = ta.vertex((oa + 1) % 3), &q = ta.vertex((oa + 2) % 3);
    if (CGAL::orientation(p, q, ta.vertex(oa), tb.vertex(ob)) != CGAL::COPLANAR) return false;
    return CGAL::coplanar_orientation(p, q, ta.vertex(oa), tb.vertex(ob)) == CGAL::POSITIVE;
  }
  return shared == 3;  // a duplicated face
}

}  // namespace

std::vector<std::pair<uint32_t, uint32_t>> crossingCapTriangles(
    const std::vector<engine::Vec3>& positions, const std::vector<uint8_t>& tilted,
    const std::vector<engine::Tri>& surface, const std::vector<engine::Tri>& cap, const std::vector<uint8_t>* capIsNew,
    const std::vector<uint8_t>* surfaceIsNew, bool twoThreads) {
  auto isTilted = [&](const engine::Tri& t) { return tilted[t[0]] || tilted[t[1]] || tilted[t[2]]; };
  // Which surface triangles are tilted, and at which vertices there is one: a cap triangle that is not
  // tilted itself is tested only against those.
  std::vector<uint8_t> surfaceTilted(surface.size()), tiltedAt(positions.size(), 0);
  for (size_t t = 0; t < surface.size(); ++t)
    if ((surfaceTilted[t] = isTilted(surface[t])))
      for (uint32_t v : surface[t]) tiltedAt[v] = 1;
  // The planes of the surface triangles that may be tested: tilted, or at a tilted cap triangle; and,
  // given what changed, new or at a new cap triangle.
  std::vector<uint8_t> capTilted(cap.size()), atTiltedCap(positions.size(), 0), atNewCap(positions.size(), 0);
  for (size_t c = 0; c < cap.size(); ++c) {
    capTilted[c] = isTilted(cap[c]);
    for (uint32_t v : cap[c]) {
      atTiltedCap[v] |= capTilted[c];
      atNewCap[v] |= !capIsNew || (*capIsNew)[c];
    }
  }
  std::vector<TrianglePlane> surfacePlane(surface.size());
  for (size_t t = 0; t < surface.size(); ++t) {
    const engine::Tri& s = surface[t];
    const bool tested = (surfaceTilted[t] || atTiltedCap[s[0]] || atTiltedCap[s[1]] || atTiltedCap[s[2]]) &&
                        (!surfaceIsNew || (*surfaceIsNew)[t] || atNewCap[s[0]] || atNewCap[s[1]] || atNewCap[s[2]]);
    if (tested) surfacePlane[t] = planeOf(positions, s);
  }
  // The surface triangles at each vertex (counted, then placed): no sort, no map.
  std::vector<uint32_t> atBegin(positions.size() + 1, 0), at(3 * surface.size());
  for (const engine::Tri& t : surface)
    for (uint32_t v : t) ++atBegin[v + 1];
  for (size_t v = 0; v < positions.size(); ++v) atBegin[v + 1] += atBegin[v];
  {
    std::vector<uint32_t> next(atBegin.begin(), atBegin.end() - 1);
    for (uint32_t t = 0; t < surface.size(); ++t)
      for (uint32_t v : surface[t]) at[next[v]++] = t;
  }
  // The cap in two halves, one on a thread of its own (each pair is tested once, independently).
  auto check = [&](uint32_t begin, uint32_t end, std::vector<std::pair<uint32_t, uint32_t>>& crossing) {
    std::vector<uint32_t> seen;
    for (uint32_t c = begin; c < end; ++c) {
      const engine::Tri& tri = cap[c];
      const bool tiltedCap = capTilted[c];
      if (!tiltedCap && !tiltedAt[tri[0]] && !tiltedAt[tri[1]] && !tiltedAt[tri[2]]) continue;
      seen.clear();
      const bool capNew = !capIsNew || (*capIsNew)[c];
      const TrianglePlane capPlane = planeOf(positions, tri);
      for (uint32_t v : tri) {
        for (uint32_t k = atBegin[v]; k < atBegin[v + 1]; ++k) {
          const uint32_t t = at[k];
          if (!tiltedCap && !surfaceTilted[t]) continue;
          if (!capNew && surfaceIsNew && !(*surfaceIsNew)[t]) continue;
          if (std::find(seen.begin(), seen.end(), t) != seen.end()) continue;
          seen.push_back(t);
          if (cross(positions, tri, capPlane, surface[t], surfacePlane[t])) crossing.emplace_back(c, t);
        }
      }
    }
  };
  std::vector<std::pair<uint32_t, uint32_t>> crossing, second;
  const uint32_t half = uint32_t(cap.size() / 2);
  if (cap.size() < 2048 || !twoThreads) {
    check(0, uint32_t(cap.size()), crossing);
  } else {
    runBoth([&] { check(half, uint32_t(cap.size()), second); }, [&] { check(0, half, crossing); });
    crossing.insert(crossing.end(), second.begin(), second.end());
  }
  return crossing;
}

bool anyCapTriangleCrosses(const std::vector<engine::Vec3>& positions, const std::vector<uint8_t>& tilted,
                           const std::vector<engine::Tri>& surface, const std::vector<engine::Tri>& cap) {
  auto isTilted = [&](const engine::Tri& t) { return tilted[t[0]] || tilted[t[1]] || tilted[t[2]]; };
  auto touch = [](const engine::Tri& a, const engine::Tri& b) {
    for (uint32_t v : a)
      if (v == b[0] || v == b[1] || v == b[2]) return true;
    return false;
  };
  for (const engine::Tri& c : cap) {
    const bool tiltedCap = isTilted(c);
    const TrianglePlane capPlane = planeOf(positions, c);
    for (const engine::Tri& s : surface)
      if ((tiltedCap || isTilted(s)) && touch(c, s) && cross(positions, c, capPlane, s, planeOf(positions, s)))
        return true;
  }
  return false;
}

}  // namespace cut::detail
