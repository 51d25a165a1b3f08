#pragma once
// Private to the planar cut, not the paper's: where input vertices lie near a point within rho of the
// plane, so that the cut can keep its new vertices rho away from input ones.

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

#include "cut/section_cap.h"
#include "flat_map.h"
#include "plane/section.h"

namespace cut::plane {

// The grid cell of coordinate x (in cells), held in range where a tiny rho makes x huge or infinite.
inline int64_t cellIndex(double x) { return int64_t(std::clamp(std::floor(x), -4.0e18, 4.0e18)); }

// Whether an input vertex lies within rho of a point that is itself within rho of the plane: through the
// target's tree, or else among the input vertices within 2 rho of the plane (no other can be), kept on a
// grid of cubes 2 rho wide, of which a ball of radius rho meets at most eight.
class InputVerticesNear {
 public:
  InputVerticesNear(const CutTarget& target, double rho) : target_(target), rho_(rho) {}
  // Without a tree: keeps the input vertices within 2 rho of the plane, given each one's signed distance
  // from it (mm).
  void keepNearPlane(const std::vector<double>& distances) {
    const std::vector<Vec3>& positions = target_.mesh().positions;
    for (uint32_t v = 0; v < distances.size(); ++v)
      if (std::abs(distances[v]) <= 2.0 * rho_ && target_.isReferenced(v))
        kept_.emplace_back(keyOf(cellOf(positions[v])), v);
    std::sort(kept_.begin(), kept_.end());
  }
  bool any(const Vec3& p) const {
    auto far = [&](const Vec3& x) { return !(glm::length(x - p) < rho_); };  // goes on while true
    if (target_.tree()) return !forEachInBox(p - Vec3(rho_), p + Vec3(rho_), far);
    const Vec3 c = cellOf(p - Vec3(rho_));
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        for (int k = 0; k < 2; ++k)
          if (!forEachKeptIn(c + Vec3(i, j, k), far)) return true;
    return false;
  }
  // Calls f(position) for every input vertex within rho of the segment p q (of points within rho of the
  // plane), and maybe some others: through the tree, or the kept vertices in the cells around points of
  // the segment rho apart (a vertex within rho of the segment lies within 1.5 rho of one).
  template <class F>
  void forEachNearSegment(const Vec3& p, const Vec3& q, F&& f) const {
    auto every = [&](const Vec3& x) { return f(x), true; };
    if (target_.tree()) {
      forEachInBox(glm::min(p, q) - Vec3(rho_), glm::max(p, q) + Vec3(rho_), every);
      return;
    }
    const int steps = int(std::min(1e6, std::ceil(glm::length(q - p) / rho_)));
    for (int s = 0; s <= steps; ++s) {
      const Vec3 c = glm::floor(cellOf(p + (q - p) * (double(s) / std::max(steps, 1))));
      for (int i = -1; i <= 1; ++i)
        for (int j = -1; j <= 1; ++j)
          for (int k = -1; k <= 1; ++k) forEachKeptIn(c + Vec3(i, j, k), every);
    }
  }

 private:
  // Calls f(position) for the corners of the tree's triangles whose boxes meet [lo, hi], while f returns
  // true: false where f stopped it.
  template <class F>
  bool forEachInBox(const Vec3& lo, const Vec3& hi, F&& f) const {
    const std::vector<Vec3>& positions = target_.mesh().positions;
    bool going = true;
    target_.tree()->visit(
        [&](const Vec3& a, const Vec3& b) {
          return going && glm::all(glm::lessThanEqual(a, hi)) && glm::all(glm::lessThanEqual(lo, b));
        },
        [&](uint32_t t) {
          for (uint32_t v : target_.mesh().triangles[t])
            if (going) going = f(positions[v]);
        });
    return going;
  }
  // Calls f(position) for the kept vertices in the cell at c (in cells), while f returns true: false where
  // f stopped it.
  template <class F>
  bool forEachKeptIn(const Vec3& c, F&& f) const {
    const uint64_t key = keyOf(c);
    for (auto it = std::lower_bound(kept_.begin(), kept_.end(), std::make_pair(key, uint32_t(0)));
         it != kept_.end() && it->first == key; ++it)
      if (!f(target_.mesh().positions[it->second])) return false;
    return true;
  }
  Vec3 cellOf(const Vec3& p) const { return p / (2.0 * rho_); }  // in cells
  // The key of the cell at c (in cells); cells whose keys collide share a list, the distance test sorts
  // them out.
  static uint64_t keyOf(const Vec3& c) {
    uint64_t h = 0;
    for (int i = 0; i < 3; ++i) h = (h ^ uint64_t(cellIndex(c[i]))) * 0x9E3779B97F4A7C15ull;
    return h;
  }
  const CutTarget& target_;
  double rho_;
  std::vector<std::pair<uint64_t, uint32_t>> kept_;  // (key of the cell, input vertex), sorted
};

// The section's input vertices within rho of the plane, on a grid in the plane of cells 2 rho wide: a
// point on the plane within rho of an input vertex can only be near one of these, and a disc of radius
// rho meets at most four cells.
class BandVertices {
 public:
  BandVertices(const std::vector<Vec3>& positions, const std::vector<double>& dist, uint32_t nInput, const Vec3& n,
               double rho)
      : rho_(rho) {
    planeBasis(n, u_, w_);
    for (uint32_t v = 0; v < nInput; ++v)
      if (std::abs(dist[v]) <= rho) {
        const auto [x, y] = inCells(positions[v]);
        cells_.push_back({key(cellIndex(x), cellIndex(y)), positions[v]});
      }
    std::sort(cells_.begin(), cells_.end(), [](const Entry& a, const Entry& b) { return a.cell < b.cell; });
    firstIn_.reset(cells_.size());
    for (size_t k = cells_.size(); k-- > 0;) firstIn_.insert(cells_[k].cell, uint32_t(k));
  }
  // Calls f(position) for each of them within r <= 2 rho of p, while f returns true.
  template <class F>
  void forEachWithin(const Vec3& p, double r, F&& f) const {
    if (cells_.empty()) return;
    const auto [x, y] = inCells(p);
    const double reach = r / (2.0 * rho_);
    for (int64_t i = cellIndex(x - reach); i <= cellIndex(x + reach); ++i)
      for (int64_t j = cellIndex(y - reach); j <= cellIndex(y + reach); ++j) {
        const uint32_t* first = firstIn_.find(key(i, j));
        for (size_t k = first ? *first : cells_.size(); k < cells_.size() && cells_[k].cell == key(i, j); ++k)
          if (glm::length(cells_[k].position - p) < r && !f(cells_[k].position)) return;
      }
  }
  // Whether one of them lies within rho of p.
  bool any(const Vec3& p) const {
    bool found = false;
    forEachWithin(p, rho_, [&](const Vec3&) { return !(found = true); });
    return found;
  }

 private:
  struct Entry {
    uint64_t cell;
    Vec3 position;
  };
  std::pair<double, double> inCells(const Vec3& p) const {
    return {glm::dot(p, u_) / (2 * rho_), glm::dot(p, w_) / (2 * rho_)};
  }
  static uint64_t key(int64_t i, int64_t j) { return uint64_t(i & 0xffffffff) << 32 | uint64_t(j & 0xffffffff); }
  double rho_;
  Vec3 u_, w_;
  std::vector<Entry> cells_;                     // sorted by cell
  detail::FlatMap<uint64_t, uint32_t> firstIn_;  // cell -> its first entry in cells_
};

}  // namespace cut::plane
