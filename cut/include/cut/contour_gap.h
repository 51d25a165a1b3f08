#pragma once
// Closing the gap between two closed contours (paper, section 4.3): the optimal surface reconstruction
// from planar contours of Fuchs, Kedem and Uselton (1977), here as the minimum-area strip of triangles
// between two loops, found by dynamic programming over the toroidal graph of the loops' points; and the
// exact test of that strip against the surface around it (a strip that crosses the surface would leave
// both parts self-intersecting).

#include <array>
#include <cstdint>
#include <set>
#include <utility>
#include <vector>

#include "engine/mesh.h"

namespace cut {

// Triangles over vertex ids joining loop p (n >= 3) and loop q (m >= 3), both closed (last joins
// first) and running the same way round. Each strip triangle uses an edge of p as p[i] -> p[i+1] or an
// edge of q as q[j+1] -> q[j], so the strip closes a surface whose border runs p backwards and q
// forwards. The start pair is p[0] and the closest point of q. Triangles in forbidden (vertex ids in
// increasing order) are never used; empty when no strip avoids them. Cost O(n m) time and memory.
std::vector<engine::Tri> minimumAreaStrip(const std::vector<engine::Vec3>& positions, const std::vector<uint32_t>& p,
                                          const std::vector<uint32_t>& q,
                                          const std::set<std::array<uint32_t, 3>>& forbidden = {});

// The strip triangles (indices into strip, increasing) that cross a surface triangle or another strip
// triangle, with exact predicates (CGAL): pairs without a common vertex cross when they meet at all;
// pairs sharing a vertex or an edge as in the plane cut's cap test (an opposite edge meets the other
// triangle; coplanar triangles fold onto each other). candidates[s]: the surface triangles (indices
// into surface) near strip triangle s; surface must hold every triangle with a vertex on the strip.
// Cost: the strip and the surface given, whatever the size of positions.
std::vector<uint32_t> crossingStripTriangles(const std::vector<engine::Vec3>& positions,
                                             const std::vector<engine::Tri>& strip,
                                             const std::vector<engine::Tri>& surface,
                                             const std::vector<std::vector<uint32_t>>& candidates);

}  // namespace cut
