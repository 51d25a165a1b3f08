#pragma once
// Quadric edge-collapse decimation that keeps a closed manifold mesh closed and manifold
// (M. Garland and P. Heckbert, "Surface simplification using quadric error metrics", SIGGRAPH 1997,
// sections 4-5; link condition of T. Dey et al., "Topology preserving edge contraction", 1999).

#include <cstddef>

#include "engine/mesh.h"

namespace engine {

// Stops at whichever comes first: targetTriangles reached, the next collapse would exceed maxError, or no
// edge can be collapsed without breaking a guarantee below. With neither a target nor a bound nothing is done.
struct DecimateParams {
  size_t targetTriangles = 0;  // stop at or below this many triangles; 0 = no count target (maxError decides)
  double maxError = 0.0;       // mm, bound on the quadric error sqrt(Q(v)) of every moved vertex; 0 = none
  double minAngleDeg = 5.0;    // degrees: a new triangle's smallest angle may not fall below this, or below
                               // the smallest angle of the triangles it replaces when those were worse already
  double minNormalDot = 0.2;   // cosine: a triangle's unit normal may not turn further than this (no flips)
};

struct DecimateResult {
  size_t collapses = 0;
  size_t trianglesBefore = 0, trianglesAfter = 0;
  size_t verticesBefore = 0, verticesAfter = 0;
  double maxQuadricError = 0.0;  // mm, the largest sqrt(Q(v)) over the collapses done
};

// Collapses edges in order of their quadric cost (a priority queue with lazy deletion by version stamps),
// placing the merged vertex at the quadric minimum, or at the best of both endpoints and the midpoint where
// the 3x3 system is ill-conditioned or its minimum lies farther than the edge length from the midpoint.
// Quadrics are sums of unweighted squared plane distances, so sqrt(Q(v)) <= maxError bounds the distance
// from each merged vertex to the plane of every input triangle that was merged into it.
// A collapse is refused when it would
//   - break the link condition (the endpoints' common neighbours are not exactly the two opposite vertices),
//   - collapse a tetrahedron (components of 4 or fewer vertices are kept as they are),
//   - flip or nearly flip a triangle (minNormalDot), or create a degenerate or needle triangle (minAngleDeg),
//   - touch a border vertex or a non-manifold vertex (open meshes keep their border edges exactly).
// So a closed, manifold, consistently oriented mesh stays closed, manifold and oriented with the same Euler
// characteristic per component. The output is compacted: no unused vertices, vertices keep their relative
// order, positions of unmoved vertices are bit-identical. O(#T log #T): the CT skull at 967k triangles
// to 242k in about 2.6 s of one core.
// Precondition: edge-manifold (no edge of three or more triangles); throws GeometryError otherwise, or on
// an out-of-range index, a non-finite coordinate or a parameter out of range. The mesh is then unchanged.
DecimateResult decimate(TriMesh& mesh, const DecimateParams& p);

}  // namespace engine
