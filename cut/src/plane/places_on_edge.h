#pragma once
// Private to the planar cut, not the paper's: the places on an edge within rho of the plane and rho from
// given corners.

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

#include "plane/section.h"

namespace cut::plane {

// The parameters t in [0, 1] of the points A + t (B - A) nearest t = now on either side of it (at or
// below now, and above) that lie within rho of the plane (the ends' signed distances da and db, on
// either side of it) and at least rho from every point forEachCorner(f) gives f: the nearer first, -1
// where there is none. The candidates are now itself, the ends of the band and the points a hair over rho
// from a corner.
template <class ForEachCorner>
std::array<double, 2> placesOnEdge(const Vec3& A, const Vec3& B, double da, double db, double rho, double now,
                                   ForEachCorner&& forEachCorner) {
  const double keep = rho * (1.0 + 1e-6);
  const Vec3 E = B - A;
  const double lengthSquared = glm::dot(E, E);
  if (!(lengthSquared > 0.0)) return {-1.0, -1.0};
  // The plane's band: |da + t (db - da)| <= rho.
  const double slope = db - da;
  double lo = (-rho - da) / slope, hi = (rho - da) / slope;
  if (lo > hi) std::swap(lo, hi);
  lo = std::max(lo, 0.0), hi = std::min(hi, 1.0);
  std::vector<double> stops{now, lo, hi};
  forEachCorner([&](const Vec3& c) {
    // |A + t E - c| = keep at the roots of |E|^2 t^2 + 2 t E.(A - c) + |A - c|^2 - keep^2.
    const Vec3 ac = A - c;
    const double half = glm::dot(E, ac), disc = half * half - lengthSquared * (glm::dot(ac, ac) - keep * keep);
    if (disc <= 0.0) return;
    const double root = std::sqrt(disc);
    stops.push_back((-half - root) / lengthSquared);
    stops.push_back((-half + root) / lengthSquared);
  });
  double below = -1.0, above = -1.0;  // the nearest clear stops at or below now, and above it
  for (const double t : stops) {
    if (t < lo || t > hi || (t <= now ? below >= 0.0 && t <= below : above >= 0.0 && t >= above)) continue;
    const Vec3 q = A + t * E;
    bool clear = std::abs(da + t * slope) <= rho;
    forEachCorner([&](const Vec3& c) { clear &= glm::length(c - q) >= rho; });
    if (clear) (t <= now ? below : above) = t;
  }
  if (below < 0.0 || (above >= 0.0 && above - now < now - below)) std::swap(below, above);
  return {below, above};
}

}  // namespace cut::plane
