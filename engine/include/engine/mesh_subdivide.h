#pragma once
// Midpoint subdivision: each triangle into four, one new vertex at each edge's midpoint shared by
// the edge's two triangles, so a closed mesh stays closed and the surface (and its volume) is
// unchanged. For benchmarks at a chosen size, and test shapes.

#include "engine/mesh.h"

namespace engine {

// levels times 1-to-4 subdivision: 4^levels times the triangles. Orientation is kept.
TriMesh subdivideMidpoint(const TriMesh& mesh, int levels = 1);

}  // namespace engine
