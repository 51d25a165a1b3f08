// Not the paper's: a vertex left up to rho off the plane tilts the cap's triangles at it, or dips a
// surface triangle through the cap; where the surface next to the border is shallow, cap and surface can
// cross. Each crossing pair is tested exactly (cap_check.h); cap flips and regions (cap_flips.h) hold
// what they can off the surface, and for each pair left one vertex is released (release.cpp) and the cut
// made again.

#include <string>

#include "cap_check.h"
#include "plane/attempt.h"
#include "plane/cap_flips.h"

namespace cut::plane {

namespace {

// Per surface triangle near the border, whether it may differ from the last attempt's: one that has no
// changed vertex is the same (its corners kept their labels, so its split did not change), and so is a
// new vertex on an edge between unchanged ones.
std::vector<uint8_t> changedSurface(const std::vector<uint8_t>& changed, const Section& s,
                                    const std::vector<std::pair<uint32_t, uint32_t>>& newFrom,
                                    const std::vector<Tri>& nearBorder) {
  std::vector<uint8_t> vertexChanged(changed.begin(), changed.end());
  vertexChanged.resize(s.positions.size());
  for (size_t k = 0; k < newFrom.size(); ++k)
    vertexChanged[s.nInput + k] = vertexChanged[newFrom[k].first] || vertexChanged[newFrom[k].second];
  std::vector<uint8_t> surfaceIsNew;
  surfaceIsNew.reserve(nearBorder.size());
  for (const Tri& t : nearBorder)
    surfaceIsNew.push_back(vertexChanged[t[0]] || vertexChanged[t[1]] || vertexChanged[t[2]]);
  return surfaceIsNew;
}

}  // namespace

bool holdCapOffSurface(const AttemptSetup& setup, const Releases& releases, const CrossingStage& in, Section& s,
                       SectionCapper& capper, std::vector<uint8_t>& capIsNew, VertexRelease& releaser, Retry& retry,
                       SectionCut& out, PlaneCutDiagnostics& diagnostics) {
  const std::vector<Vec3>& positions = s.positions;
  std::vector<Tri>& cap = out.cap;
  std::vector<Tri> nearBorder;
  for (const Tri& t : out.tris)
    if (in.border.on(t[0]) || in.border.on(t[1]) || in.border.on(t[2])) nearBorder.push_back(t);
  std::vector<uint8_t> tilted(positions.size(), 0);
  for (uint32_t v = 0; v < s.nInput; ++v)
    tilted[v] = (in.labels.side[v] == 0 && s.dist[v] != 0.0) || in.labels.collapsed[v];
  std::vector<uint8_t> surfaceIsNew;
  const bool incremental = releases.changed && capIsNew.size() == cap.size();
  if (incremental) surfaceIsNew = changedSurface(*releases.changed, s, in.split.newFrom, nearBorder);
  // On one thread: the other core runs the searches beside the attempts.
  auto crossing = detail::crossingCapTriangles(positions, tilted, nearBorder, cap, incremental ? &capIsNew : nullptr,
                                               incremental ? &surfaceIsNew : nullptr, false);
  // Cap edges flipped where that holds the cap off the surface; the pairs left release a vertex.
  if (!crossing.empty()) {
    std::vector<Tri> replaced;
    std::vector<uint8_t> flippedHere;
    crossing = flipCapOffSurface(positions, setup.n, tilted, nearBorder,
                                 [&](uint32_t a, uint32_t b) { return in.band.has(a, b); }, cap, crossing, replaced,
                                 flippedHere, diagnostics.capFlips, diagnostics.capRegions);
    for (const Tri& t : replaced) capper.forget(positions, t);
    if (capIsNew.size() == cap.size())
      for (size_t c = 0; c < cap.size(); ++c) capIsNew[c] |= flippedHere[c];
  }
  // One vertex per crossing pair (release.cpp), labelled on its side at once, so that the choices after
  // it count the edges its release makes cross.
  for (const auto& [c, t] : crossing) {
    const Tri &surface = nearBorder[t], &capTriangle = cap[c];
    if (releaser.uncollapse({surface[0], surface[1], surface[2], capTriangle[0], capTriangle[1], capTriangle[2]}))
      continue;
    const uint32_t v =
        releaser.choose({surface[0], surface[1], surface[2], capTriangle[0], capTriangle[1], capTriangle[2]}, 3);
    if (v != kNoVertex)
      releaser.release(v);
    else
      retry.leftAsItWas = true;  // nothing of this pair is released: it may cross again
  }
  if (!crossing.empty()) {
    if (retry.vertices.empty()) {
      const Vec3& p = positions[cap[crossing[0].first][0]];
      throw CutError("the cap would cross the surface near (" + std::to_string(p.x) + ", " + std::to_string(p.y) +
                     ", " + std::to_string(p.z) + "); move the plane by more than rho");
    }
    return false;
  }
  out.nearBorder = std::move(nearBorder);
  out.tilted = std::move(tilted);
  return true;
}

}  // namespace cut::plane
