#pragma once
// Capping a planar section (paper, section 4.2): the border loops of a cut solid, projected on the
// cutting plane, triangulated by CGAL's constrained Delaunay triangulation with loops nested in loops
// taken as holes and islands (outer and inner table, foramen magnum, sinuses). The cap uses the loop
// vertices themselves, unmoved, so it stitches exactly to both parts.

#include <cstdint>
#include <memory>
#include <vector>

#include "engine/mesh.h"

namespace cut {

// Triangles over the given vertex ids, counter-clockwise seen from the side the normal points to.
// border: the section's border edges as pairs of vertex ids into positions (closed loops, any
// orientation; loops may share a vertex where the plane touches a saddle). normal: the plane's unit
// normal. Throws engine::GeometryError when the projected border crosses itself (the triangulation
// would need a vertex of its own) or when two different vertices project to the same point.
std::vector<engine::Tri> capSection(const std::vector<engine::Vec3>& positions,
                                    const std::vector<std::pair<uint32_t, uint32_t>>& border,
                                    const engine::Vec3& normal);

// Where capSection throws because the projected border crosses itself: the pairs of border edges (indices
// into border) that meet once projected on the plane, other than at a shared end, or that overlap there.
// Exact (CGAL's predicates); candidate pairs from a grid over the edges' projected bounds.
std::vector<std::pair<uint32_t, uint32_t>> crossingBorderEdges(const std::vector<engine::Vec3>& positions,
                                                               const std::vector<std::pair<uint32_t, uint32_t>>& border,
                                                               const engine::Vec3& normal);

// The same cap, kept between calls: the attempts at one planar cut differ only near the vertices they
// release, so each call after the first changes the last triangulation where the border changed (a
// vertex is the same when it projects to the same point, bit for bit) instead of building it again.
// The result is a constrained Delaunay triangulation of the new border as capSection's is; where
// points are cocircular it may pick other diagonals. A call that throws leaves nothing to reuse.
class SectionCapper {
 public:
  explicit SectionCapper(const engine::Vec3& normal);
  ~SectionCapper();
  // As capSection. isNew, when given, gets one flag per cap triangle: 1 unless the last call's cap had
  // the same triangle over the same points.
  std::vector<engine::Tri> cap(const std::vector<engine::Vec3>& positions,
                               const std::vector<std::pair<uint32_t, uint32_t>>& border,
                               std::vector<uint8_t>* isNew = nullptr);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace cut
