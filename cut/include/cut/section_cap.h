#pragma once
// Capping a planar section (paper, section 4.2): the border loops of a cut solid, projected on the
// cutting plane, triangulated by a constrained Delaunay triangulation with loops nested in loops taken
// as holes and islands (outer and inner table, foramen magnum, sinuses). The cap uses the loop
// vertices themselves, unmoved, so it stitches exactly to both parts. Where every border edge is an
// edge of the points' Delaunay triangulation (short edges, loops apart: most sections; 88% of the
// property test's caps), that is the constrained one, and our own incremental Delaunay triangulation
// (flat arrays, exact predicates) gives it in about half CGAL's time; otherwise CGAL's constrained
// Delaunay triangulation does.

#include <array>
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

// An orthonormal basis (u, v) of the plane with the given unit normal, u x v = normal: the coordinates
// the cap is triangulated in.
void planeBasis(const engine::Vec3& normal, engine::Vec3& u, engine::Vec3& v);

// Caps for the attempts at one planar cut, which differ only near the vertices they release: each
// call after the first takes the vertices that went out of the last call's Delaunay triangulation and
// puts the new ones in, rather than building it again (a vertex is the same when it projects to the
// same point, bit for bit), and tells which of its cap triangles the last cap lacked, so that only
// those are checked again. Where points are cocircular the diagonals may differ from a fresh build's.
// A call that throws leaves nothing to reuse.
class SectionCapper {
 public:
  explicit SectionCapper(const engine::Vec3& normal);
  ~SectionCapper();
  // As capSection. isNew, when given, gets one flag per cap triangle: 1 unless the last call's cap had
  // the same triangle over the same points.
  std::vector<engine::Tri> cap(const std::vector<engine::Vec3>& positions,
                               const std::vector<std::pair<uint32_t, uint32_t>>& border,
                               std::vector<uint8_t>* isNew = nullptr);
  // The caller changed triangle t of the last call's cap (in the caller's ids, over positions as then):
  // the next call's isNew counts that triangle new should it make it again.
  void forget(const std::vector<engine::Vec3>& positions, const engine::Tri& t);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

namespace detail {
// Delaunay triangles of points in the plane (at least 3), with exact predicates. corners: 3 per
// triangle, counter-clockwise; opposite: per halfedge (triangle e / 3, from corner e to the next), the
// same edge in the other triangle, or 0xffffffff where no triangle is on the other side. Every triangle
// has an empty circumcircle; near the convex hull a few Delaunay triangles may be missing (the points
// are triangulated inside a triangle far around them, whose own triangles are dropped). False, with
// nothing made, where two points are the same: the caller falls back on CGAL, which refuses them.
// Expected O(n log n).
bool delaunayTriangles(const std::vector<std::array<double, 2>>& points, std::vector<uint32_t>& corners,
                       std::vector<uint32_t>& opposite);
}  // namespace detail

}  // namespace cut
