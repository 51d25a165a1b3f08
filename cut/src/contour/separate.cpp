// The cut region (paper, section 3.3.6): two simultaneous breadth-first searches from the two sides
// of the first contour edge; the first to run out is the smaller region, so cost follows it.
#include "contour_state.h"

namespace cut::contour {

bool State::separate(Track& track) {
  if (track.nodes.size() < 2 || (!track.closed && !track.endsOnBorder)) return false;
  const uint32_t h = findHalfEdge(track.nodes[0].id, track.nodes[1].id, track.gaps[0].triangle);
  if (h == kNone || work.opp[h] >= engine::kNonManifold) return false;
  if (stamp.size() < work.tri.size()) stamp.resize(work.tri.size(), 0);
  generation += 2;
  const uint32_t mark[2] = {generation, generation + 1};
  std::vector<uint32_t> queue[2] = {{engine::triangleOf(h)}, {engine::triangleOf(work.opp[h])}};
  size_t head[2] = {0, 0};
  stamp[queue[0][0]] = mark[0];
  if (stamp[queue[1][0]] == mark[0]) return false;
  stamp[queue[1][0]] = mark[1];
  for (;;) {
    for (int s = 0; s < 2; ++s) {
      if (head[s] == queue[s].size()) {
        track.region = std::move(queue[s]);
        return true;
      }
      const uint32_t f = queue[s][head[s]++];
      for (uint32_t i = 0; i < 3; ++i) {
        if (barrier.count(edgeKey(work.tri[f][i], work.tri[f][(i + 1) % 3]))) continue;
        const uint32_t o = work.opp[3 * f + i];
        if (o >= engine::kNonManifold) continue;
        const uint32_t g = engine::triangleOf(o);
        if (stamp[g] == mark[s]) continue;
        if (stamp[g] == mark[1 - s]) return false;
        stamp[g] = mark[s];
        queue[s].push_back(g);
      }
    }
  }
}

}  // namespace cut::contour
