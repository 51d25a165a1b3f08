// What the cut is measured by: the deviation between the vertex contour and the traced contour.
#include "contour_state.h"

namespace cut::contour {

// Deviation between a track's vertex contour and its traced contour (both ways), sampled finely.
double State::deviation(const Track& track) const {
  const size_t nT = track.points.size(), nN = track.nodes.size();
  const size_t nSeg = track.closed ? nT : nT - 1, nChord = track.closed ? nN : nN - 1;
  if (nSeg == 0 || nChord == 0) return 0.0;
  auto segWindow = [&](size_t k, auto&& visit) {
    const long sA = long(track.nodes[k].seg), sB0 = long(track.nodes[(k + 1) % nN].seg);
    long sB = sB0;
    if (track.closed && sB < sA) sB += long(nT);
    if (track.closed && k + 1 == nN && sB == sA) sB += long(nT) - 1;  // back round to the start
    for (long s = sA - 8; s <= sB + 8 && s - sA < long(nSeg) + 1; ++s) {
      long w = s;
      if (track.closed) {
        w = ((w % long(nT)) + long(nT)) % long(nT);
      } else if (w < 0 || w >= long(nSeg)) {
        continue;
      }
      visit(size_t(w));
    }
  };
  auto traced = [&](uint32_t s) { return tracedSegment(track, s); };
  auto chord = [&](uint32_t k) {
    return std::pair<const Vec3&, const Vec3&>{track.nodes[k].p, track.nodes[(k + 1) % nN].p};
  };
  double worst = 0;
  std::vector<uint32_t> window, chordAt(nSeg + 1, 0);
  for (size_t k = 0; k < nChord; ++k) {
    const Vec3 a = track.nodes[k].p, b = track.nodes[(k + 1) % nN].p;
    window.clear();
    segWindow(k, [&](size_t s) {
      window.push_back(uint32_t(s));
      ++chordAt[s + 1];
    });
    size_t hint = 0;
    if (!window.empty())
      for (int i = 0; i <= 8; ++i) worst = raiseToNearest(worst, a + (i / 8.0) * (b - a), window, traced, &hint);
  }
  // The chords whose window holds each segment (chordAt: offsets into chords), for the other direction.
  for (size_t s = 0; s < nSeg; ++s) chordAt[s + 1] += chordAt[s];
  std::vector<uint32_t> chords(chordAt[nSeg]), fill(chordAt.begin(), chordAt.end() - 1);
  for (size_t k = 0; k < nChord; ++k) segWindow(k, [&](size_t s) { chords[fill[s]++] = uint32_t(k); });
  for (size_t s = 0; s < nSeg; ++s) {
    const Vec3 a = track.points[s], b = track.points[(s + 1) % nT];
    const std::span<const uint32_t> near(chords.data() + chordAt[s], chordAt[s + 1] - chordAt[s]);
    size_t hint = 0;
    if (!near.empty())
      for (int i = 0; i <= 4; ++i) worst = raiseToNearest(worst, a + (i / 4.0) * (b - a), near, chord, &hint);
  }
  return worst;
}

// The working triangles the cut created or changed, in increasing order.
std::vector<uint32_t> State::changedTriangles() const {
  std::vector<uint32_t> changed = newTriangles;
  for (uint32_t t = work.nT0; t < work.tri.size(); ++t) changed.push_back(t);
  for (uint32_t t : work.modified) changed.push_back(t);
  std::sort(changed.begin(), changed.end());
  changed.erase(std::unique(changed.begin(), changed.end()), changed.end());
  return changed;
}

// The report's measures of what the cut created (before the arrays move into the result): the shortest
// new edge, the new edges shorter than tau, the smallest new angle, the deviation from the traced contour.
void State::measure(const std::vector<uint32_t>& changed, const std::vector<Tri>& strip) {
  double shortest = 1e300, smallest = M_PI;
  std::unordered_set<uint64_t> counted;
  auto edge = [&](uint32_t u, uint32_t w) {
    if (!counted.insert(edgeKey(u, w)).second) return;
    const double l = glm::length(work.pos[u] - work.pos[w]);
    shortest = std::min(shortest, l);
    report.newEdgesShorterThanTau += l < tau;
  };
  for (uint32_t t : changed) {
    const Tri& tri = work.tri[t];
    smallest = std::min(smallest, engine::triangleMinAngle(work.pos[tri[0]], work.pos[tri[1]], work.pos[tri[2]]));
    for (int i = 0; i < 3; ++i)
      if (tri[i] >= work.nV0 || tri[(i + 1) % 3] >= work.nV0) edge(tri[i], tri[(i + 1) % 3]);
  }
  for (const Tri& tri : strip) {  // the strip's edges across the wall are new even between old vertices
    smallest = std::min(smallest, engine::triangleMinAngle(work.pos[tri[0]], work.pos[tri[1]], work.pos[tri[2]]));
    for (int i = 0; i < 3; ++i)
      if (!barrier.count(edgeKey(tri[i], tri[(i + 1) % 3])) || tri[i] >= work.nV0 || tri[(i + 1) % 3] >= work.nV0)
        edge(tri[i], tri[(i + 1) % 3]);
  }
  report.shortestNewEdge = shortest < 1e300 ? shortest : 0.0;
  report.smallestNewAngleDeg = smallest * 180.0 / M_PI;
  double dev = 0;
  for (int k = 0; k < nTracks; ++k) dev = std::max(dev, deviation(tracks[k]));
  report.hausdorff = dev;
}

}  // namespace cut::contour
