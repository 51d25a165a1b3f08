#pragma once
// Private to the planar cut: the section (the triangles within rho of the plane) and what an attempt
// at its cut makes of it, in a local vertex numbering; and the edge keys every stage sorts by.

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

#include "cut/plane_cut.h"
#include "engine/mesh.h"

namespace cut::plane {

using engine::Aabb;
using engine::Tri;
using engine::TriMesh;
using engine::Vec3;

inline uint64_t edgeKey(uint32_t a, uint32_t b) { return uint64_t(std::min(a, b)) << 32 | std::max(a, b); }

// Entries (edgeKey, value) put in the order of their keys (both vertices below nVertices), so that
// entries of one edge end up together: two counting passes, by the larger vertex and then by the
// smaller. Entries of one edge keep their order (two linear passes, no sort call per bucket).
template <class T>
void sortByEdge(std::vector<std::pair<uint64_t, T>>& entries, size_t nVertices) {
  std::vector<uint32_t> count(nVertices + 1);
  std::vector<std::pair<uint64_t, T>> other(entries.size());
  // One stable counting pass by the key's vertex at shift.
  auto pass = [&](const std::vector<std::pair<uint64_t, T>>& from, std::vector<std::pair<uint64_t, T>>& to, int shift) {
    std::fill(count.begin(), count.end(), 0u);
    for (const auto& e : from) ++count[((e.first >> shift) & 0xffffffffu) + 1];
    std::partial_sum(count.begin(), count.end(), count.begin());
    for (const auto& e : from) to[count[(e.first >> shift) & 0xffffffffu]++] = e;
  };
  pass(entries, other, 0);   // by the larger vertex
  pass(other, entries, 32);  // then by the smaller, keeping that order among equals
}

// The triangles within rho of the plane and their vertices, in a local numbering: every attempt at
// the cut works on this section only. Local vertices [0, nInput) are input vertices (globalOf), the
// ones an attempt appends are new.
struct Section {
  std::vector<uint32_t> triangles;  // input triangles with a corner within rho, or corners on both sides
  std::vector<Tri> local;           // the same, in local vertex ids
  std::vector<uint32_t> globalOf;   // local input vertex -> input vertex
  std::vector<double> dist;         // signed distance of each local input vertex from the plane (mm)
  std::vector<Vec3> positions;      // local input vertices, then the attempt's new vertices
  uint32_t nInput = 0;
  std::vector<int8_t> sideByArea;  // per triangle, once an attempt needed it: the side with more of its area
  // Per local input vertex, the section triangles at it (trianglesAtVertices), once an attempt needed them.
  std::vector<uint32_t> trianglesBegin, trianglesAt;
  size_t flatEarsMoved = 0;  // by the attempts so far (sideByArea keeps them moved)
};

// What an attempt made of the section: the local elements (the section's triangles, split), the cap,
// the border; all in local vertex ids.
struct SectionCut {
  std::vector<Tri> tris;
  std::vector<int8_t> side;      // +1 above, -1 below
  std::vector<uint32_t> parent;  // input triangle
  std::vector<char> isNew;       // split sub-triangle
  std::vector<Tri> cap;          // counter-clockwise seen from +n
  bool saddle = false;           // the border passes a vertex twice
  // New vertices that may lie off the plane (up to rho): split points moved, chord midpoints.
  std::vector<uint32_t> offPlane;
  // What settleSplitPoints takes, from the attempt: [nInput, nSplit) the split points, newFrom the edge
  // of each new vertex, the border edges, the surface triangles at the border and the tilted vertices
  // its cap check took (none without a cap).
  uint32_t nSplit = 0;
  std::vector<std::pair<uint32_t, uint32_t>> newFrom, border;
  std::vector<Tri> nearBorder;
  std::vector<uint8_t> tilted;
  std::vector<uint64_t> chords;  // edges inside one side between border vertices, kept whole (edgeKey)
  // Per border edge, the solid it was capped with, where the solids overlap and are capped each on its
  // own (else empty: one cap).
  std::vector<uint32_t> borderSolid;
};

// Appends an element (triangle t, on side +1 or -1, from input triangle parent; created: a split
// sub-triangle) to cut.
inline void emitElement(SectionCut& cut, const Tri& t, int8_t side, uint32_t parent, bool created) {
  cut.tris.push_back(t);
  cut.side.push_back(side);
  cut.parent.push_back(parent);
  cut.isNew.push_back(created);
}

}  // namespace cut::plane
