#pragma once
// Closing the gap between two closed contours (paper, section 4.3): the optimal surface reconstruction
// from planar contours of Fuchs, Kedem and Uselton (1977), here as the minimum-area strip of triangles
// between two loops, found by dynamic programming over the toroidal graph of the loops' points.

#include <cstdint>
#include <vector>

#include "engine/mesh.h"

namespace cut {

// Triangles over vertex ids joining loop p (n >= 3) and loop q (m >= 3), both closed (last joins
// first) and running the same way round. Each strip triangle uses an edge of p as p[i] -> p[i+1] or an
// edge of q as q[j+1] -> q[j], so the strip closes a surface whose border runs p backwards and q
// forwards. The start pair is p[0] and the closest point of q. Cost O(n m) time and memory.
std::vector<engine::Tri> minimumAreaStrip(const std::vector<engine::Vec3>& positions, const std::vector<uint32_t>& p,
                                          const std::vector<uint32_t>& q);

}  // namespace cut
