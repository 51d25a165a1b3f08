// Section 3.2, first step: "label each vertex in the mesh as belonging to one of three categories:
// above the plane, below the plane, or within a distance rho of the plane", the last taken as on it.
// Only the section's vertices are labelled: every other vertex lies beyond rho on its side. Released
// vertices (release.cpp, clean_vertices.cpp) keep their side although within rho.

#include "plane/attempt.h"

namespace cut::plane {

Labels labelVertices(const Section& s, double rho, const Releases& releases, size_t& releasedVertices) {
  Labels labels;
  labels.nInput = s.nInput;
  labels.side.resize(s.nInput);
  for (uint32_t v = 0; v < s.nInput; ++v) {
    const double d = s.dist[v];
    int8_t& label = labels.side[v];
    label = d > rho ? 1 : (d < -rho ? -1 : 0);
    if (label == 0 && d != 0.0 && (releases.releaseAll || releases.released[v])) {
      label = d > 0 ? 1 : -1;
      releasedVertices += !releases.released[v];  // releaseAll
    }
  }
  return labels;
}

}  // namespace cut::plane
