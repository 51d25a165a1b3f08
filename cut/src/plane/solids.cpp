// Which solid a component of the input belongs to (a cavity to the smallest solid around it), and
// whether a point lies inside a closed mesh: for the caps of overlapping solids and for cavities.

#include "plane/solids.h"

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

uint32_t solidOfComponent(const CutTarget& target, uint32_t c) {
  if (target.componentVolume(c) >= 0) return c;
  uint32_t solid = c;
  double best = 1e300;
  for (uint32_t o = 0; o < target.components().count; ++o) {
    const Aabb &bo = target.componentBounds(o), &bc = target.componentBounds(c);
    const bool holds = target.componentVolume(o) > 0 && glm::all(glm::lessThanEqual(bo.lo, bc.lo)) &&
                       glm::all(glm::greaterThanEqual(bo.hi, bc.hi));
    if (holds && target.componentVolume(o) < best) best = target.componentVolume(o), solid = o;
  }
  return solid;
}

bool insideByParity(const TriMesh& mesh, const Vec3& p) {
  const Vec3 directions[] = {{0.5773502691896258, 0.5774502691896258, 0.5772502691896258},
                             {-0.6123724356957945, 0.3535533905932738, 0.7071067811865476},
                             {0.2672612419124244, -0.8017837257372732, 0.5345224838248488}};
  for (const Vec3& dir : directions) {
    size_t crossings = 0;
    bool grazed = false;
    for (const Tri& t : mesh.triangles) {
      const Vec3 a = mesh.positions[t[0]], e1 = mesh.positions[t[1]] - a, e2 = mesh.positions[t[2]] - a;
      const Vec3 pv = glm::cross(dir, e2);
      const double det = glm::dot(e1, pv);
      if (det == 0.0) continue;
      const Vec3 tv = p - a, qv = glm::cross(tv, e1);
      const double u = glm::dot(tv, pv) / det, v = glm::dot(dir, qv) / det, d = glm::dot(e2, qv) / det;
      if (d <= 0.0) continue;
      const double eps = 1e-9;
      if (u < -eps || v < -eps || u + v > 1.0 + eps) continue;
      if (u < eps || v < eps || u + v > 1.0 - eps) {
        grazed = true;
        break;
      }
      ++crossings;
    }
    if (!grazed) return crossings % 2 == 1;
  }
  return false;
}

}  // namespace cut::plane
