// Not the paper's: an edge from a released vertex to the other side whose every point within rho of the
// plane lies within rho of one of its ends (an edge shorter than 2 rho) is split at that end, not at a
// new vertex, so that no new vertex lies near an input one: the border runs through the released vertex
// there, up to rho off the plane.

#include <cmath>
#include <glm/geometric.hpp>

#include "plane/attempt.h"
#include "plane/places_on_edge.h"

namespace cut::plane {

uint32_t collapseEnd(const Section& s, double rho, const Releases& releases, uint32_t a, uint32_t b,
                     const Vec3& point) {
  const std::vector<Vec3>& positions = s.positions;
  const std::vector<double>& dist = s.dist;
  // A released vertex (not one whose collapse made the cap cross: released 2) within rho of the point.
  auto may = [&](uint32_t v) {
    return !releases.releaseAll && releases.released[v] == 1 && std::abs(dist[v]) <= rho &&
           glm::length(positions[v] - point) < rho;
  };
  if (!may(a) && !may(b)) return kNoVertex;
  const double now = glm::dot(point - positions[a], positions[b] - positions[a]) /
                     glm::dot(positions[b] - positions[a], positions[b] - positions[a]);
  if (placesOnEdge(positions[a], positions[b], dist[a], dist[b], rho, now,
                   [&](auto&& f) { f(positions[a]), f(positions[b]); })[0] >= 0.0)
    return kNoVertex;
  if (!may(b) || (may(a) && std::abs(dist[a]) <= std::abs(dist[b]))) return a;
  return b;
}

}  // namespace cut::plane
