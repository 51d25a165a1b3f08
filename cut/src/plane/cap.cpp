// Section 4.2: "we project the vertices onto the plane and create a new mesh using a constrained planar
// triangulation algorithm" to close the gap a planar cut leaves in a solid. One triangulation of the whole
// section serves both sides with opposite orientations: nested loops (outer and inner table) are holes
// and islands of each other. Where the loops cross, the input holds several solids that overlap (separate
// bones of one segmentation), and each solid is capped on its own, a cavity with the solid around it.

#include <map>
#include <string>

#include "plane/attempt.h"
#include "plane/solids.h"

namespace cut::plane {

bool capBorder(const AttemptSetup& setup, const Section& s, const Border& border, SectionCapper& capper,
               VertexRelease& releaser, Retry& retry, SectionCut& out, std::vector<uint8_t>& capIsNew) {
  const std::vector<Vec3>& positions = s.positions;
  try {
    out.cap = capper.cap(positions, border.edges, &capIsNew);
    return true;
  } catch (const engine::GeometryError&) {
    capIsNew.clear();
  }
  std::map<uint32_t, std::vector<std::pair<uint32_t, uint32_t>>> bySolid;
  std::map<uint32_t, uint32_t> solidOf;
  for (size_t i = 0; i < border.edges.size(); ++i) {
    auto [it, fresh] = solidOf.emplace(border.component[i], 0);
    if (fresh) it->second = solidOfComponent(setup.target, border.component[i]);
    bySolid[it->second].push_back(border.edges[i]);
    out.borderSolid.push_back(it->second);
  }
  for (const auto& [id, edges] : bySolid) {
    try {
      const std::vector<Tri> part = capSection(positions, edges, setup.n);
      out.cap.insert(out.cap.end(), part.begin(), part.end());
    } catch (const engine::GeometryError& e) {
      // Where the border folds within rho (crossing edges with a vertex off the plane), release one
      // such vertex of each pair and cut again, rather than every vertex off the plane at the last
      // attempt.
      for (const auto& [x, y] : crossingBorderEdges(positions, edges, setup.n)) {
        if (releaser.uncollapse({edges[x].first, edges[x].second, edges[y].first, edges[y].second})) continue;
        const uint32_t v = releaser.choose({edges[x].first, edges[x].second, edges[y].first, edges[y].second}, 4);
        if (v != kNoVertex) releaser.release(v);
      }
      if (retry.vertices.empty()) throw CutError(std::string(e.what()) + "; move the plane by more than rho");
      retry.leftAsItWas = true;  // no cap to compare the next one with
      return false;
    }
  }
  return true;
}

}  // namespace cut::plane
