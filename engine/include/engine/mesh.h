#pragma once
// TriMesh: the compact indexed triangle mesh every layer shares.
//   positions  #V, in millimetres, double precision (volumes must add up to 1e-9 relative)
//   triangles  #T, three vertex indices each, counter-clockwise seen from outside
// Plain data: derived structures (adjacency, tree) are built on demand by their own headers.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

namespace engine {

using Vec3 = glm::dvec3;
using Tri = std::array<uint32_t, 3>;

struct Aabb {
  Vec3 lo{1e300, 1e300, 1e300};
  Vec3 hi{-1e300, -1e300, -1e300};
  // Inline: the cut's pieces and the trees extend boxes by every corner they pass.
  void extend(const Vec3& p) { lo = glm::min(lo, p), hi = glm::max(hi, p); }
  void extend(const Aabb& b) { lo = glm::min(lo, b.lo), hi = glm::max(hi, b.hi); }
  bool empty() const { return lo.x > hi.x; }
  Vec3 size() const { return empty() ? Vec3(0.0) : hi - lo; }
  Vec3 center() const { return 0.5 * (lo + hi); }
};

struct TriMesh {
  std::vector<Vec3> positions;
  std::vector<Tri> triangles;

  size_t nVertices() const { return positions.size(); }
  size_t nTriangles() const { return triangles.size(); }
  bool empty() const { return triangles.empty(); }
  Aabb bounds() const;
  // Throws GeometryError naming the first index out of range or non-finite coordinate.
  void validate() const;
  bool operator==(const TriMesh&) const = default;
};

}  // namespace engine
