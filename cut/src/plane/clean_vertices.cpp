// Not the paper's: the vertices within rho of the plane whose edges all meet the plane rho from every
// corner are cut as above or below from the first attempt, so that the border runs through points on the
// plane there and tilts no cap triangle.

#include "plane/clean_vertices.h"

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

std::vector<uint8_t> cleanVertices(const Section& s, double rho) {
  std::vector<uint8_t> unclean(s.nInput, 0);
  for (const Tri& t : s.local)
    for (int i = 0; i < 3; ++i) {
      const uint32_t a = t[i], b = t[(i + 1) % 3], c = t[(i + 2) % 3];
      const double da = s.dist[a], db = s.dist[b];
      if (!(da * db < 0.0)) continue;  // the edge does not cross the plane
      const Vec3 &A = s.positions[a], &B = s.positions[b];
      const Vec3 split = A + (da / (da - db)) * (B - A);
      const bool nearThird = glm::length(split - s.positions[c]) < rho;
      if (nearThird || glm::length(split - A) < rho) unclean[a] = 1;
      if (nearThird || glm::length(split - B) < rho) unclean[b] = 1;
    }
  std::vector<uint8_t> clean(s.nInput, 0);
  for (uint32_t v = 0; v < s.nInput; ++v) clean[v] = s.dist[v] != 0.0 && std::abs(s.dist[v]) <= rho && !unclean[v];
  return clean;
}

}  // namespace cut::plane
