// Not the paper's: the vertices a failed attempt releases. A vertex within rho of the plane and off it
// tilts the cap's triangles at it; where that makes the cap cross the surface next to it (or the border
// fold), one vertex per crossing is cut as what it is, above or below, in the next attempt. Of the
// crossing's corners, the one whose release makes the fewest new vertices within rho of it, the surface
// triangle's before the cap triangle's, then the one furthest from the plane.

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <tuple>

#include "plane/attempt.h"
#include "plane/polygon.h"

namespace cut::plane {

bool VertexRelease::releasable(uint32_t v) const {
  return v < s_.nInput && s_.dist[v] != 0.0 && std::abs(s_.dist[v]) <= rho_ && !releases_.released[v];
}

// How many new vertices within rho of v releasing it would make: its edges to vertices on the other
// side that the plane meets within rho of it, by the labels as they stand (with the vertices chosen
// for release in this attempt on their sides). (All triangles at v are section triangles.)
int VertexRelease::nearSplitsOf(uint32_t v) {
  if (s_.trianglesBegin.empty()) trianglesAtVertices(s_.local, s_.nInput, s_.trianglesBegin, s_.trianglesAt);
  const std::vector<int8_t>& label = labels_.side;
  const std::vector<double>& dist = s_.dist;
  int count = 0;
  for (uint32_t k = s_.trianglesBegin[v]; k < s_.trianglesBegin[v + 1]; ++k) {
    const Tri& t = s_.local[s_.trianglesAt[k]];
    const uint32_t w = t[0] == v ? t[1] : (t[1] == v ? t[2] : t[0]);  // each edge at v once
    if (label[w] == 0 || (label[w] > 0) == (dist[v] > 0)) continue;
    count += dist[v] / (dist[v] - dist[w]) * glm::length(s_.positions[w] - s_.positions[v]) < rho_;
  }
  return count;
}

uint32_t VertexRelease::choose(std::initializer_list<uint32_t> vertices, size_t nFirst) {
  uint32_t best = kNoVertex;
  std::tuple<int, bool, double> bestKey;
  size_t k = 0;
  for (uint32_t v : vertices) {
    const bool first = k++ < nFirst;
    if (!releasable(v)) continue;
    const std::tuple<int, bool, double> key{nearSplitsOf(v), !first, -std::abs(s_.dist[v])};
    if (best == kNoVertex || key < bestKey) best = v, bestKey = key;
  }
  return best;
}

void VertexRelease::release(uint32_t v) {
  retry_.vertices.push_back(v);
  labels_.side[v] = s_.dist[v] > 0 ? 1 : -1;
}

bool VertexRelease::uncollapse(std::initializer_list<uint32_t> vertices) {
  for (uint32_t v : vertices)
    if (v < s_.nInput && labels_.collapsed[v]) {
      if (std::find(retry_.vertices.begin(), retry_.vertices.end(), v) == retry_.vertices.end())
        retry_.vertices.push_back(v);
      return true;
    }
  return false;
}

}  // namespace cut::plane
