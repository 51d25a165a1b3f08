#pragma once
// Private to cut/: re-triangulating one triangle with the contour points on its edges and inside it
// (paper, section 3.3.5), by CGAL's constrained Delaunay triangulation with the contour segments as
// constraints. The only translation unit of the contour cut that includes CGAL.

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "engine/mesh.h"

namespace cut::detail {

struct TriangleInsertion {
  std::array<uint32_t, 3> corners;                         // the triangle, counter-clockwise from outside
  std::array<std::vector<uint32_t>, 3> onEdge;             // points on edge corners[i] -> corners[i+1], in order
  std::vector<uint32_t> inside;                            // points strictly inside
  std::vector<std::pair<uint32_t, uint32_t>> constraints;  // contour segments to become edges
};

// Triangles over the given vertex ids covering the triangle, oriented like it, with every constraint
// an edge. Throws engine::GeometryError when constraints cross (the contour crosses itself) or two
// points coincide.
std::vector<engine::Tri> triangulateWithContour(const std::vector<engine::Vec3>& positions,
                                                const TriangleInsertion& insertion);

}  // namespace cut::detail
