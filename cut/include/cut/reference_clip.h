#pragma once
// CGAL's clip with clip_volume(true), the peer that `skullcut bench plane` measures against: the
// closed part of a closed mesh on the side opposite the plane's normal (our "below" side). Much
// slower than cutByPlane; for benchmarks and as a referee, not for the workbench.

#include "cut/plane_cut.h"
#include "engine/mesh.h"

namespace cut {

// Precondition: closed, manifold mesh. Throws CutError when CGAL's clip fails or gives an open result.
engine::TriMesh clipWithCgal(const engine::TriMesh& mesh, const Plane& plane);

}  // namespace cut
