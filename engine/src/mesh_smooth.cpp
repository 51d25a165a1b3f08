#include "engine/mesh_smooth.h"

#include <string>
#include <thread>
#include <vector>

#include "engine/error.h"
#include "engine/mesh_topology.h"

namespace engine {

namespace {

// Below this many vertices a second thread costs more than it saves.
constexpr size_t kMinVerticesPerThread = 20000;

// dst[v] = src[v] + factor * (mean of src over the ring of v - src[v]) for v in [begin, end); fixed vertices copied.
void umbrellaStep(const std::vector<Vec3>& src, std::vector<Vec3>& dst, const VertexRings& rings,
                  const std::vector<char>& fixed, double factor, size_t begin, size_t end) {
  for (size_t v = begin; v < end; ++v) {
    if (fixed[v]) {
      dst[v] = src[v];
      continue;
    }
    const uint32_t r0 = rings.offsets[v], r1 = rings.offsets[v + 1];
    Vec3 sum(0.0);
    for (uint32_t r = r0; r < r1; ++r) sum += src[rings.ring[r]];
    const Vec3 mean = sum / double(r1 - r0);
    dst[v] = src[v] + factor * (mean - src[v]);
  }
}

}  // namespace

void smoothTaubin(TriMesh& mesh, const TaubinParams& p) {
  if (p.iterations < 0) throw GeometryError("smoothTaubin: iterations " + std::to_string(p.iterations) + " < 0");
  if (!(p.lambda > 0.0 && p.lambda < 1.0))
    throw GeometryError("smoothTaubin: lambda " + std::to_string(p.lambda) + " is not in (0, 1)");
  if (!(p.mu > -1.0 && p.mu < 0.0))
    throw GeometryError("smoothTaubin: mu " + std::to_string(p.mu) + " is not in (-1, 0)");
  if (p.iterations == 0 || mesh.empty()) return;
  mesh.validate();

  const size_t nV = mesh.nVertices();
  const VertexRings rings = vertexRings(mesh);
  const MeshAdjacency adjacency(mesh);

  // Border and non-manifold edges keep their vertices: moving them would shrink holes and open seams.
  std::vector<char> fixed(nV, 0);
  for (size_t v = 0; v < nV; ++v)
    if (rings.offsets[v + 1] == rings.offsets[v]) fixed[v] = 1;
  for (uint32_t h = 0; h < adjacency.nHalfEdges(); ++h) {
    const uint32_t o = adjacency.opposite(h);
    if (o == kBorder || o == kNonManifold) {
      const Tri& tri = mesh.triangles[triangleOf(h)];
      fixed[tri[h % 3]] = 1;
      fixed[tri[(h % 3 + 1) % 3]] = 1;
    }
  }

  std::vector<Vec3> a = std::move(mesh.positions);
  std::vector<Vec3> b(nV);
  const bool twoThreads = nV >= 2 * kMinVerticesPerThread && std::thread::hardware_concurrency() >= 2;
  const size_t half = nV / 2;
  auto step = [&](const std::vector<Vec3>& src, std::vector<Vec3>& dst, double factor) {
    if (!twoThreads) {
      umbrellaStep(src, dst, rings, fixed, factor, 0, nV);
      return;
    }
    // Each thread writes only its half of dst and reads src, so no synchronisation beyond the join.
    std::thread upper([&] { umbrellaStep(src, dst, rings, fixed, factor, half, nV); });
    umbrellaStep(src, dst, rings, fixed, factor, 0, half);
    upper.join();
  };
  for (int it = 0; it < p.iterations; ++it) {
    step(a, b, p.lambda);
    step(b, a, p.mu);
  }
  mesh.positions = std::move(a);
}

}  // namespace engine
