// A piece left as marks on the input, compacted into its mesh when first asked for (on two threads), and
// the piece's storage that does it once.

#include "plane/marked_piece.h"

#include "engine/mesh_topology.h"
#include "run_both.h"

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

}  // namespace cut::plane

namespace cut {

const PlaneCutPiece::Storage& PlaneCutPiece::compacted() const {
  static const Storage kEmpty;
  if (!storage) return kEmpty;
  if (!storage->made.load(std::memory_order_acquire))
    std::call_once(storage->once, [&] {
      storage->make(*storage);
      storage->make = nullptr;  // frees the marks
      storage->made.store(true, std::memory_order_release);
    });
  return *storage;
}
const engine::TriMesh& PlaneCutPiece::mesh() const { return compacted().mesh; }
const std::vector<uint32_t>& PlaneCutPiece::parentTriangle() const { return compacted().parent; }
bool PlaneCutPiece::sharesInput() const { return storage && !storage->made.load(std::memory_order_acquire); }

}  // namespace cut

namespace cut::plane {

using detail::runBoth;

void MarkedPiece::compact(PlaneCutPiece::Storage& into) const {
  const uint32_t nt = uint32_t(mesh->nTriangles());
  auto keep = [&](uint32_t t) {
    const uint32_t w = ownership->of(t);
    return w < keepSearch.size() ? keepSearch[w] != 0 : keepFree && (w == Floods::kFree || w == kKept);
  };
  auto positionOf = [&](uint32_t g) -> const Vec3& {
    return g < nInputVertices ? mesh->positions[g] : (*newPositions)[g - nInputVertices];
  };
  auto part = [](size_t size, int i) { return std::pair<size_t, size_t>(size * i / 2, size * (i + 1) / 2); };
  auto inParts = [&](const auto& work) { runBoth([&] { work(1); }, [&] { work(0); }); };
  // Far triangles with their input ids first (each half counted, then written at its offset), then
  // renumbered in place. Vertices used are marked with relaxed atomic stores of 1.
  std::vector<uint8_t> used(nInputVertices + newPositions->size(), 0);
  size_t kept[2] = {0, 0};
  inParts([&](int i) {
    const auto [begin, end] = part(nt, i);
    for (size_t t = begin; t < end; ++t) kept[i] += keep(uint32_t(t));
  });
  const size_t nKept = kept[0] + kept[1];
  TriMesh& m = into.mesh;
  m.triangles.reserve(nKept + section.size() + extra.nTriangles());
  into.parent.reserve(nKept + section.size() + extra.nTriangles());
  m.triangles.resize(nKept);
  into.parent.resize(nKept);
  inParts([&](int i) {
    const auto [begin, end] = part(nt, i);
    size_t k = i == 0 ? 0 : kept[0];
    for (size_t t = begin; t < end; ++t) {
      if (!keep(uint32_t(t))) continue;
      const Tri& tri = mesh->triangles[t];
      for (uint32_t v : tri) std::atomic_ref<uint8_t>(used[v]).store(1, std::memory_order_relaxed);
      m.triangles[k] = tri;
      into.parent[k++] = uint32_t(t);
    }
  });
  for (const Tri& t : section)
    for (uint32_t v : t) used[v] = 1;
  std::vector<uint32_t> remap(used.size());
  uint32_t count = 0;
  for (uint32_t v = 0; v < used.size(); ++v)
    if (used[v]) remap[v] = count++;
  m.positions.reserve(count + extra.nVertices());
  m.positions.resize(count);
  inParts([&](int i) {
    const auto [begin, end] = part(used.size(), i);
    for (size_t v = begin; v < end; ++v)
      if (used[v]) m.positions[remap[v]] = positionOf(uint32_t(v));
    const auto [first, last] = part(nKept, i);
    for (size_t k = first; k < last; ++k)
      for (uint32_t& v : m.triangles[k]) v = remap[v];
  });
  for (size_t i = 0; i < section.size(); ++i) {
    m.triangles.push_back({remap[section[i][0]], remap[section[i][1]], remap[section[i][2]]});
    into.parent.push_back(sectionParent[i]);
  }
  if (saddle) engine::splitNonManifoldVertices(m);
  const uint32_t base = uint32_t(m.positions.size());
  m.positions.insert(m.positions.end(), extra.positions.begin(), extra.positions.end());
  for (const Tri& t : extra.triangles) m.triangles.push_back({base + t[0], base + t[1], base + t[2]});
  into.parent.insert(into.parent.end(), extraParent.begin(), extraParent.end());
}

}  // namespace cut::plane
