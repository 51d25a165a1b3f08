#pragma once
// Private to the planar cut: polygons in the plane of the cut, and the triangles at each vertex.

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

// Turn of a b c seen from +n, zero below the margin where it is not trusted: > 0 counter-clockwise.
double turnSeenFrom(const Vec3& n, const Vec3& a, const Vec3& b, const Vec3& c);

// Triangulates the simple polygon with corners at (counter-clockwise seen along n) so that its smallest
// angle is largest: dynamic programming over its diagonals, O(m^3) for m corners (a point's cap fan: m
// is small). Only triangles at the first corner may meet the inside of the segments in keepAtFirst.
// fan: m - 2 triangles of corner indices, counter-clockwise. allowed, if given, says which triangles
// (corner indices) may be used. False where there is none that the float turns trust (a corner turned
// over, a diagonal through a corner) or that allowed leaves.
bool triangulatePolygon(const std::vector<Vec3>& at, const Vec3& n,
                        const std::vector<std::pair<Vec3, Vec3>>& keepAtFirst, std::vector<Tri>& fan,
                        const std::function<bool(const Tri&)>& allowed = {});

// Per vertex (of nVertices), the triangles of tris at it: those of v are at[begin[v] .. begin[v + 1]).
void trianglesAtVertices(const std::vector<Tri>& tris, size_t nVertices, std::vector<uint32_t>& begin,
                         std::vector<uint32_t>& at);

// The polygon that the cap triangles region (indices into cap, counter-clockwise) make: its sides (the
// triangles' edges whose other direction none of them has) and its corners in order from start (a corner
// of it; kAnyCorner: the first side's). False unless the region is one simple polygon with every corner of
// its triangles on its boundary once (no vertex inside).
constexpr uint32_t kAnyCorner = 0xffffffffu;
bool regionPolygon(const std::vector<Tri>& cap, const std::vector<uint32_t>& region, uint32_t start,
                   std::vector<std::pair<uint32_t, uint32_t>>& sides, std::vector<uint32_t>& corners);

}  // namespace cut::plane
