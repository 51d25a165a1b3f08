// Our addition: samples inside a triangle moved apart, off the traced contour but within tau of it,
// where their chords are shorter than tau.
#include "contour_state.h"

namespace cut::contour {

bool State::moveInsideNode(Track& track, size_t k) {
  const size_t m = track.nodes.size();
  if (m < 3 || (!track.closed && (k == 0 || k + 1 >= m))) return false;
  const Node n = track.nodes[k];
  if (n.kind != NodeKind::Inside) return false;
  const size_t p = (k + m - 1) % m, q = (k + 1) % m;
  const uint32_t t = track.gaps[k].triangle;
  if (t == kNone || track.gaps[p].triangle != t || track.gaps[p].alongEdge || track.gaps[k].alongEdge ||
      frozenTriangles.count(t))
    return false;
  const Vec3 nrm = work.normal(t);
  auto inPlane = [&](Vec3 v) {
    v -= glm::dot(v, nrm) * nrm;
    const double l = glm::length(v);
    return l > 1e-12 ? v / l : Vec3(0.0);
  };
  const Vec3 P = track.nodes[p].p, Q = track.nodes[q].p;
  const Vec3 side = inPlane(glm::cross(nrm, Q - P));
  std::vector<Vec3> dirs{side, -side, inPlane(n.p - P), inPlane(n.p - Q)};
  Vec3 centre(0.0);  // the local centre of the contour: its nodes up to four each way
  int nCentre = 0;
  for (long d = -4; d <= 4; ++d) {
    const long j = long(k) + d;
    if (!track.closed && (j < 0 || j >= long(m))) continue;
    centre += track.nodes[size_t(((j % long(m)) + long(m)) % long(m))].p, ++nCentre;
  }
  dirs.push_back(inPlane(n.p - centre / double(nCentre)));
  // The traced segments round the node, and the nodes round it after a move (for the traced contour's
  // distance to the chords: replacementOk's chords round a short closed contour hold the old position).
  const std::vector<uint32_t> segs = tracedSegmentsAround(track, long(track.nodes[p].seg), long(track.nodes[q].seg));
  const uint32_t nT = uint32_t(track.points.size());
  const size_t badBefore = badCount(track);
  const double deficitBefore = shortDeficit(track);
  const double limit = tau * (1 - 1e-6);
  auto chordsDistance = [&](const Vec3& x) {
    double best = 1e300;
    const long span = std::min(long(m), 9L);
    for (long d = -span / 2; d < span - span / 2; ++d) {
      const long j = long(k) + d;
      if (!track.closed && (j < 0 || j + 1 >= long(m))) continue;
      const Vec3 a = track.nodes[size_t(((j % long(m)) + long(m)) % long(m))].p;
      const Vec3 b = track.nodes[size_t((((j + 1) % long(m)) + long(m)) % long(m))].p;
      best = std::min(best, pointSegmentDistance(x, a, b));
    }
    return best;
  };
  Node best = n;
  size_t bestBad = badBefore;
  double bestDeficit = deficitBefore, bestMove = 1e300;
  for (const Vec3& dir : dirs) {
    if (glm::length(dir) == 0) continue;
    for (int j = 1; j <= 9; ++j) {
      Node c = n;
      c.p = n.p + (0.1 * j * tau) * dir;
      if (!insideTriangle(t, c.p)) break;
      bool ok = true;
      for (uint32_t v : work.tri[t])
        if (glm::length(work.pos[v] - c.p) < tau) ok = false;
      if (!ok || !chordEdgesOk(track.nodes[p], c, t) || !chordEdgesOk(c, track.nodes[q], t)) continue;
      if (!clearOfOtherNodes(track, {k, p, q}, c.p, {t, kNone}) || !replacementOk(track, long(k), long(k), {c}))
        continue;
      track.nodes[k] = c;
      for (uint32_t s : segs)
        for (int i = 0; i <= 8 && ok; ++i) {
          const Vec3 x = track.points[s] + (i / 8.0) * (track.points[(s + 1) % nT] - track.points[s]);
          if (chordsDistance(x) > limit) ok = false;
        }
      const size_t bad = ok ? badCount(track) : badBefore + 1;
      const double deficit = shortDeficit(track);
      track.nodes[k] = n;
      if (!ok) continue;
      const double move = 0.1 * j * tau;
      if (bad < bestBad || (bad == bestBad && deficit < bestDeficit - 1e-9 * tau) ||
          (bad == bestBad && std::abs(deficit - bestDeficit) <= 1e-9 * tau && move < bestMove &&
           (bad < badBefore || deficit < deficitBefore - 1e-9 * tau))) {
        best = c, bestBad = bad, bestDeficit = deficit, bestMove = move;
      }
    }
  }
  if (bestBad > badBefore || (bestBad == badBefore && !(bestDeficit < deficitBefore - 1e-9 * tau))) return false;
  track.nodes[k] = best;
  return true;
}

void State::spreadInsideNodes(Track& track) {
  for (int guard = 0; guard < 8; ++guard) {
    const std::vector<uint8_t> bad = badNodes(track);
    bool changed = false;
    for (size_t k = 0; k < track.nodes.size(); ++k)
      if (bad[k] && track.nodes[k].kind == NodeKind::Inside && moveInsideNode(track, k)) changed = true;
    if (!changed) break;
  }
}

}  // namespace cut::contour
