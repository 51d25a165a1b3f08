// One attempt at the cut of the section: the paper's steps (label, split, border, cap) with our additions
// between them (flat elements, chords, the cap held off the surface). An attempt that must release
// vertices returns nothing, and the caller makes another (plane_cut.cpp).

#include "plane/attempt.h"

#include "common/timing.h"

namespace cut::plane {

using detail::nowMs;

std::optional<SectionCut> attempt(Section& s, const AttemptSetup& setup, const Releases& releases,
                                  SectionCapper& capper, Retry& retry, PlaneCutReport& report, int restarts) {
  const double tAttempt = nowMs();
  PlaneCutDiagnostics& diagnostics = report.diagnostics;
  std::map<std::string, double>& timings = report.timingsMs;
  SectionCut out;
  // Counted anew by each attempt, and by a restart of one.
  diagnostics.releasedVertices = releases.nReleased;
  diagnostics.collapsedEdges = diagnostics.capFlips = diagnostics.capRegions = diagnostics.chordsFlipped = 0;

  Labels labels = labelVertices(s, setup.rho, releases, diagnostics.releasedVertices);
  const double t1 = nowMs();

  SplitSection split = splitSection(s, setup.target.mesh(), setup.rho, releases, labels, out);
  report.straddlingTriangles = split.straddling;
  diagnostics.collapsedEdges = split.collapsedEdges;
  report.splitEdges = s.positions.size() - s.nInput;
  const double t2 = nowMs();

  VertexRelease releaser(s, labels, releases, setup.rho, retry);
  const BandEdges band = findBandEdges(out, labels, s.positions.size());
  const std::vector<FlatGroup> lone = loneGroups(split, band, out.tris.size());
  const Border border = findBorder(band, setup.target.components(), s.positions, setup.capped);
  out.saddle = border.saddle;
  const double t3 = nowMs();

  std::vector<uint8_t> capIsNew;
  if (setup.capped && !border.edges.empty() &&
      !capBorder(setup, s, border, capper, releaser, retry, out, capIsNew))
    return std::nullopt;
  const double tCapped = nowMs();

  std::vector<uint32_t> flatEars;
  if (setup.capped)
    report.splitEdges += keepChords(setup, {band, border, split, restarts < 2}, s, capper, capIsNew, split.newFrom,
                                    flatEars, out, diagnostics);
  measureBorder(border, s, report);

  if ((!lone.empty() && restarts == 0) || !flatEars.empty()) {
    bool flipped = false;
    for (const FlatGroup& group : lone) {
      if (restarts > 0 || !coveredByCap(group, out, s.positions, setup.n)) continue;
      for (const auto& [e, k] : group) s.sideByArea[k] = int8_t(-s.sideByArea[k]);
      flipped = true;
    }
    for (const uint32_t k : flatEars) s.sideByArea[k] = int8_t(-s.sideByArea[k]), flipped = true;
    s.flatEarsMoved += flatEars.size();
    if (flipped) {
      const Releases again{releases.released, releases.nReleased, releases.releaseAll, nullptr};
      return attempt(s, setup, again, capper, retry, report, restarts + 1);
    }
  }
  if (!out.cap.empty() &&
      !holdCapOffSurface(setup, releases, {band, border, split, labels}, s, capper, capIsNew, releaser, retry, out,
                         diagnostics))
    return std::nullopt;
  out.nSplit = split.nSplit;
  out.newFrom = std::move(split.newFrom);
  out.border = border.edges;
  report.capTriangles = out.cap.size();
  const double t4 = nowMs();
  timings["label"] = t1 - tAttempt;
  timings["split"] = t2 - t1;
  timings["border"] = t3 - t2;
  timings["cap"] = tCapped - t3;
  timings["cap_check"] = t4 - tCapped;
  return out;
}

}  // namespace cut::plane
