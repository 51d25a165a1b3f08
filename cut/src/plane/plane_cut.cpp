// The planar cut, section 3.2 (and 4.2's cap for solids): the stages in order, each in the file named for
// it (one_cut.h lists them). A cut is made once, and where a split point stays near a corner on the plane
// that releasing may free, a second time with that corner released (the one leaving fewer new vertices
// near input ones is kept: our addition, as are settling and the attempts).

#include "cut/plane_cut.h"

#include <algorithm>
#include <optional>

#include "common/timing.h"
#include "plane/one_cut.h"

namespace cut::plane {

using detail::nowMs;
using detail::runBoth;

IdMap& OneCut::regionIds() {
  thread_local IdMap ids;
  return ids;
}

IdMap& OneCut::pieceIds() {
  thread_local IdMap ids;
  return ids;
}

PlaneCutResult OneCut::run() {
  findSection();
  runBoth([this] { searchBeside(); }, [this] { cutTheSection(); });
  tCut = nowMs();
  report.rho = rho;
  report.capped = capped;
  report.diagnostics.attempts = attempts;
  report.diagnostics.cleanVertices = nClean;
  report.diagnostics.flatEarsMoved = s.flatEarsMoved;
  // The measures on a second thread while this one separates (they read the section's cut only and
  // write report fields of their own); the split points settle first there (separate does not read the
  // new vertices' places; the pieces wait for them).
  measuring.emplace([this] { settleAndMeasure(); });
  groupElements();
  settled.wait(false, std::memory_order_acquire);
  if (!settledCap.empty()) cutSection->cap = settledCap;  // separate read the cap as the attempt left it
  buildPieces();
  placeCavities();
  std::vector<uint32_t> order;
  for (uint32_t p = 0; p < pieces.size(); ++p)
    if (pieces[p].storage) order.push_back(p);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    if (pieces[a].side != pieces[b].side) return pieces[a].side == Side::Above;
    return pieceTriangles[a] > pieceTriangles[b];
  });
  for (uint32_t p : order) {
    const bool above = pieces[p].side == Side::Above;
    ++(above ? report.piecesAbove : report.piecesBelow);
    (above ? report.volumeAbove : report.volumeBelow) += pieces[p].volume;
    result.pieces.push_back(std::move(pieces[p]));
  }
  const double tPieces = nowMs();

  measuring->join();
  const double tEnd = nowMs();
  timings["find"] = tFound - t0;
  timings["retries"] = tLast - tFound;
  timings["beside"] = besideMs;
  timings["separate"] = tFlood - tCut;
  timings["pieces"] = tBuilt - tFlood;
  timings["cavities"] = tPieces - tBuilt;
  timings["measure"] = measureMs;
  timings["settle"] = settleMs;  // beside separate, before measure
  timings["cut"] = tEnd - t0;
  return std::move(result);
}

}  // namespace cut::plane

namespace cut {

using detail::nowMs;
using engine::Tri;
using engine::TriMesh;
using engine::Vec3;

PlaneCutResult cutByPlane(const TriMesh& mesh, const Plane& plane, const PlaneCutParams& params) {
  const double t0 = nowMs();
  const CutTarget target(mesh);
  const double prepare = nowMs() - t0;
  PlaneCutResult result = cutByPlane(target, plane, params);
  // The target goes with this call, and the mesh may too (a temporary): no piece may refer to them.
  const double tCompact = nowMs();
  for (const PlaneCutPiece& p : result.pieces) p.mesh();
  result.report.timingsMs["compact"] = nowMs() - tCompact;
  result.report.timingsMs["prepare"] = prepare;  // part of this call's "cut"
  result.report.timingsMs["cut"] += prepare + result.report.timingsMs["compact"];
  return result;
}

PlaneCutResult cutByPlane(const CutTarget& target, const Plane& plane, const PlaneCutParams& params) {
  std::vector<uint32_t> toRelease, none;
  PlaneCutResult first = plane::OneCut(target, plane, params, {}, toRelease).run();
  // A split point near an input vertex on the plane, a corner of its triangles, that no place on its edge
  // held: where the second cut, with such corners released, leaves fewer new vertices near input ones,
  // it is the cut. Not where every one left is
  // unavoidable: no labels change those.
  if (toRelease.empty() || first.report.newVerticesNearInput == first.report.unavoidablyNearInput) return first;
  std::sort(toRelease.begin(), toRelease.end());
  toRelease.erase(std::unique(toRelease.begin(), toRelease.end()), toRelease.end());
  std::optional<PlaneCutResult> second;
  try {
    second = plane::OneCut(target, plane, params, toRelease, none).run();
  } catch (const CutError&) {
    return first;  // the first stands
  }
  PlaneCutResult& kept = second->report.newVerticesNearInput < first.report.newVerticesNearInput ? *second : first;
  kept.report.diagnostics.attempts = first.report.diagnostics.attempts + second->report.diagnostics.attempts;
  kept.report.timingsMs["cut"] = first.report.timingsMs["cut"] + second->report.timingsMs["cut"];
  return std::move(kept);
}

TriMesh mergePieces(const PlaneCutResult& result, Side side) {
  TriMesh merged;
  for (const PlaneCutPiece& p : result.pieces) {
    if (p.side != side) continue;
    const uint32_t base = uint32_t(merged.positions.size());
    merged.positions.insert(merged.positions.end(), p.mesh().positions.begin(), p.mesh().positions.end());
    for (const Tri& t : p.mesh().triangles) merged.triangles.push_back({base + t[0], base + t[1], base + t[2]});
  }
  return merged;
}

}  // namespace cut
