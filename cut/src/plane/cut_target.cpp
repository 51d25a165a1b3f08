// The target of planar cuts: a mesh with its adjacency, components and patches, built once.
#include "cut/plane_cut.h"

#include <stdexcept>

#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"
#include "plane/separate.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <optional>
#include <string>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

namespace cut {

using engine::Tri;
using engine::TriMesh;
using plane::Floods;


CutTarget::CutTarget(const TriMesh& mesh, const engine::AabbTree* tree)
    : mesh_(&mesh),
      tree_(tree),
      adjacency_(mesh),
      components_(engine::connectedComponents(mesh, adjacency_)),
      volume_(engine::signedVolume(mesh)),
      area_(engine::surfaceArea(mesh)),
      referenced_(mesh.nVertices(), 0),
      componentBegin_(components_.count + 1, 0),
      componentOrder_(mesh.nTriangles()),
      componentVolume_(components_.count, 0.0),
      componentBounds_(components_.count) {
  if (tree && &tree->mesh() != &mesh) throw std::invalid_argument("CutTarget: the tree is of another mesh");
  for (uint32_t t = 0; t < mesh.nTriangles(); ++t) {
    const Tri& tri = mesh.triangles[t];
    const uint32_t c = components_.ofTriangle[t];
    ++componentBegin_[c + 1];
    componentVolume_[c] += glm::dot(mesh.positions[tri[0]], glm::cross(mesh.positions[tri[1]], mesh.positions[tri[2]]));
    for (uint32_t v : tri) {
      referenced_[v] = 1;
      componentBounds_[c].extend(mesh.positions[v]);
    }
  }
  for (double& v : componentVolume_) v /= 6.0;
  std::partial_sum(componentBegin_.begin(), componentBegin_.end(), componentBegin_.begin());
  std::vector<uint32_t> next(componentBegin_.begin(), componentBegin_.end() - 1);
  for (uint32_t t = 0; t < mesh.nTriangles(); ++t) componentOrder_[next[components_.ofTriangle[t]]++] = t;

  // Patches: breadth-first from each triangle no patch holds yet, in input order, up to kPatchSize.
  auto patches = std::make_shared<Patches>();
  const uint32_t nt = uint32_t(mesh.nTriangles());
  patches->of.assign(nt, Floods::kFree);
  patches->index.resize(nt);
  patches->triangles.reserve(nt);
  patches->begin.push_back(0);
  std::vector<uint32_t> around;
  for (uint32_t seed = 0; seed < nt; ++seed) {
    if (patches->of[seed] != Floods::kFree) continue;
    const uint32_t p = patches->count(), first = uint32_t(patches->triangles.size());
    patches->of[seed] = p;
    patches->triangles.push_back(seed);
    for (uint32_t head = first; head < patches->triangles.size(); ++head) {
      const uint32_t t = patches->triangles[head];
      for (uint32_t i = 0; i < 3 && patches->triangles.size() - first < kPatchSize; ++i) {
        const uint32_t o = adjacency_.opposite(3 * t + i);
        if (o >= engine::kNonManifold || patches->of[engine::triangleOf(o)] != Floods::kFree) continue;
        patches->of[engine::triangleOf(o)] = p;
        patches->triangles.push_back(engine::triangleOf(o));
      }
    }
    patches->begin.push_back(uint32_t(patches->triangles.size()));
    for (uint32_t k = first; k < patches->triangles.size(); ++k)
      patches->index[patches->triangles[k]] = uint8_t(k - first);
  }
  // Then what is next to each, once every triangle has its patch.
  for (uint32_t p = 0; p < patches->count(); ++p) {
    around.clear();
    for (uint32_t k = patches->begin[p]; k < patches->begin[p + 1]; ++k)
      for (uint32_t i = 0; i < 3; ++i) {
        const uint32_t o = adjacency_.opposite(3 * patches->triangles[k] + i);
        if (o < engine::kNonManifold && patches->of[engine::triangleOf(o)] != p)
          around.push_back(engine::triangleOf(o));
      }
    std::sort(around.begin(), around.end(),
              [&](uint32_t a, uint32_t b) { return std::pair(patches->of[a], a) < std::pair(patches->of[b], b); });
    around.erase(std::unique(around.begin(), around.end()), around.end());
    patches->boundaryBegin.push_back(uint32_t(patches->boundary.size()));
    patches->neighbourBegin.push_back(uint32_t(patches->neighbour.size()));
    for (size_t k = 0; k < around.size(); ++k) {
      if (k == 0 || patches->of[around[k]] != patches->of[around[k - 1]]) {
        patches->neighbour.push_back(patches->of[around[k]]);
        patches->runBegin.push_back(uint32_t(patches->boundary.size()));
      }
      patches->boundary.push_back(around[k]);
    }
  }
  patches->boundaryBegin.push_back(uint32_t(patches->boundary.size()));
  patches->neighbourBegin.push_back(uint32_t(patches->neighbour.size()));
  patches->runBegin.push_back(uint32_t(patches->boundary.size()));
  patches->componentBegin.assign(components_.count + 1, 0);
  for (uint32_t p = 0; p < patches->count(); ++p)
    ++patches->componentBegin[components_.ofTriangle[patches->triangles[patches->begin[p]]] + 1];
  std::partial_sum(patches->componentBegin.begin(), patches->componentBegin.end(), patches->componentBegin.begin());
  patches->componentPatches.resize(patches->count());
  std::vector<uint32_t> slot(patches->componentBegin.begin(), patches->componentBegin.end() - 1);
  for (uint32_t p = 0; p < patches->count(); ++p)
    patches->componentPatches[slot[components_.ofTriangle[patches->triangles[patches->begin[p]]]]++] = p;
  // Each patch's vertices, so that a copy reads a patch's corners from one place and looks up only
  // the vertices it shares with other patches; the vertices numbered in the order the patches use them.
  std::vector<uint8_t> shared(mesh.nVertices(), 0);
  patches->corners.resize(3 * size_t(nt));
  patches->orderOf.assign(mesh.nVertices(), Floods::kFree);  // unreferenced vertices have none
  patches->inputOf.reserve(mesh.nVertices());
  patches->vertexBegin.push_back(0);
  std::vector<uint32_t> place(mesh.nVertices(), Floods::kFree);  // in the patch being listed
  for (uint32_t p = 0; p < patches->count(); ++p) {
    const uint32_t first = uint32_t(patches->vertices.size());
    for (uint32_t k = patches->begin[p]; k < patches->begin[p + 1]; ++k)
      for (int i = 0; i < 3; ++i) {
        const uint32_t v = mesh.triangles[patches->triangles[k]][i];
        if (place[v] == Floods::kFree || place[v] < first) {  // its first use in this patch
          place[v] = uint32_t(patches->vertices.size());
          if (patches->orderOf[v] == Floods::kFree) {  // its first use in any patch
            patches->orderOf[v] = uint32_t(patches->inputOf.size());
            patches->inputOf.push_back(v);
          } else {
            shared[v] = 1;
          }
          patches->vertices.push_back(patches->orderOf[v]);
        }
        patches->corners[3 * size_t(k) + i] = uint8_t(place[v] - first);
      }
    patches->vertexBegin.push_back(uint32_t(patches->vertices.size()));
  }
  patches->sharedVertex.resize(patches->vertices.size());
  for (size_t k = 0; k < patches->vertices.size(); ++k)
    patches->sharedVertex[k] = shared[patches->inputOf[patches->vertices[k]]];
  patches->sixVolume.assign(patches->count(), 0.0);
  patches->bounds.resize(patches->count());
  for (uint32_t p = 0; p < patches->count(); ++p)
    for (uint32_t k = patches->begin[p]; k < patches->begin[p + 1]; ++k) {
      const Tri& t = mesh.triangles[patches->triangles[k]];
      patches->sixVolume[p] += glm::dot(mesh.positions[t[0]], glm::cross(mesh.positions[t[1]], mesh.positions[t[2]]));
      for (uint32_t v : t) patches->bounds[p].extend(mesh.positions[v]);
    }
  patches_ = std::move(patches);
}

}  // namespace cut
