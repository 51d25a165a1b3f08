// Polygons in the plane of the cut, for the cap's flips, regions and the settled split points' fans: the
// triangulation with the largest smallest angle, and the polygon a region of cap triangles makes.

#include "plane/polygon.h"

#include "engine/mesh_measures.h"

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

using engine::triangleMinAngleTan;

double turnSeenFrom(const Vec3& n, const Vec3& a, const Vec3& b, const Vec3& c) {
  const double value = glm::dot(glm::cross(b - a, c - a), n);
  return std::abs(value) > 1e-9 * glm::length(b - a) * glm::length(c - a) ? value : 0.0;
}

bool triangulatePolygon(const std::vector<Vec3>& at, const Vec3& n,
                        const std::vector<std::pair<Vec3, Vec3>>& keepAtFirst, std::vector<Tri>& fan,
                        const std::function<bool(const Tri&)>& allowed) {
  const uint32_t m = uint32_t(at.size());
  auto turn = [&](uint32_t a, uint32_t b, uint32_t c) {
    const double value = glm::dot(glm::cross(at[b] - at[a], at[c] - at[a]), n);
    return std::abs(value) > 1e-9 * glm::length(at[b] - at[a]) * glm::length(at[c] - at[a]) ? value : 0.0;
  };
  // Whether segment s e meets the inside of triangle a b c: no side of either separates them.
  auto meetsInside = [&](const Vec3& s, const Vec3& e, uint32_t a, uint32_t b, uint32_t c) {
    auto side = [&](const Vec3& x, const Vec3& y, const Vec3& z) { return glm::dot(glm::cross(y - x, z - x), n); };
    const uint32_t t[3] = {a, b, c};
    for (int k = 0; k < 3; ++k)
      if (side(at[t[k]], at[t[(k + 1) % 3]], s) <= 0.0 && side(at[t[k]], at[t[(k + 1) % 3]], e) <= 0.0) return false;
    const double x = side(s, e, at[a]), y = side(s, e, at[b]), z = side(s, e, at[c]);
    return !((x >= 0.0 && y >= 0.0 && z >= 0.0) || (x <= 0.0 && y <= 0.0 && z <= 0.0));
  };
  auto crosses = [&](uint32_t a, uint32_t b, uint32_t c, uint32_t d) {  // touching counts
    return !(turn(a, b, c) * turn(a, b, d) > 0.0) && !(turn(c, d, a) * turn(c, d, b) > 0.0);
  };
  // Whether a b leaves a into a's inner angle.
  auto inCone = [&](uint32_t a, uint32_t b) {
    const uint32_t before = (a + m - 1) % m, after = (a + 1) % m;
    return turn(before, a, after) > 0.0 ? turn(a, b, before) > 0.0 && turn(b, a, after) > 0.0
                                        : !(turn(a, b, after) >= 0.0 && turn(b, a, before) >= 0.0);
  };
  // Whether a b is a side or a diagonal inside the polygon: in the inner angles at both ends, meeting no
  // side that does not end at a or b.
  std::vector<uint8_t> usable(size_t(m) * m, 0);
  for (uint32_t a = 0; a < m; ++a)
    for (uint32_t b = a + 1; b < m; ++b) {
      bool ok = b == a + 1 || (a == 0 && b == m - 1);
      if (!ok) {
        ok = inCone(a, b) && inCone(b, a);
        for (uint32_t s = 0; s < m && ok; ++s) {
          const uint32_t e = (s + 1) % m;
          if (s != a && s != b && e != a && e != b) ok = !crosses(a, b, s, e);
        }
      }
      usable[size_t(a) * m + b] = usable[size_t(b) * m + a] = ok;
    }
  // best[a][b], a < b: the largest smallest-angle tangent of the polygon a..b cut off by a b, and its apex.
  std::vector<double> best(size_t(m) * m, -1.0);
  std::vector<uint32_t> apex(size_t(m) * m, 0);
  for (uint32_t a = 0; a + 1 < m; ++a) best[size_t(a) * m + a + 1] = std::numeric_limits<double>::infinity();
  for (uint32_t span = 2; span < m; ++span)
    for (uint32_t a = 0; a + span < m; ++a) {
      const uint32_t b = a + span;
      if (!usable[size_t(a) * m + b]) continue;
      for (uint32_t c = a + 1; c < b; ++c) {
        const double left = best[size_t(a) * m + c], right = best[size_t(c) * m + b];
        if (left < 0.0 || right < 0.0 || !(turn(a, c, b) > 0.0)) continue;
        if (a != 0 && std::any_of(keepAtFirst.begin(), keepAtFirst.end(),
                                  [&](const auto& s) { return meetsInside(s.first, s.second, a, c, b); }))
          continue;
        if (allowed && !allowed({a, c, b})) continue;
        const double score = std::min({left, right, triangleMinAngleTan(at[a], at[c], at[b])});
        if (score > best[size_t(a) * m + b]) best[size_t(a) * m + b] = score, apex[size_t(a) * m + b] = c;
      }
    }
  if (!(best[m - 1] >= 0.0)) return false;
  fan.clear();
  std::vector<std::pair<uint32_t, uint32_t>> open{{0, m - 1}};
  while (!open.empty()) {
    const auto [a, b] = open.back();
    open.pop_back();
    if (b == a + 1) continue;
    const uint32_t c = apex[size_t(a) * m + b];
    fan.push_back({a, c, b});
    open.push_back({a, c}), open.push_back({c, b});
  }
  return true;
}

void trianglesAtVertices(const std::vector<Tri>& tris, size_t nVertices, std::vector<uint32_t>& begin,
                         std::vector<uint32_t>& at) {
  begin.assign(nVertices + 1, 0);
  for (const Tri& t : tris)
    for (uint32_t v : t) ++begin[v + 1];
  for (size_t v = 0; v < nVertices; ++v) begin[v + 1] += begin[v];
  at.resize(begin.back());
  std::vector<uint32_t> next(begin.begin(), begin.end() - 1);
  for (uint32_t t = 0; t < tris.size(); ++t)
    for (uint32_t v : tris[t]) at[next[v]++] = t;
}

bool regionPolygon(const std::vector<Tri>& cap, const std::vector<uint32_t>& region, uint32_t start,
                   std::vector<std::pair<uint32_t, uint32_t>>& sides, std::vector<uint32_t>& corners) {
  auto has = [](const Tri& t, uint32_t a, uint32_t b) {
    return (t[0] == a && t[1] == b) || (t[1] == a && t[2] == b) || (t[2] == a && t[0] == b);
  };
  sides.clear();
  for (const uint32_t c : region)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = cap[c][k], b = cap[c][(k + 1) % 3];
      bool inner = false;
      for (const uint32_t d : region) inner |= has(cap[d], b, a);
      if (!inner) sides.emplace_back(a, b);
    }
  if (sides.empty() || sides.size() != region.size() + 2) return false;  // a vertex inside, or not one polygon
  corners.assign(1, start == kAnyCorner ? sides[0].first : start);
  while (corners.size() <= sides.size()) {
    uint32_t next = 0, count = 0;
    for (const auto& [x, y] : sides)
      if (x == corners.back()) next = y, ++count;
    if (count != 1) return false;  // two sides from one corner (or none): not a simple polygon
    if (next == corners[0]) break;
    if (std::count(corners.begin(), corners.end(), next)) return false;
    corners.push_back(next);
  }
  return corners.size() == sides.size();
}

}  // namespace cut::plane
