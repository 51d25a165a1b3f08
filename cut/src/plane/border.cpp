// The border loops of the cut (section 3.2's split leaves them, section 4.2 caps them): the edges
// between two vertices on the plane with their uses by each side, and among them the border, the edges
// between an above and a below element. Where the plane touches a saddle, a vertex carries two passages
// of the border; that is allowed (each part gets one copy of the vertex per fan).

#include <algorithm>
#include <cmath>
#include <string>

#include "common/union_find.h"
#include "plane/attempt.h"

namespace cut::plane {

const EdgeUse* BandEdges::at(uint32_t a, uint32_t b) const {
  const uint64_t key = edgeKey(a, b);
  const auto it =
      std::lower_bound(edges.begin(), edges.end(), key, [](const EdgeUse& e, uint64_t k) { return e.key < k; });
  return it != edges.end() && it->key == key ? &*it : nullptr;
}

BandEdges findBandEdges(const SectionCut& out, const Labels& labels, size_t nPositions) {
  BandEdges band;
  for (size_t t = 0; t < out.tris.size(); ++t) {
    const Tri& tri = out.tris[t];
    if (int(labels.onPlane(tri[0])) + labels.onPlane(tri[1]) + labels.onPlane(tri[2]) < 2) continue;
    for (int i = 0; i < 3; ++i) {
      const uint32_t a = tri[i], b = tri[(i + 1) % 3];
      if (labels.onPlane(a) && labels.onPlane(b))
        band.uses.push_back({edgeKey(a, b), {out.side[t], a, b, uint32_t(t)}});
    }
  }
  sortByEdge(band.uses, nPositions);
  for (size_t i = 0; i < band.uses.size(); ++i) {
    if (i == 0 || band.uses[i].first != band.uses[i - 1].first) band.edges.push_back({band.uses[i].first});
    EdgeUse& e = band.edges.back();
    const BandUse& u = band.uses[i].second;
    if (u.side > 0) {
      ++e.above;
      e.from = u.from;
      e.to = u.to;
      e.parent = out.parent[u.element];
    } else {
      ++e.below;
    }
  }
  return band;
}

Border findBorder(const BandEdges& band, const engine::Components& components, const std::vector<Vec3>& positions,
                  bool capped) {
  Border border;
  std::vector<int> balance(positions.size(), 0);  // out - in
  std::vector<uint8_t> outDegree(positions.size(), 0);
  border.isBorder.assign(positions.size(), 0);
  for (const EdgeUse& e : band.edges) {
    if (e.above != 1 || e.below != 1) continue;
    border.edges.emplace_back(e.from, e.to);
    border.component.push_back(components.ofTriangle[e.parent]);
    for (uint32_t v : {e.from, e.to})
      if (!border.isBorder[v]) border.isBorder[v] = 1, border.vertices.push_back(v);
    ++balance[e.from];
    --balance[e.to];
    border.saddle |= ++outDegree[e.from] > 1;
  }
  // Every border vertex must be entered as often as it is left.
  for (uint32_t v : border.vertices)
    if (balance[v] != 0 && capped)
      throw CutError("a border of the section does not close near (" + std::to_string(positions[v].x) + ", " +
                     std::to_string(positions[v].y) + ", " + std::to_string(positions[v].z) + ")");
  return border;
}

void measureBorder(const Border& border, const Section& s, PlaneCutReport& report) {
  detail::UnionFind loops(s.positions.size());
  for (const auto& [a, b] : border.edges) loops.unite(a, b);
  report.borderLoops = 0;
  report.maxBorderDistance = 0;
  for (uint32_t v : border.vertices) {
    report.borderLoops += loops.find(v) == v;
    report.maxBorderDistance = std::max(report.maxBorderDistance, v < s.nInput ? std::abs(s.dist[v]) : 0.0);
  }
}

}  // namespace cut::plane
