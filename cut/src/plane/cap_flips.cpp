// Not the paper's: where a cap triangle crosses the surface next to it, the cap edges are flipped to the
// other diagonal of their quad, or the cap around it triangulated anew, where that holds it off the
// surface; only the crossings left release a vertex (release.cpp).

#include "plane/cap_flips.h"

#include "cap_check.h"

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

constexpr int kFlipDepth = 2;
// Regions of up to three rings and twelve corners: more rings free few more crossings at a much higher
// cost on large sections.
constexpr int kRegionRings = 3;
constexpr uint32_t kRegionCorners = 12;
std::vector<std::pair<uint32_t, uint32_t>> flipCapOffSurface(
    const std::vector<Vec3>& positions, const Vec3& n, const std::vector<uint8_t>& tilted,
    const std::vector<Tri>& surface, const std::function<bool(uint32_t, uint32_t)>& isSurfaceEdge,
    std::vector<Tri>& cap, const std::vector<std::pair<uint32_t, uint32_t>>& crossing, std::vector<Tri>& replaced,
    std::vector<uint8_t>& flipped, size_t& flips, size_t& regions) {
  CapFlips flipper(cap, positions, n, isSurfaceEdge);
  std::vector<uint32_t> surfaceBegin, surfaceAt;
  trianglesAtVertices(surface, positions.size(), surfaceBegin, surfaceAt);
  flipped.assign(cap.size(), 0);
  const auto& log = flipper.log();
  // Flips edge e of cap triangle c where it may, unless that changes a triangle flipped for another pair.
  auto flipEdge = [&](uint32_t c, int e) {
    const uint32_t a = cap[c][e], b = cap[c][(e + 1) % 3];
    for (uint32_t k : flipper.at(a, b))
      if (flipped[k]) return false;
    return flipper.flip(a, b);
  };
  // Whether the cap triangles flipped since mark cross no surface triangle they touch.
  std::vector<uint32_t> ids;
  std::vector<Tri> capPart, surfacePart;
  auto holdsSince = [&](size_t mark) {
    ids.clear(), capPart.clear(), surfacePart.clear();
    for (size_t k = mark; k < log.size(); ++k)
      if (std::find(ids.begin(), ids.end(), log[k].first) == ids.end()) ids.push_back(log[k].first);
    for (uint32_t c : ids) {
      capPart.push_back(cap[c]);
      for (uint32_t v : cap[c])
        for (uint32_t m = surfaceBegin[v]; m < surfaceBegin[v + 1]; ++m)
          if (std::find(surfacePart.begin(), surfacePart.end(), surface[surfaceAt[m]]) == surfacePart.end())
            surfacePart.push_back(surface[surfaceAt[m]]);
    }
    return !detail::anyCapTriangleCrosses(positions, tilted, surfacePart, capPart);
  };
  // Tries the flips of c's edges, and after each the flips of the two triangles it made (depth: the flips
  // made so far in the chain that began at log[chain]).
  std::function<bool(uint32_t, int, size_t)> fix = [&](uint32_t c, int depth, size_t chain) {
    for (int e = 0; e < 3; ++e) {
      const size_t mark = log.size();
      if (!flipEdge(c, e)) continue;
      if (holdsSince(chain)) return true;
      const uint32_t made[2] = {log[mark].first, log[mark + 1].first};
      if (depth + 1 < kFlipDepth)
        for (uint32_t k : made)
          if (fix(k, depth + 1, chain)) return true;
      flipper.undoTo(mark);
    }
    return false;
  };
  std::vector<std::pair<uint32_t, uint32_t>> left;
  for (const auto& [c, t] : crossing) {
    if (flipped[c]) continue;  // flipped for a pair before, and checked then
    const size_t chain = log.size();
    if (!fix(c, 0, chain)) {
      left.emplace_back(c, t);
      continue;
    }
    flips += (log.size() - chain) / 2;
    for (size_t k = chain; k < log.size(); ++k) flipped[log[k].first] = 1, replaced.push_back(log[k].second);
  }
  // The cap around cap triangle c triangulated anew where that holds (see above): a triangle holds where it
  // crosses no surface triangle at its corners, tested once per triangle (by its sorted corners).
  std::map<Tri, bool> holdsOff;
  std::vector<Tri> one(1);
  auto holds = [&](const Tri& t) {
    Tri key = t;
    std::sort(key.begin(), key.end());
    const auto [at, fresh] = holdsOff.emplace(key, false);
    if (fresh) {
      surfacePart.clear();
      for (uint32_t v : t)
        for (uint32_t k = surfaceBegin[v]; k < surfaceBegin[v + 1]; ++k) surfacePart.push_back(surface[surfaceAt[k]]);
      one[0] = t;
      at->second = !detail::anyCapTriangleCrosses(positions, tilted, surfacePart, one);
    }
    return at->second;
  };
  std::vector<uint32_t> region;
  auto triangulateAround = [&](uint32_t c) {
    region.assign(1, c);
    if (!flipper.triangulateRegion(region, kRegionRings, kRegionCorners, holds)) return false;
    for (size_t k = log.size() - region.size(); k < log.size(); ++k)
      replaced.push_back(log[k].second), flipped[log[k].first] = 1;
    ++regions;
    return true;
  };
  std::vector<std::pair<uint32_t, uint32_t>> kept;
  for (const auto& [c, t] : left)
    if (!flipped[c] && !triangulateAround(c)) kept.emplace_back(c, t);
  left.clear();
  for (const auto& pair : kept)
    if (!flipped[pair.first]) left.push_back(pair);
  return left;
}

}  // namespace cut::plane
