// After the blade lifts: the contours are closed (or left open), sampled and re-routed, inserted,
// separated, the gap of a solid cut closed, the cut measured and the parts assembled (paper, sections
// 3.3.4 to 3.3.6 and 4.3). Each step is a method of its stage's file; this one runs them in order.
#include "contour_state.h"

namespace cut::contour {

void State::closeContours() {
  Track& outer = tracks[0];
  if (outer.points.size() < 2) throw CutError("a contour needs two points at least");
  const bool closed =
      outer.points.size() >= 3 && glm::length(outer.points.back() - outer.points.front()) <= params.closeDistance;
  if (params.solid && !closed)
    throw CutError("a solid cut needs a closed contour: its ends are " +
                   std::to_string(glm::length(outer.points.back() - outer.points.front())) + " mm apart (more than " +
                   std::to_string(params.closeDistance) + ")");
  report.closed = closed;
  for (int k = 0; k < nTracks; ++k) {
    Track& track = tracks[k];
    track.closed = closed;
    rewalkDirty(track);
    if (closed) storeWalk(track, uint32_t(track.points.size() - 1), walk(track, uint32_t(track.points.size() - 1)));
  }
}

void State::sampleAndReroute(const ContourCutReport& unsampled, SampledContours& sampled, double& tReroute0) {
  const size_t rewalks = report.diagnostics.rewalks;
  report = unsampled;
  for (int k = 0; k < nTracks; ++k) rewalkDirty(tracks[k]);
  report.diagnostics.rewalks += rewalks - unsampled.diagnostics.rewalks;
  for (int k = 0; k < nTracks; ++k) sample(tracks[k]);
  for (int k = 0; k < nTracks; ++k) sampled.nodes[k] = tracks[k].nodes, sampled.gaps[k] = tracks[k].gaps;
  sampled.report = report;
  if (tReroute0 == 0) tReroute0 = nowMs();
  rerouted = 0;
  rerouteShortSegments();
}

// A re-routed contour that crosses or touches itself (found by the insertion, before the mesh
// changes) is re-routed again from the contour as sampled, with the stretches at the place it failed
// left as they are; after three tries, the contour as sampled is inserted.
void State::insertOrFallBack(const SampledContours& sampled, size_t nPositions) {
  for (int attempt = 0;; ++attempt) {
    try {
      insert();
      return;
    } catch (const CutError&) {
      if (rerouted == 0 || insertApplied) throw;
      for (int k = 0; k < nTracks; ++k) tracks[k].nodes = sampled.nodes[k], tracks[k].gaps = sampled.gaps[k];
      work.pos.resize(nPositions);
      report = sampled.report;
      rerouted = 0;
      if (failedTriangle != kNone) frozenTriangles.insert(failedTriangle);
      if (failedVertex != kNone) frozenVertices.insert(failedVertex);
      failedTriangle = failedVertex = kNone;
      if (attempt < 3) rerouteShortSegments();
    }
  }
}

ContourCutResult State::finish() {
  if (finished) throw CutError("the contour cut is already finished");
  finished = true;
  const double t0 = nowMs();
  closeContours();
  // Re-routed nodes that make the contour cross or touch itself (found by the triangulation, before
  // anything changes) give way to the contour as sampled.
  SampledContours sampled;
  const size_t nPositions = work.pos.size();
  const ContourCutReport unsampled = report;
  double tReroute0 = 0;
  sampleAndReroute(unsampled, sampled, tReroute0);
  relocateRefinementVertices([&] { sampleAndReroute(unsampled, sampled, tReroute0); });
  const double t1 = nowMs();
  insertOrFallBack(sampled, nPositions);
  const double t2 = nowMs();
  bool separated = true;
  for (int k = 0; k < nTracks; ++k) separated = separate(tracks[k]) && separated;
  if (params.solid && !separated)
    throw CutError(
        "the solid cut does not separate the bone: the outer or the inner contour does not cut a region "
        "off its surface");
  report.separated = separated;
  const double t3 = nowMs();
  const std::vector<Tri> strip = params.solid ? closeGap() : std::vector<Tri>{};
  const double t4 = nowMs();
  const std::vector<uint32_t> changed = changedTriangles();
  measure(changed, strip);
  const double t5 = nowMs();
  ContourCutResult result = assemble(separated, strip, changed);
  const double t6 = nowMs();
  report.timingsMs = {{"project", tProject},       {"refine", tRefine},
                      {"intersect", tIntersect},   {"sample", t1 - t0},
                      {"reroute", t1 - tReroute0}, {"insert", t2 - t1},
                      {"separate", t3 - t2},       {"gap", t4 - t3},
                      {"measure", t5 - t4},        {"assemble", t6 - t5},
                      {"finish", t6 - t0},         {"cut", tProject + tRefine + tIntersect + (t6 - t0)}};
  result.report = report;
  return result;
}

}  // namespace cut::contour
