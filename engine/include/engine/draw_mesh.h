#pragma once
// DrawMesh: a fragment's mesh as the renderer uploads it, and its interaction proxy.
//   vertices  #V x 6 floats: position [mm] and unit smooth normal, interleaved
//   indices   #T x 3, counter-clockwise, in the order the GPU draws them
// The full DrawMesh has exactly the mesh's triangles (only their order and the vertices' order may
// differ), so it draws the same image. The proxy is a simplified copy (meshoptimizer's meshopt_simplify)
// drawn while the view moves on a renderer too slow for the full mesh; it never leaves the renderer:
// picking, cutting and haptics read the FragmentGeometry itself.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/mesh.h"

namespace engine {

struct DrawMesh {
  static constexpr size_t kFloatsPerVertex = 6;
  std::vector<float> vertices;
  std::vector<uint32_t> indices;
  size_t nVertices() const { return vertices.size() / kFloatsPerVertex; }
  size_t nTriangles() const { return indices.size() / 3; }
};

// The mesh with area-weighted smooth normals (a vertex of no area gets +z). With optimizeOrder the
// triangles are reordered for the post-transform vertex cache (meshopt_optimizeVertexCache) and the
// vertices in order of first use (meshopt_optimizeVertexFetch): llvmpipe then draws the 1M-triangle CT
// skull in 0.7 of the time; without it the mesh's own order is kept (one image: not worth the pass).
DrawMesh makeDrawMesh(const TriMesh& mesh, bool optimizeOrder);

struct ProxyParams {
  size_t minTriangles = 200000;    // meshes with fewer triangles get no proxy: they draw fast enough
  double keepFraction = 0.1;       // the proxy aims at this fraction of the triangles ...
  size_t targetTriangles = 60000;  // ... or this many, whichever is more
  double maxError = 0.004;         // relative to the mesh's extent: the simplification stops before
                                   // moving the surface further (0.8 mm on a 200 mm skull)
};

// The interaction proxy of full (a DrawMesh made by makeDrawMesh from the same mesh): meshopt_simplify's
// edge collapses towards the target within maxError, keeping the kept vertices' positions and full's
// smooth normals (so the shading is the full mesh's), vertex-cache ordered and compacted. Empty when the
// mesh is under minTriangles or the simplification does not reach 3/4 of its triangles (not worth a
// second mesh). The slowest step of a fragment's meshes: in `bench render` the 1.03M-triangle skull's
// proxy was on screen 3.3 to 4.8 s after its first frame on the shared 2-core machine (load 13 to 17).
DrawMesh makeProxyDrawMesh(const DrawMesh& full, const ProxyParams& params = {});

}  // namespace engine
