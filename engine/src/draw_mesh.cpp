#include "engine/draw_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/geometric.hpp>
#include <meshoptimizer.h>

namespace engine {

namespace {

constexpr size_t kStride = DrawMesh::kFloatsPerVertex * sizeof(float);

// Vertex-cache order of the triangles, then the vertices in order of first use (compacted: unused
// vertices are dropped).
void optimizeOrder(DrawMesh& m) {
  std::vector<uint32_t> ordered(m.indices.size());
  meshopt_optimizeVertexCache(ordered.data(), m.indices.data(), m.indices.size(), m.nVertices());
  std::vector<float> vertices(m.vertices.size());
  const size_t used = meshopt_optimizeVertexFetch(vertices.data(), ordered.data(), ordered.size(), m.vertices.data(),
                                                  m.nVertices(), kStride);
  vertices.resize(used * DrawMesh::kFloatsPerVertex);
  m.vertices = std::move(vertices);
  m.indices = std::move(ordered);
}

}  // namespace

DrawMesh makeDrawMesh(const TriMesh& mesh, bool optimize) {
  std::vector<glm::vec3> normals(mesh.nVertices(), glm::vec3(0.0f));
  for (const Tri& t : mesh.triangles) {
    const Vec3 n = glm::cross(mesh.positions[t[1]] - mesh.positions[t[0]], mesh.positions[t[2]] - mesh.positions[t[0]]);
    for (uint32_t v : t) normals[v] += glm::vec3(n);
  }
  DrawMesh out;
  out.vertices.resize(mesh.nVertices() * DrawMesh::kFloatsPerVertex);
  for (size_t i = 0; i < mesh.nVertices(); ++i) {
    const glm::vec3 n = glm::length(normals[i]) > 0.0f ? glm::normalize(normals[i]) : glm::vec3(0.0f, 0.0f, 1.0f);
    const glm::vec3 p(mesh.positions[i]);
    std::memcpy(&out.vertices[i * DrawMesh::kFloatsPerVertex], &p, sizeof(p));
    std::memcpy(&out.vertices[i * DrawMesh::kFloatsPerVertex + 3], &n, sizeof(n));
  }
  out.indices.resize(mesh.nTriangles() * 3);
  std::memcpy(out.indices.data(), mesh.triangles.data(), out.indices.size() * sizeof(uint32_t));
  if (optimize && !out.indices.empty()) optimizeOrder(out);
  return out;
}

DrawMesh makeProxyDrawMesh(const DrawMesh& full, const ProxyParams& params) {
  const size_t triangles = full.nTriangles();
  if (triangles < params.minTriangles || triangles == 0) return {};
  const size_t target = std::max(params.targetTriangles, size_t(std::ceil(params.keepFraction * double(triangles))));
  DrawMesh proxy;
  proxy.indices.resize(full.indices.size());
  float error = 0.0f;
  const size_t kept = meshopt_simplify(proxy.indices.data(), full.indices.data(), full.indices.size(),
                                       full.vertices.data(), full.nVertices(), kStride, target * 3,
                                       float(params.maxError), 0, &error);
  if (kept == 0 || kept > full.indices.size() * 3 / 4) return {};
  proxy.indices.resize(kept);
  proxy.vertices = full.vertices;  // the kept vertices keep their positions and full's normals
  optimizeOrder(proxy);
  return proxy;
}

}  // namespace engine
