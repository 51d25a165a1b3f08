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
// loops: closed loops of vertex ids into positions (any orientation). normal: the plane's unit normal.
// Throws engine::GeometryError when the projected loops touch or cross (the triangulation would need
// a vertex of its own) or when two loop vertices project to the same point.
std::vector<engine::Tri> capSection(const std::vector<engine::Vec3>& positions,
                                    const std::vector<std::vector<uint32_t>>& loops, const engine::Vec3& normal);

}  // namespace cut
