// The gap strip of a solid cut (paper, section 4.3): the minimum-area strip between the outer and the
// inner loop (Fuchs, Kedem and Uselton), and its exact test against the surface (CGAL's 3D kernel).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>

#include "../cap_check.h"
#include "../run_both.h"
#include "cut/contour_gap.h"
#include "engine/error.h"

namespace cut {

namespace {

std::array<uint32_t, 3> sorted(const engine::Tri& t) {
  std::array<uint32_t, 3> s{t[0], t[1], t[2]};
  std::sort(s.begin(), s.end());
  return s;
}

}  // namespace

std::vector<engine::Tri> minimumAreaStrip(const std::vector<engine::Vec3>& positions, const std::vector<uint32_t>& p,
                                          const std::vector<uint32_t>& q,
                                          const std::set<std::array<uint32_t, 3>>& forbidden) {
  const size_t n = p.size(), m = q.size();
  if (n < 3 || m < 3) throw engine::GeometryError("a gap needs two loops of at least three points");
  size_t start = 0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t j = 0; j < m; ++j) {
    const double d = glm::length(positions[q[j]] - positions[p[0]]);
    if (d < best) best = d, start = j;
  }
  // The loops' vertices by step, q rotated to start at its vertex nearest p0 (no division per cell).
  std::vector<uint32_t> pAt(n + 1), qAt(m + 1);
  for (size_t i = 0; i <= n; ++i) pAt[i] = p[i % n];
  for (size_t j = 0; j <= m; ++j) qAt[j] = q[(j + start) % m];
  auto P = [&](size_t i) { return pAt[i]; };
  auto Q = [&](size_t j) { return qAt[j]; };
  const double inf = std::numeric_limits<double>::infinity();
  auto area = [&](uint32_t a, uint32_t b, uint32_t c) {
    if (!forbidden.empty() && forbidden.count(sorted({a, b, c}))) return inf;
    return 0.5 * glm::length(glm::cross(positions[b] - positions[a], positions[c] - positions[a]));
  };
  // cost(i, j): the least area of a strip from (p0, q0) to (pi, qj); a step advances i (triangle
  // p_i p_i+1 q_j) or j (triangle p_i q_j+1 q_j).
  std::vector<double> cost((n + 1) * (m + 1), inf);
  std::vector<uint8_t> fromI((n + 1) * (m + 1), 0);
  auto at = [&](size_t i, size_t j) { return i * (m + 1) + j; };
  cost[0] = 0;
  for (size_t i = 0; i <= n; ++i)
    for (size_t j = 0; j <= m; ++j) {
      const double c = cost[at(i, j)];
      if (c == inf) continue;
      if (i < n) {
        const double v = c + area(P(i), P(i + 1), Q(j));
        if (v < cost[at(i + 1, j)]) cost[at(i + 1, j)] = v, fromI[at(i + 1, j)] = 1;
      }
      if (j < m) {
        const double v = c + area(P(i), Q(j + 1), Q(j));
        if (v < cost[at(i, j + 1)]) cost[at(i, j + 1)] = v, fromI[at(i, j + 1)] = 0;
      }
    }
  if (cost[at(n, m)] == inf) return {};
  std::vector<engine::Tri> strip;
  strip.reserve(n + m);
  for (size_t i = n, j = m; i > 0 || j > 0;) {
    if (fromI[at(i, j)]) {
      --i;
      strip.push_back({P(i), P(i + 1), Q(j)});
    } else {
      --j;
      strip.push_back({P(i), Q(j + 1), Q(j)});
    }
  }
  return strip;
}

std::vector<uint32_t> crossingStripTriangles(const std::vector<engine::Vec3>& allPositions,
                                             const std::vector<engine::Tri>& globalStrip,
                                             const std::vector<engine::Tri>& globalSurface,
                                             const std::vector<std::vector<uint32_t>>& candidates) {
  // The strip and the surface near it in a local numbering of their vertices: the tests below then cost
  // what the strip does, not the size of the mesh.
  std::vector<uint32_t> ids;
  ids.reserve(3 * (globalStrip.size() + globalSurface.size()));
  for (const auto* tris : {&globalStrip, &globalSurface})
    for (const engine::Tri& t : *tris) ids.insert(ids.end(), t.begin(), t.end());
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  auto localTris = [&](const std::vector<engine::Tri>& tris) {
    std::vector<engine::Tri> out(tris);
    for (engine::Tri& t : out)
      for (uint32_t& v : t) v = uint32_t(std::lower_bound(ids.begin(), ids.end(), v) - ids.begin());
    return out;
  };
  const std::vector<engine::Tri> strip = localTris(globalStrip), surface = localTris(globalSurface);
  std::vector<engine::Vec3> positions(ids.size());
  for (size_t i = 0; i < ids.size(); ++i) positions[i] = allPositions[ids[i]];
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  auto point = [&](uint32_t v) { return K::Point_3(positions[v].x, positions[v].y, positions[v].z); };
  auto triangle = [&](const engine::Tri& t) { return K::Triangle_3(point(t[0]), point(t[1]), point(t[2])); };
  auto shares = [](const engine::Tri& a, const engine::Tri& b) {
    for (uint32_t x : a)
      if (x == b[0] || x == b[1] || x == b[2]) return true;
    return false;
  };
  struct Box {
    engine::Vec3 lo, hi;
  };
  auto box = [&](const engine::Tri& t) {
    Box b{positions[t[0]], positions[t[0]]};
    for (uint32_t v : t) b.lo = glm::min(b.lo, positions[v]), b.hi = glm::max(b.hi, positions[v]);
    return b;
  };
  auto overlap = [](const Box& a, const Box& b) {
    return glm::all(glm::lessThanEqual(a.lo, b.hi)) && glm::all(glm::lessThanEqual(b.lo, a.hi));
  };
  // Whether triangle b lies clearly on one side of a's plane, in floating point with a margin far above
  // its rounding (scaled by a's edges and b's distance from a): then the two cannot meet, and the exact
  // test is skipped. A degenerate a has no margin to clear and always goes to the exact test.
  auto clearOfPlane = [&](const engine::Tri& a, const engine::Tri& b) {
    const engine::Vec3 &p0 = positions[a[0]], e1 = positions[a[1]] - p0, e2 = positions[a[2]] - p0;
    const engine::Vec3 nrm = glm::cross(e1, e2);
    const double scale = 1e-9 * (glm::length(e1) * glm::length(e2) + glm::length(nrm)),
                 reach = glm::length(e1) + glm::length(e2);
    int above = 0, below = 0;
    for (uint32_t v : b) {
      const engine::Vec3 d = positions[v] - p0;
      const double h = glm::dot(nrm, d), margin = scale * (glm::length(d) + reach);
      above += h > margin, below += h < -margin;
    }
    return above == 3 || below == 3;
  };
  auto apart = [&](const engine::Tri& a, const engine::Tri& b) { return clearOfPlane(a, b) || clearOfPlane(b, a); };
  std::vector<uint8_t> bad(strip.size(), 0);
  // Neighbours (a common vertex or edge): the plane cut's cap test, as it is.
  const std::vector<uint8_t> tilted(positions.size(), 1);  // the strip is not planar: every pair is tested
  for (const auto& [s, f] : detail::crossingCapTriangles(positions, tilted, surface, strip)) bad[s] = 1;
  std::vector<Box> boxes(strip.size()), surfaceBoxes(surface.size());
  for (size_t s = 0; s < strip.size(); ++s) boxes[s] = box(strip[s]);
  for (size_t f = 0; f < surface.size(); ++f) surfaceBoxes[f] = box(surface[f]);
  // Strip triangles s = first, first + 2, ... against their candidates and the strip after them; the two
  // halves on two threads, each marking its own copy of bad (merged after).
  auto check = [&](size_t first, std::vector<uint8_t>& mark) {
    for (size_t s = first; s < strip.size(); s += 2) {
      const K::Triangle_3 ts = triangle(strip[s]);
      if (ts.is_degenerate()) continue;
      for (uint32_t f : candidates[s]) {
        if (mark[s]) break;
        if (shares(strip[s], surface[f]) || !overlap(boxes[s], surfaceBoxes[f]) || apart(strip[s], surface[f]))
          continue;
        const K::Triangle_3 tf = triangle(surface[f]);
        if (!tf.is_degenerate() && CGAL::do_intersect(ts, tf)) mark[s] = 1;
      }
      for (size_t o = s + 1; o < strip.size(); ++o) {  // the strip against itself
        if (shares(strip[s], strip[o]) || !overlap(boxes[s], boxes[o]) || apart(strip[s], strip[o])) continue;
        const K::Triangle_3 to = triangle(strip[o]);
        if (!to.is_degenerate() && CGAL::do_intersect(ts, to)) mark[s] = mark[o] = 1;
      }
    }
  };
  std::vector<uint8_t> odd = bad;
  detail::runBoth([&] { check(1, odd); }, [&] { check(0, bad); });
  for (size_t s = 0; s < strip.size(); ++s) bad[s] |= odd[s];
  std::vector<uint32_t> out;
  for (uint32_t s = 0; s < strip.size(); ++s)
    if (bad[s]) out.push_back(s);
  return out;
}

}  // namespace cut
