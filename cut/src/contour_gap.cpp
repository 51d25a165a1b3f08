#include "cut/contour_gap.h"

#include <cmath>
#include <glm/geometric.hpp>
#include <limits>

#include "engine/error.h"

namespace cut {

std::vector<engine::Tri> minimumAreaStrip(const std::vector<engine::Vec3>& positions, const std::vector<uint32_t>& p,
                                          const std::vector<uint32_t>& q) {
  const size_t n = p.size(), m = q.size();
  if (n < 3 || m < 3) throw engine::GeometryError("a gap needs two loops of at least three points");
  size_t start = 0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t j = 0; j < m; ++j) {
    const double d = glm::length(positions[q[j]] - positions[p[0]]);
    if (d < best) best = d, start = j;
  }
  auto P = [&](size_t i) { return p[i % n]; };
  auto Q = [&](size_t j) { return q[(j + start) % m]; };
  auto area = [&](uint32_t a, uint32_t b, uint32_t c) {
    return 0.5 * glm::length(glm::cross(positions[b] - positions[a], positions[c] - positions[a]));
  };
  // cost(i, j): the least area of a strip from (p0, q0) to (pi, qj); a step advances i (triangle
  // p_i p_i+1 q_j) or j (triangle p_i q_j+1 q_j).
  const double inf = std::numeric_limits<double>::infinity();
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

}  // namespace cut
