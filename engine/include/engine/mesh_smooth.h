#pragma once
// Taubin lambda|mu smoothing: removes the staircase and noise of a marching-cubes surface without the
// shrinkage of plain Laplacian smoothing (G. Taubin, "A signal processing approach to fair surface design",
// SIGGRAPH 1995, section 4).

#include "engine/mesh.h"

namespace engine {

// One iteration is a shrinking step with lambda > 0 followed by an inflating step with mu < -lambda.
// The pass-band frequency is k_pb = 1/lambda + 1/mu (0.113 for the defaults): shapes coarser than a few
// edge lengths pass unchanged, voxel steps and noise are damped.
struct TaubinParams {
  int iterations = 10;  // lambda|mu pairs; 0 leaves the mesh as it is
  double lambda = 0.5;  // in (0, 1)
  double mu = -0.53;    // in (-1, 0); |mu| > lambda for no shrinkage, a smaller |mu| shrinks
};

// Moves every vertex by the umbrella operator (uniform weights over its one-ring, vertexRings()), lambda
// then mu, `iterations` times. Vertices on the border, on a non-manifold edge, and vertices used by no
// triangle stay fixed. Topology (triangles, vertex count) is unchanged; only positions move.
// Volume: on closed CT bone meshes the defaults change it by well under 1% (the libcgal-demo CT skull: +0.18% at
// its 3.9 mm voxels, +0.01% resampled to 320^3; most libcgal-demo meshes above 5000 triangles within 0.4%).
// \bug Features only a few edges across do change: coarse CAD edges shrink (a 12-triangle cube loses 99%), tubes
// about 16 edges round sit just under the pass band and swell (up to +3.4%, knot2.off).
// Runs on two threads, each moving one half of the vertex range from a double buffer, so the result does not
// depend on the thread count. O(#T) per iteration (1M triangles, 10 iterations: about 0.4 s).
// Throws GeometryError when a parameter is outside the ranges above or an index is out of range.
void smoothTaubin(TriMesh& mesh, const TaubinParams& p = {});

}  // namespace engine
