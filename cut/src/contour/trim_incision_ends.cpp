// Our addition: the ends of an incision (an open contour not ending on the border) left out or moved
// onto a corner where they would give a new edge shorter than tau.
#include "contour_state.h"

namespace cut::contour {

// One step at an end (front or back): drop it (which < 0) or move it onto corner `which` of its
// stretch's triangle.
bool State::endStep(Track& track, bool front, int which) {
  const size_t m = track.nodes.size();
  if (m < 3) return false;
  const size_t e = front ? 0 : m - 1, nb = front ? 1 : m - 2, g = front ? 0 : m - 2;
  if (onBorder(track, e)) return false;
  if (which < 0) {
    if (!replacementOk(track, long(e), long(e), {})) return false;
    track.nodes.erase(track.nodes.begin() + long(e));
    track.gaps.erase(track.gaps.begin() + long(g));
    return true;
  }
  const uint32_t t = track.gaps[g].triangle;
  if (t == kNone || frozenTriangles.count(t)) return false;
  const uint32_t w = work.tri[t][size_t(which)];
  const Node& N = track.nodes[nb];
  const Node E = track.nodes[e];
  if (E.kind == NodeKind::Vertex && E.a == w) return false;
  for (int u = 0; u < nTracks; ++u)
    for (const Node& o : tracks[u].nodes)
      if (o.kind == NodeKind::Vertex && o.a == w) return false;
  if (frozenVertices.count(w)) return false;
  Node V{NodeKind::Vertex, w, 0, work.pos[w], E.seg, kNone};
  std::set<uint32_t> ends{w, N.a};
  if (N.kind == NodeKind::Edge) ends.insert(N.b);
  const bool along = N.kind != NodeKind::Inside && ends.size() <= 2;
  if (along && N.kind == NodeKind::Edge && !oppositeCornersClear(t, N.a, N.b, N.p)) return false;
  if (!along && !chordEdgesOk(N, V, t)) return false;
  if (!replacementOk(track, long(e), long(e), {V})) return false;
  track.nodes[e] = V;
  track.gaps[g] = {t, along};
  return true;
}

void State::trimIncisionEnds(Track& track) {
  if (track.closed || track.endsOnBorder) return;
  for (bool front : {true, false}) {
    for (int guard = 0; guard < 3; ++guard) {
      const size_t m = track.nodes.size();
      if (m < 3) break;
      const std::vector<uint8_t> bad = badNodes(track);
      const size_t e = front ? 0 : m - 1, nb = front ? 1 : m - 2;
      if (!bad[e] && !bad[nb]) break;
      const size_t before = size_t(std::count(bad.begin(), bad.end(), uint8_t(1)));
      const std::vector<Node> nodes = track.nodes;
      const std::vector<Gap> gaps = track.gaps;
      bool done = false;
      for (int first = -1; first < 3 && !done; ++first)
        for (int second = -2; second < 3 && !done; ++second) {
          track.nodes = nodes;
          track.gaps = gaps;
          if (!endStep(track, front, first)) continue;
          if (second > -2 && !endStep(track, front, second)) continue;
          done = badCount(track) < before;
        }
      if (!done) {
        track.nodes = nodes;
        track.gaps = gaps;
        break;
      }
    }
  }
}

}  // namespace cut::contour
