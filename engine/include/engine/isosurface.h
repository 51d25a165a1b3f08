#pragma once
// Isosurface extraction: marching cubes with a face-consistent case table, giving a closed, manifold,
// outward-oriented mesh with no degenerate triangle.
//
// The 256-case table is generated at start-up from one rule rather than typed in: on a face whose two
// diagonal corners are inside (the ambiguous face), the inside corners are kept apart. Both cubes that
// share a face apply the rule to the same four values, so their contours meet and the surface has no
// crack. Each contour loop is triangulated as a fan whose diagonals never join two points of one cube
// face (a loop where no such fan exists gets a centre vertex), so no edge is shared by four triangles.
// Samples outside the grid count as outside: bone touching the volume's border is closed there.
// Vertices stay at least kMinEdgeFraction of a voxel away from grid points, so no triangle collapses.

#include <functional>

#include "engine/mesh.h"
#include "engine/volume.h"

namespace engine {

struct IsosurfaceParams {
  double iso = 0.0;  // samples >= iso are inside (bone); NaN samples are outside
  int threads = 2;   // slabs along z are split between this many threads
};

// Fraction of a voxel edge that an isosurface vertex keeps from the grid points at its ends.
constexpr double kMinEdgeFraction = 0.01;

// Mesh of the boundary of {x : volume(x) >= iso}, in millimetres (origin and spacing applied).
// Cost: one bit per voxel to classify, then work in proportion to the cells the surface crosses.
TriMesh extractIsosurface(const Volume& volume, const IsosurfaceParams& params);

// Trilinear resampling to a grid of nx * ny * nz samples spanning the same extent (for benchmarks
// and for finer meshes from coarse CTs).
Volume resampleTrilinear(const Volume& volume, int nx, int ny, int nz);

}  // namespace engine
