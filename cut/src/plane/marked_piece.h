#pragma once
// Private to the planar cut: a piece's storage, and a piece left as marks on the input.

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

#include "plane/separate.h"

namespace cut::plane {

}  // namespace cut::plane

namespace cut {

// A piece's mesh, or (made false) what makes it: the largest piece's marks on the input.
struct PlaneCutPiece::Storage {
  std::atomic<bool> made{true};
  std::once_flag once;
  std::function<void(Storage&)> make;
  engine::TriMesh mesh;
  std::vector<uint32_t> parent;
};

}  // namespace cut

namespace cut::plane {

// A piece as marks on the input, compacted into a mesh: every far triangle its searches took (the
// largest piece: and every one no finished search took, and those of the cavities merged into it,
// kKept), in input order, its vertices compacted in input order, on two threads; then its section
// elements and the cavities the cut made that went into it. O(#T) of the input, when the piece's mesh
// is first asked for.
struct MarkedPiece {
  static constexpr uint32_t kKept = 0xfffffffdu;
  const TriMesh* mesh = nullptr;
  uint32_t nInputVertices = 0;
  bool saddle = false;
  std::shared_ptr<Ownership> ownership;
  std::vector<uint8_t> keepSearch;  // per search: one of this piece's
  bool keepFree = false;            // the largest piece: keep what no search took
  std::vector<Tri> section;         // its section elements, input vertex ids (new ones from nInputVertices)
  std::vector<uint32_t> sectionParent;
  std::shared_ptr<const std::vector<Vec3>> newPositions;  // the cut's new vertices
  TriMesh extra;                                          // cavities merged into it, in their own numbering
  std::vector<uint32_t> extraParent;

  void compact(PlaneCutPiece::Storage& into) const;
};

}  // namespace cut::plane
