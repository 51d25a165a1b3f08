#include "engine/mesh.h"

#include <cmath>

#include <glm/common.hpp>

#include "engine/error.h"

namespace engine {

Aabb TriMesh::bounds() const {
  Aabb b;
  for (const Vec3& p : positions) b.extend(p);
  return b;
}

void TriMesh::validate() const {
  for (size_t i = 0; i < positions.size(); ++i) {
    const Vec3& p = positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw GeometryError("vertex " + std::to_string(i) + " has a non-finite coordinate");
  }
  const size_t n = positions.size();
  for (size_t t = 0; t < triangles.size(); ++t)
    for (uint32_t v : triangles[t])
      if (v >= n)
        throw GeometryError("triangle " + std::to_string(t) + " refers to vertex " + std::to_string(v) + " of " +
                            std::to_string(n));
}

}  // namespace engine
