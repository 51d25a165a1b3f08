#pragma once
// Private to the planar cut: a far region copied into a mesh of its own.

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

#include "plane/id_map.h"
#include "plane/section.h"

namespace cut::plane {

// A far region copied beside the attempts: its triangles, vertices in order of first use.
struct RegionCopy {
  uint32_t search = 0;  // the search that took it
  TriMesh mesh;
  std::vector<uint32_t> parent, globalOf;  // per triangle its input triangle; per vertex its input id
  double volume = 0.0;
};

// Copies the cells (below #T a triangle, else #T + a patch taken whole) into into (empty), with their
// volume, leaving room for spareTriangles and spareVertices more. A whole patch reads its corners from the patch lists
// and looks up only the vertices it shares with other patches, by ordered id (nearly in sequence); a triangle looks up
// each corner. copyId is begun here. It writes through pointers into sized arrays, which is faster than appends.
void copyRegion(const TriMesh& mesh, const CutTarget::Patches& patches, const std::vector<uint32_t>& cells,
                size_t spareTriangles, size_t spareVertices, IdMap& copyId, RegionCopy& into);

}  // namespace cut::plane
