#pragma once
// Points spread evenly over a mesh's surface for the point-penetration collision test (paper 2.2):
// area-weighted candidates, thinned Poisson-disk-like to one per cell of a grid, then ordered
// coarse to fine so that every prefix is itself spread over the whole surface. The collision step
// uses a prefix whose length adapts to its time budget.

#include <cstdint>
#include <vector>

#include "engine/mesh.h"

namespace haptic {

using engine::Vec3;

struct SurfaceSample {
  Vec3 point;   // [mm] on the surface, in the mesh's frame
  Vec3 normal;  // unit, the triangle's outward normal
};

// About count samples (fewer only on a mesh with fewer triangles than count / 4), deterministic for
// a seed. Cost O(#T + count log count).
std::vector<SurfaceSample> surfaceSamples(const engine::TriMesh& mesh, size_t count, uint32_t seed = 1);

}  // namespace haptic
