// What a planar cut measures of what it made, for the report: the border's distance from the plane (the
// tolerance rho, section 3.2), the shortest new edge, the smallest new angle, the cap's area; and, not
// the paper's, the new vertices near input ones. Split points are settled off input vertices first
// (settle_split_points.h). Runs on a second thread while the pieces are separated.

#include "plane/one_cut.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>
#include <limits>
#include <memory>
#include <string>

#include "common/timing.h"
#include "engine/mesh_measures.h"
#include "plane/places_on_edge.h"
#include "plane/settle_split_points.h"

namespace cut::plane {

using detail::nowMs;
using engine::triangleMinAngleTan;

// === Measures of what the cut created, on a second thread while this one separates (they read the
// section's cut only and write report fields of their own).
void OneCut::settleAndMeasure() {
  SectionCut& sc = *cutSection;
  const std::vector<Vec3>& positions = s.positions;
  {
    struct Done {
      std::atomic<bool>& flag;
      ~Done() {
        flag.store(true, std::memory_order_release);
        flag.notify_all();
      }
    } done{settled};
    const double tSettle = nowMs();
    band.emplace(s.positions, s.dist, s.nInput, n, rho);
    if (sc.tilted.empty()) sc.tilted.assign(positions.size(), 0);
    const Settling settling = settleSplitPoints(s, sc, {rho, n, inputNear, *band}, settledCap);
    report.maxBorderDistance = std::max(report.maxBorderDistance, settling.largestDistance);
    report.diagnostics.settledVertices = sc.offPlane.size();
    report.diagnostics.settledWithNewFan = settling.newFans;
    for (uint32_t c : settling.stuckAt)
      if (!released[c] && s.dist[c] != 0.0) toRelease.push_back(s.globalOf[c]);
    for (uint32_t v = sc.nSplit; v < positions.size(); ++v) sc.offPlane.push_back(v);  // chord midpoints
    settleMs = nowMs() - tSettle;
  }
  const double tMeasure = nowMs();
  // Of the new vertices near input ones, those no cut could keep off input vertices: split points of an
  // edge whose ends lie further than rho from the plane on either side of it, so that it must be split
  // within rho of the plane, where every such point of it lies within rho of an input vertex.
  auto unavoidable = [&](uint32_t v) {
    if (v >= sc.nSplit) return false;  // a chord's midpoint
    const auto [a, b] = sc.newFrom[v - s.nInput];
    const double da = s.dist[a], db = s.dist[b];
    if (!(std::abs(da) > rho && std::abs(db) > rho && (da > 0) != (db > 0))) return false;
    const Vec3 &A = positions[a], &B = positions[b];
    const double lo = std::clamp((rho - da) / (db - da), 0.0, 1.0),
                 hi = std::clamp((-rho - da) / (db - da), 0.0, 1.0);
    const auto corners = [&](auto&& f) { inputNear.forEachNearSegment(A + lo * (B - A), A + hi * (B - A), f); };
    return placesOnEdge(A, B, da, db, rho, 0.5 * (lo + hi), corners)[0] < 0.0;
  };
  // A new vertex on the plane within rho of an input vertex can only be near one within rho of the
  // plane (band); those off the plane (up to rho) may be near input vertices further off it: ask inputNear.
  {
    std::vector<uint8_t> offPlane(positions.size() - s.nInput, 0);
    for (uint32_t v : sc.offPlane) offPlane[v - s.nInput] = 1;
    for (uint32_t v = s.nInput; v < positions.size(); ++v)
      if (offPlane[v - s.nInput] ? inputNear.any(positions[v]) : band->any(positions[v])) {
        ++report.newVerticesNearInput;
        report.unavoidablyNearInput += unavoidable(v);
      }
  }
  report.newTriangles = size_t(std::count(sc.isNew.begin(), sc.isNew.end(), char(1)));
  double shortest = 1e300, smallestTan = std::numeric_limits<double>::infinity();
  auto measure = [&](const Tri& t, bool capTriangle) {
    const Vec3 &a = positions[t[0]], &b = positions[t[1]], &c = positions[t[2]];
    smallestTan = std::min(smallestTan, triangleMinAngleTan(a, b, c));
    for (int i = 0; i < 3; ++i) {
      const uint32_t u = t[i], w = t[(i + 1) % 3];
      if (capTriangle || u >= s.nInput || w >= s.nInput)
        shortest = std::min(shortest, glm::length(positions[u] - positions[w]));
    }
  };
  for (size_t t = 0; t < sc.tris.size(); ++t)
    if (sc.isNew[t]) measure(sc.tris[t], false);
  for (const Tri& c : settledCap.empty() ? sc.cap : settledCap) {
    measure(c, true);
    report.capArea +=
        0.5 * glm::length(glm::cross(positions[c[1]] - positions[c[0]], positions[c[2]] - positions[c[0]]));
  }
  report.shortestNewEdge = shortest < 1e300 ? shortest : 0.0;
  report.smallestNewAngleDeg = std::isinf(smallestTan) ? 180.0 : std::atan(smallestTan) * 180.0 / M_PI;
  report.inputVolume = target.volume();
  report.inputArea = target.area();
  measureMs = nowMs() - tMeasure;
}

}  // namespace cut::plane
