// Not the paper's: elements wholly within rho of the plane take the side where more of their area is
// (the paper's rule), which can leave them where they make a piece of next to no volume with the cap
// (a lone group: only border edges join it to its side) or an ear of the border (two of its edges border
// edges, the third a chord the cap cannot do without). Such elements go to the other side, and the
// attempt begins again.

#include <glm/geometric.hpp>
#include <map>

#include "common/union_find.h"
#include "plane/attempt.h"

namespace cut::plane {

std::vector<FlatGroup> loneGroups(const SplitSection& split, const BandEdges& band, size_t nElements) {
  std::vector<FlatGroup> groups;
  if (split.flatElements.empty()) return groups;
  std::vector<uint8_t> flat(nElements, 0);
  for (const auto& [e, k] : split.flatElements) flat[e] = 1;
  detail::UnionFind group(nElements);
  // Anchored: joined on its side to an element with a corner off the plane. A flat element's edges all
  // have both ends on the plane, so every join of one is through a band edge.
  std::vector<uint8_t> anchored(nElements, 0);
  const auto& uses = band.uses;
  for (size_t i = 0, j = 0; i < uses.size(); i = j) {
    while (j < uses.size() && uses[j].first == uses[i].first) ++j;
    for (size_t a = i; a < j; ++a)
      for (size_t b = a + 1; b < j; ++b) {
        const BandUse &x = uses[a].second, &y = uses[b].second;
        if (x.side != y.side) continue;
        const bool flatX = flat[x.element], flatY = flat[y.element];
        if (flatX && flatY)
          group.attach(group.find(x.element), group.find(y.element));
        else if (flatX)
          anchored[x.element] = 1;
        else if (flatY)
          anchored[y.element] = 1;
      }
  }
  for (const auto& [e, k] : split.flatElements) anchored[group.find(e)] |= anchored[e];
  std::map<uint32_t, size_t> indexOf;
  for (const auto& [e, k] : split.flatElements)
    if (!anchored[group.find(e)]) {
      auto [it, fresh] = indexOf.emplace(group.find(e), groups.size());
      if (fresh) groups.emplace_back();
      groups[it->second].emplace_back(e, k);
    }
  return groups;
}

// The cap covers a lone group where the cap triangle at one of its border edges lies on the group's side
// of that edge, in the plane. Where the cap has a hole for it instead (a dimple within rho, nested in
// the section), it stays.
bool coveredByCap(const FlatGroup& group, const SectionCut& out, const std::vector<Vec3>& positions, const Vec3& n) {
  for (const auto& [e, k] : group)
    for (int j = 0; j < 3; ++j) {
      const uint32_t a = out.tris[e][j], b = out.tris[e][(j + 1) % 3], c = out.tris[e][(j + 2) % 3];
      for (const Tri& ct : out.cap)
        for (int m = 0; m < 3; ++m)
          if ((ct[m] == a && ct[(m + 1) % 3] == b) || (ct[m] == b && ct[(m + 1) % 3] == a)) {
            const Vec3 ab = positions[b] - positions[a];
            return glm::dot(glm::cross(ab, positions[c] - positions[a]), n) *
                       glm::dot(glm::cross(ab, positions[ct[(m + 2) % 3]] - positions[a]), n) >
                   0.0;
          }
    }
  return out.cap.empty();  // no cap (an open cut): the group would be a piece of its own
}

bool flatEarsAt(uint32_t a, uint32_t b, const SplitSection& split, const SectionCut& out, const BandEdges& band,
                std::vector<uint32_t>& flatEars) {
  const size_t before = flatEars.size();
  for (const auto& [e, k] : split.flatElements)
    for (int i = 0; i < 3; ++i) {
      const uint32_t x = out.tris[e][i], y = out.tris[e][(i + 1) % 3], c = out.tris[e][(i + 2) % 3];
      if (edgeKey(x, y) == edgeKey(a, b) && band.isBorder(x, c) && band.isBorder(y, c)) flatEars.push_back(k);
    }
  return flatEars.size() > before;
}

}  // namespace cut::plane
