// Section 3.2 begins with the vertices within rho of the plane: the cut works on the section, the
// triangles within rho of the plane (a corner within rho, or corners on both sides), found through the
// target's tree where it has one, in a local numbering of their vertices. The input checks come first:
// a cut that cannot be made is refused before anything is built.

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

namespace cut::plane {

using detail::nowMs;

OneCut::OneCut(const CutTarget& cutTarget, const Plane& plane, const PlaneCutParams& params,
               const std::vector<uint32_t>& released0, std::vector<uint32_t>& releaseNext)
    : t0(nowMs()),
      target(cutTarget),
      mesh(cutTarget.mesh()),
      adjacency(cutTarget.adjacency()),
      alsoReleased(released0),
      toRelease(releaseNext),
      inputNear(cutTarget, params.rho),
      patches(cutTarget.patches()),
      ownership(std::make_shared<Ownership>()),
      patchOwner(ownership->patchOwner),
      copyId(regionIds()),
      report(result.report),
      timings(result.report.timingsMs),
      newId(pieceIds()) {
  if (!(params.rho > 0.0) || !std::isfinite(params.rho)) throw CutError("rho must be a positive number of mm");
  const double normalLength = glm::length(plane.normal);
  if (!(normalLength > 0.0) || !std::isfinite(normalLength) || !std::isfinite(glm::dot(plane.point, plane.point)))
    throw CutError("the plane needs a finite point and a non-zero normal");
  if (mesh.empty()) throw CutError("the mesh is empty");
  n = plane.normal / normalLength;
  offset = glm::dot(n, plane.point), rho = params.rho;
  if (adjacency.nNonManifoldEdges() > 0)
    throw CutError("the mesh has " + std::to_string(adjacency.nNonManifoldEdges()) +
                   " non-manifold edges; repair it first (skullcut repair)");
  if (!adjacency.isConsistentlyOriented())
    throw CutError("the mesh is not consistently oriented; repair it first (skullcut repair)");
  capped = adjacency.isClosed() && !params.open;
  nv = uint32_t(mesh.nVertices()), nt = uint32_t(mesh.nTriangles());
}

void OneCut::findSection() {
  // === Find the section: the triangles within rho of the plane (a corner within rho, or corners on
  // both sides), through the tree when the target has one, and their vertices.
  if (target.tree()) {
    s.triangles = target.tree()->trianglesNearPlane(n, offset, rho);
    std::sort(s.triangles.begin(), s.triangles.end());
  } else {
    std::vector<double> d(nv);
    for (uint32_t v = 0; v < nv; ++v) d[v] = distanceOf(v);
    inputNear.keepNearPlane(d);
    for (uint32_t t = 0; t < nt; ++t) {
      const Tri& tri = mesh.triangles[t];
      const double a = d[tri[0]], b = d[tri[1]], c = d[tri[2]];
      if (!((a > rho && b > rho && c > rho) || (a < -rho && b < -rho && c < -rho))) s.triangles.push_back(t);
    }
  }
  thread_local IdMap localOf;
  localOf.begin(nv);
  s.local.reserve(s.triangles.size());
  for (uint32_t t : s.triangles) {
    Tri l;
    for (int i = 0; i < 3; ++i) {
      const uint32_t v = mesh.triangles[t][i];
      if (!localOf.has(v)) {
        localOf.set(v, uint32_t(s.globalOf.size()));
        s.globalOf.push_back(v);
        s.dist.push_back(distanceOf(v));
        s.positions.push_back(mesh.positions[v]);
      }
      l[i] = localOf.get(v);
    }
    s.local.push_back(l);
  }
  s.nInput = uint32_t(s.globalOf.size());
  s.sideByArea.assign(s.triangles.size(), 0);
  // Components the plane does not reach lie wholly beyond rho on one side: a piece each.
  touched.assign(target.components().count, 0);
  for (uint32_t t : s.triangles) touched[target.components().ofTriangle[t]] = 1;
  componentSide.assign(target.components().count, 0);
  size_t nAbove = 0, nBelow = 0;
  for (uint32_t c = 0; c < target.components().count; ++c) {
    if (touched[c]) continue;
    componentSide[c] = distanceOf(mesh.triangles[target.componentTriangles(c)[0]][0]) > 0 ? 1 : -1;
    (componentSide[c] > 0 ? nAbove : nBelow) += 1;
  }
  for (double d : s.dist) nAbove += d > rho, nBelow += d < -rho;
  if (nAbove == 0 || nBelow == 0)
    throw CutError(std::string("the plane misses the mesh: every vertex is ") + (nAbove ? "above" : "below") +
                   " it or within rho of it");
  tFound = nowMs();
}

}  // namespace cut::plane
