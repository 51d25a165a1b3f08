// Exact tests between cap and surface triangles: CGAL's 3D kernel, kept in this one translation unit.
#include "cap_check.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <exception>
#include <glm/geometric.hpp>
#include <thread>

namespace cut::detail {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

K::Point_3 point(const engine::Vec3& p) { return {p.x, p.y, p.z}; }

bool cross(const std::vector<engine::Vec3>& pos, const engine::Tri& a, const engine::Tri& b) {
  int shared = 0, ia = -1, ib = -1;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (a[i] == b[j]) ++shared, ia = i, ib = j;
  if (shared == 1) {
    // A quick float test first: when one triangle's opposite edge lies well on one side of the other
    // triangle's plane, that triangle meets the plane in the shared vertex only, so the two meet
    // there only; only the rest go to the exact test. (A degenerate triangle has a zero normal and
    // never passes it.)
    auto clearOf = [&](const engine::Tri& edgeOf, int corner, const engine::Tri& planeOf) {
      const engine::Vec3 &p0 = pos[planeOf[0]], &p1 = pos[planeOf[1]], &p2 = pos[planeOf[2]];
      const engine::Vec3 nrm = glm::cross(p1 - p0, p2 - p0);
      const double scale = glm::length(nrm) * (glm::length(p1 - p0) + glm::length(p2 - p0)) * 1e-9;
      const double d1 = glm::dot(nrm, pos[edgeOf[(corner + 1) % 3]] - p0),
                   d2 = glm::dot(nrm, pos[edgeOf[(corner + 2) % 3]] - p0);
      return (d1 > scale && d2 > scale) || (d1 < -scale && d2 < -scale);
    };
    if (clearOf(b, ib, a) || clearOf(a, ia, b)) return false;
  }
  if (shared == 2) {
    // Only coplanar pairs can fold onto each other: a clearly non-zero orientation of the shared
    // edge and both third corners settles it in floating point.
    engine::Vec3 ends[2], third[2];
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

std::vector<std::pair<uint32_t, uint32_t>> crossingCapTriangles(const std::vector<engine::Vec3>& positions,
                                                                const std::vector<uint8_t>& tilted,
                                                                const std::vector<engine::Tri>& surface,
                                                                const std::vector<engine::Tri>& cap,
                                                                const std::vector<uint8_t>* capIsNew,
                                                                const std::vector<uint8_t>* surfaceIsNew) {
  auto isTilted = [&](const engine::Tri& t) { return tilted[t[0]] || tilted[t[1]] || tilted[t[2]]; };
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
      seen.clear();
      const bool capTilted = isTilted(cap[c]);
      const bool capNew = !capIsNew || (*capIsNew)[c];
      for (uint32_t v : cap[c]) {
        for (uint32_t k = atBegin[v]; k < atBegin[v + 1]; ++k) {
          const uint32_t t = at[k];
          if (!capNew && surfaceIsNew && !(*surfaceIsNew)[t]) continue;
          if (std::find(seen.begin(), seen.end(), t) != seen.end()) continue;
          seen.push_back(t);
          if ((capTilted || isTilted(surface[t])) && cross(positions, cap[c], surface[t])) crossing.emplace_back(c, t);
        }
      }
    }
  };
  std::vector<std::pair<uint32_t, uint32_t>> crossing, second;
  const uint32_t half = uint32_t(cap.size() / 2);
  if (cap.size() < 2048) {
    check(0, uint32_t(cap.size()), crossing);
  } else {
    std::exception_ptr failed;
    std::thread thread([&] {
      try {
        check(half, uint32_t(cap.size()), second);
      } catch (...) {
        failed = std::current_exception();
      }
    });
    try {
      check(0, half, crossing);
    } catch (...) {
      thread.join();
      throw;
    }
    thread.join();
    if (failed) std::rethrow_exception(failed);
    crossing.insert(crossing.end(), second.begin(), second.end());
  }
  return crossing;
}

}  // namespace cut::detail
