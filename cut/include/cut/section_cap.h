#pragma once
// Capping a planar section (paper, section 4.2): the border loops of a cut solid, projected on the
// cutting plane, triangulated by CGAL's constrained Delaunay triangulation with loops nested in loops
// taken as holes and islands (outer and inner table, foramen magnum, sinuses). The cap uses the loop
// vertices themselves, unmoved, so it stitches exactly to both parts.

#include <cstdint>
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

}  // namespace cut
