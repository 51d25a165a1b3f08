#pragma once
// Private to the planar cut, not the paper's: cap edges flipped, and cap regions triangulated anew, where
// a cap triangle crosses the surface next to it.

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

#include "plane/polygon.h"
#include "plane/section.h"

namespace cut::plane {

// Flips of cap edges, each to the other diagonal of the quad its two triangles make, logged so that they
// can be undone (and the triangles they replaced told to the capper). A flip is made only where the quad
// is convex seen along n and the other diagonal is no surface edge (isSurfaceEdge) nor cap edge.
class CapFlips {
 public:
  CapFlips(std::vector<Tri>& cap, const std::vector<Vec3>& positions, const Vec3& n,
           std::function<bool(uint32_t, uint32_t)> isSurfaceEdge)
      : cap_(cap), positions_(positions), n_(n), isSurfaceEdge_(std::move(isSurfaceEdge)) {
    trianglesAtVertices(cap, positions.size(), begin_, at_);
  }
  // The cap triangles with the edge a b: those at a as the cap was made, and those a flip rewrote (which
  // may have it now).
  std::vector<uint32_t> at(uint32_t a, uint32_t b) const {
    std::vector<uint32_t> found;
    forEachAt(a, b, [&](uint32_t c) {
      if (std::find(found.begin(), found.end(), c) == found.end()) found.push_back(c);
    });
    return found;
  }
  // f(c) for each of them, once or twice (a triangle a flip rewrote may come twice).
  template <class F>
  void forEachAt(uint32_t a, uint32_t b, F&& f) const {
    for (uint32_t k = begin_[a]; k < begin_[a + 1]; ++k)
      if (has(at_[k], a, b)) f(at_[k]);
    for (uint32_t c : touched_)
      if (has(c, a, b)) f(c);
  }
  // Flips the edge a b where it may; false where it may not (then nothing changes).
  bool flip(uint32_t a, uint32_t b) {
    const std::vector<uint32_t> two = at(a, b);
    if (two.size() != 2) return false;  // a border edge (or caps of several solids that overlap)
    uint32_t first = two[0], second = two[1];
    if (third(first, a, b) == kNone) std::swap(first, second);
    const uint32_t c = third(first, a, b), d = third(second, b, a);
    if (c == kNone || d == kNone || !(turn(d, b, c) > 0.0) || !(turn(c, a, d) > 0.0) || isSurfaceEdge_(c, d) ||
        !at(c, d).empty())
      return false;
    log_.emplace_back(first, cap_[first]), log_.emplace_back(second, cap_[second]);
    for (uint32_t k : {first, second})
      if (std::find(touched_.begin(), touched_.end(), k) == touched_.end()) touched_.push_back(k);
    cap_[first] = {a, d, c};
    cap_[second] = {d, b, c};
    return true;
  }
  // Puts tris into the cap triangles' places (logged as flips are).
  void rewrite(const std::vector<uint32_t>& places, const std::vector<Tri>& tris) {
    for (size_t k = 0; k < places.size(); ++k) {
      log_.emplace_back(places[k], cap_[places[k]]);
      if (std::find(touched_.begin(), touched_.end(), places[k]) == touched_.end()) touched_.push_back(places[k]);
      cap_[places[k]] = tris[k];
    }
  }
  // Triangulates anew the cap triangles region, grown by a ring of the cap triangles across its edges, then
  // another, up to rings (stopping where it would have more than maxCorners corners), at the first ring
  // where it makes one simple polygon that allows it: the largest smallest angle among the triangulations
  // whose diagonals are no surface edge nor a cap edge outside the region, and whose triangles holds (if
  // given) accepts. True where one was made (logged as flips are; region: the places rewritten).
  bool triangulateRegion(std::vector<uint32_t>& region, int rings, uint32_t maxCorners,
                         const std::function<bool(const Tri&)>& holds) {
    auto inRegion = [&](uint32_t d) { return std::find(region.begin(), region.end(), d) != region.end(); };
    for (int ring = 0; ring < rings; ++ring) {
      for (size_t k = 0, before = region.size(); k < before; ++k)
        for (int e = 0; e < 3; ++e)
          forEachAt(cap_[region[k]][e], cap_[region[k]][(e + 1) % 3], [&](uint32_t d) {
            if (!inRegion(d)) region.push_back(d);
          });
      if (region.size() + 2 > maxCorners) return false;  // a polygon of m corners has m - 2 triangles
      if (!regionPolygon(cap_, region, kAnyCorner, sides_, corners_)) continue;
      const uint32_t m = uint32_t(corners_.size());
      cornerAt_.clear();
      for (uint32_t x : corners_) cornerAt_.push_back(positions_[x]);
      auto allowed = [&](const Tri& local) {
        for (int k = 0; k < 3; ++k) {
          const uint32_t i = local[k], j = local[(k + 1) % 3];
          if ((i + 1) % m == j || (j + 1) % m == i) continue;
          const uint32_t x = corners_[i], y = corners_[j];
          if (isSurfaceEdge_(x, y)) return false;
          bool outside = false;
          forEachAt(x, y, [&](uint32_t d) { outside |= !inRegion(d); });
          if (outside) return false;
        }
        return !holds || holds({corners_[local[0]], corners_[local[1]], corners_[local[2]]});
      };
      if (!triangulatePolygon(cornerAt_, n_, {}, fan_, allowed)) continue;
      for (Tri& f : fan_) f = {corners_[f[0]], corners_[f[1]], corners_[f[2]]};
      rewrite(region, fan_);
      return true;
    }
    return false;
  }
  // The flips and rewrites so far, as (cap triangle, what it was): two entries per flip.
  const std::vector<std::pair<uint32_t, Tri>>& log() const { return log_; }
  // Undoes the flips after the first mark entries of the log.
  void undoTo(size_t mark) {
    for (; log_.size() > mark; log_.pop_back()) cap_[log_.back().first] = log_.back().second;
  }

 private:
  static constexpr uint32_t kNone = 0xffffffffu;
  bool has(uint32_t c, uint32_t x, uint32_t y) const {
    const Tri& t = cap_[c];
    return (t[0] == x || t[1] == x || t[2] == x) && (t[0] == y || t[1] == y || t[2] == y);
  }
  uint32_t third(uint32_t t, uint32_t x, uint32_t y) const {  // the corner after x y in t, if t runs x y
    for (int i = 0; i < 3; ++i)
      if (cap_[t][i] == x && cap_[t][(i + 1) % 3] == y) return cap_[t][(i + 2) % 3];
    return kNone;
  }
  double turn(uint32_t a, uint32_t b, uint32_t c) const {
    return turnSeenFrom(n_, positions_[a], positions_[b], positions_[c]);
  }
  std::vector<Tri>& cap_;
  const std::vector<Vec3>& positions_;
  Vec3 n_;
  std::function<bool(uint32_t, uint32_t)> isSurfaceEdge_;
  std::vector<uint32_t> begin_, at_;           // the cap triangles at each vertex, as the cap was made
  std::vector<std::pair<uint32_t, Tri>> log_;  // the flips kept so far
  std::vector<uint32_t> touched_;              // the triangles a flip rewrote, kept or undone
  std::vector<uint32_t> corners_;              // triangulateRegion's, kept for the next call
  std::vector<std::pair<uint32_t, uint32_t>> sides_;
  std::vector<Vec3> cornerAt_;
  std::vector<Tri> fan_;
};

// A cap triangle that crosses the surface next to it (at a vertex up to rho off the plane) may hold once an
// edge of it is flipped to the other diagonal of its quad: convex seen along n, the diagonal no surface
// edge (isSurfaceEdge) nor cap edge. The cap then reaches the tilted vertex from other corners. Each
// crossing pair's cap triangle tries its edges in turn, and where the new triangles still cross, their
// edges in turn (up to kFlipDepth flips in a row); the first chain of flips after which no triangle it
// made crosses a surface triangle it touches is kept. Triangles flipped for one pair are not flipped
// for another. Then for each pair no flip held, the cap triangles around its cap triangle (it and one ring,
// then two, up to kRegionRings, while the region has at most kRegionCorners corners) are triangulated
// anew: the largest smallest angle among the triangulations whose triangles each cross no surface
// triangle at their corners and whose diagonals are no surface edge nor a cap edge outside the region.
// Returns the pairs left, whose cap triangles did not change; appends to replaced the triangles the flips
// and regions replaced, sets flipped per cap triangle they changed, and adds the flips kept to flips and
// the regions to regions.
std::vector<std::pair<uint32_t, uint32_t>> flipCapOffSurface(
    const std::vector<Vec3>& positions, const Vec3& n, const std::vector<uint8_t>& tilted,
    const std::vector<Tri>& surface, const std::function<bool(uint32_t, uint32_t)>& isSurfaceEdge,
    std::vector<Tri>& cap, const std::vector<std::pair<uint32_t, uint32_t>>& crossing, std::vector<Tri>& replaced,
    std::vector<uint8_t>& flipped, size_t& flips, size_t& regions);

}  // namespace cut::plane
