#include "engine/mesh_subdivide.h"

#include <algorithm>
#include <unordered_map>

namespace engine {

TriMesh subdivideMidpoint(const TriMesh& mesh, int levels) {
  TriMesh out = mesh;
  for (int level = 0; level < levels; ++level) {
    TriMesh next;
    next.positions = out.positions;
    next.triangles.reserve(4 * out.nTriangles());
    std::unordered_map<uint64_t, uint32_t> midpoint;
    midpoint.reserve(2 * out.nTriangles());
    auto mid = [&](uint32_t a, uint32_t b) {
      const uint64_t key = uint64_t(std::min(a, b)) << 32 | std::max(a, b);
      auto [it, inserted] = midpoint.try_emplace(key, uint32_t(next.positions.size()));
      if (inserted) next.positions.push_back(0.5 * (out.positions[a] + out.positions[b]));
      return it->second;
    };
    for (const Tri& t : out.triangles) {
      const uint32_t ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
      next.triangles.push_back({t[0], ab, ca});
      next.triangles.push_back({ab, t[1], bc});
      next.triangles.push_back({ca, bc, t[2]});
      next.triangles.push_back({ab, bc, ca});
    }
    out = std::move(next);
  }
  return out;
}

}  // namespace engine
