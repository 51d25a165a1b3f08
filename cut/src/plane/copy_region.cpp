// A far region of a piece (section 3.3.6's searches take whole patches and single triangles) copied into
// a mesh of its own, its vertices numbered in order of first use, with its volume.

#include "plane/copy_region.h"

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

namespace cut::plane {

void copyRegion(const TriMesh& mesh, const CutTarget::Patches& patches, const std::vector<uint32_t>& cells,
                size_t spareTriangles, size_t spareVertices, IdMap& copyId, RegionCopy& into) {
  const uint32_t nt = uint32_t(mesh.nTriangles());
  size_t nTriangles = 0, maxVertices = 0;
  for (uint32_t cell : cells) {
    nTriangles += cell < nt ? 1 : patches.size(cell - nt);
    maxVertices += cell < nt ? 3 : patches.vertexBegin[cell - nt + 1] - patches.vertexBegin[cell - nt];
  }
  thread_local std::vector<uint32_t> newOrdered;  // per vertex of the copy: its ordered id
  if (newOrdered.size() < maxVertices) newOrdered.resize(maxVertices);
  into.mesh.triangles.reserve(nTriangles + spareTriangles), into.parent.reserve(nTriangles + spareTriangles);
  into.mesh.triangles.resize(nTriangles);
  into.parent.resize(nTriangles);
  Tri* triangle = into.mesh.triangles.data();
  uint32_t* parent = into.parent.data();
  uint32_t* const firstNew = newOrdered.data();
  uint32_t* next = firstNew;
  copyId.begin(mesh.nVertices());
  auto vertex = [&](uint32_t ordered, bool shared) {
    if (shared && copyId.has(ordered)) return copyId.get(ordered);
    const uint32_t id = uint32_t(next - firstNew);
    if (shared) copyId.set(ordered, id);
    *next++ = ordered;
    return id;
  };
  // The shared vertices' entries are read out of order: ask for them a few cells ahead.
  auto prefetch = [&](uint32_t cell) {
    if (cell < nt) {
      for (uint32_t v : mesh.triangles[cell]) __builtin_prefetch(&patches.orderOf[v]);
      return;
    }
    for (uint32_t k = patches.vertexBegin[cell - nt]; k < patches.vertexBegin[cell - nt + 1]; ++k)
      if (patches.sharedVertex[k]) copyId.prefetch(patches.vertices[k]);
  };
  constexpr size_t kAhead = 2;
  std::vector<uint32_t> single;  // the triangles taken one by one: their volume, once the positions are in
  for (size_t i = 0; i < cells.size(); ++i) {
    if (i + kAhead < cells.size()) prefetch(cells[i + kAhead]);
    const uint32_t cell = cells[i];
    if (cell < nt) {
      const Tri& tri = mesh.triangles[cell];
      single.push_back(uint32_t(triangle - into.mesh.triangles.data()));
      *triangle++ = {vertex(patches.orderOf[tri[0]], true), vertex(patches.orderOf[tri[1]], true),
                     vertex(patches.orderOf[tri[2]], true)};
      *parent++ = cell;
      continue;
    }
    const uint32_t q = cell - nt, vb = patches.vertexBegin[q], ve = patches.vertexBegin[q + 1];
    uint32_t id[3 * CutTarget::kPatchSize];
    for (uint32_t k = vb; k < ve; ++k) id[k - vb] = vertex(patches.vertices[k], patches.sharedVertex[k]);
    const uint8_t* corner = &patches.corners[3 * size_t(patches.begin[q])];
    for (uint32_t k = patches.begin[q]; k < patches.begin[q + 1]; ++k, corner += 3) {
      *triangle++ = {id[corner[0]], id[corner[1]], id[corner[2]]};
      *parent++ = patches.triangles[k];
    }
  }
  const size_t nVertices = size_t(next - firstNew);
  into.mesh.positions.reserve(nVertices + spareVertices);
  into.mesh.positions.resize(nVertices);
  into.globalOf.resize(nVertices);
  for (size_t j = 0; j < nVertices; ++j) {
    into.globalOf[j] = patches.inputOf[firstNew[j]];
    into.mesh.positions[j] = mesh.positions[into.globalOf[j]];
  }
  double sixVolume = 0.0;
  for (uint32_t cell : cells)
    if (cell >= nt) sixVolume += patches.sixVolume[cell - nt];
  const std::vector<Vec3>& p = into.mesh.positions;
  for (uint32_t t : single) {
    const Tri& tri = into.mesh.triangles[t];
    sixVolume += glm::dot(p[tri[0]], glm::cross(p[tri[1]], p[tri[2]]));
  }
  into.volume = sixVolume / 6.0;
}

}  // namespace cut::plane
