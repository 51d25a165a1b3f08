// Our addition: nodes that are not consecutive but that the insertion would join by an edge shorter
// than tau, one of them dropped or slid along its edge apart from the other.
#include "contour_state.h"

namespace cut::contour {

// Leaves node k of the track out (not an end of an open one), its neighbours joined inside a triangle
// they share, not along an edge of it.
bool State::dropNode(Track& track, size_t k) {
  const size_t m = track.nodes.size();
  if (m < (track.closed ? 4u : 3u) || (!track.closed && (k == 0 || k + 1 >= m))) return false;
  const size_t p = (k + m - 1) % m, q = (k + 1) % m;
  const Node &P = track.nodes[p], &Q = track.nodes[q];
  uint32_t t = kNone;
  for (uint32_t c : {track.gaps[p].triangle, track.gaps[k].triangle})
    if (nodeIn(track, p, P, c) && nodeIn(track, q, Q, c)) {
      t = c;
      break;
    }
  if (t == kNone || frozenTriangles.count(t)) return false;
  // Along an edge of t (both on one edge): the chord is that edge, no constraint; a crossing on it is
  // joined to the corners opposite it on both sides, which must be tau from it.
  bool along = false;
  if (P.kind != NodeKind::Inside && Q.kind != NodeKind::Inside) {
    std::set<uint32_t> ends{P.a, Q.a};
    if (P.kind == NodeKind::Edge) ends.insert(P.b);
    if (Q.kind == NodeKind::Edge) ends.insert(Q.b);
    along = ends.size() <= 2;
    if (along) {
      if (ends.size() < 2) return false;
      for (const Node* n : {&P, &Q})
        if (n->kind == NodeKind::Edge && !oppositeCornersClear(t, *ends.begin(), *ends.rbegin(), n->p)) return false;
    }
  }
  if (!along && !chordEdgesOk(P, Q, t)) return false;
  if (!replacementOk(track, long(k), long(k), {})) return false;
  const std::vector<Node> nodes = track.nodes;
  const std::vector<Gap> gaps = track.gaps;
  const size_t badBefore = badCount(track);
  track.gaps[p] = {t, along};
  track.nodes.erase(track.nodes.begin() + long(k));
  track.gaps.erase(track.gaps.begin() + long(k));
  if (badCount(track) > badBefore) {
    track.nodes = nodes;
    track.gaps = gaps;
    return false;
  }
  return true;
}

// Slides crossing k of the track along its edge until it is tau from point away (another node of one of
// its triangles), keeping every promise (the least move that does); false when none does.
bool State::slideApart(Track& track, size_t k, const Vec3& away) {
  const size_t m = track.nodes.size();
  if (!track.closed && (k == 0 || k + 1 >= m)) return false;
  const Node n = track.nodes[k];
  if (n.kind != NodeKind::Edge) return false;
  const size_t p = (k + m - 1) % m, q = (k + 1) % m;
  const Vec3 x = work.pos[n.a], y = work.pos[n.b];
  if (frozenTriangles.count(track.gaps[p].triangle) || frozenTriangles.count(track.gaps[k].triangle)) return false;
  const double len = glm::length(y - x);
  if (len < 2 * tau) return false;
  const double s0 = glm::dot(n.p - x, y - x) / (len * len);
  std::vector<double> ss;
  for (int j = 0; j <= 64; ++j) ss.push_back(tau / len * (1 + 1e-9) + j / 64.0 * (1 - 2 * tau / len * (1 + 1e-9)));
  std::sort(ss.begin(), ss.end(), [&](double u, double v) { return std::abs(u - s0) < std::abs(v - s0); });
  const std::vector<Node> nodes = track.nodes;
  const size_t badBefore = badCount(track);
  for (double sv : ss) {
    Node c = n;
    c.p = x + sv * (y - x);
    if (glm::length(c.p - away) < tau) continue;
    if (!track.gaps[p].alongEdge && !chordEdgesOk(track.nodes[p], c, track.gaps[p].triangle)) continue;
    if (!track.gaps[k].alongEdge && !chordEdgesOk(c, track.nodes[q], track.gaps[k].triangle)) continue;
    if (!clearOfOtherNodes(track, {k, p, q}, c.p, nodeTriangles(track, k, c)) ||
        !replacementOk(track, long(k), long(k), {c}))
      continue;
    track.nodes[k] = c;
    if (badCount(track) <= badBefore) return true;
    track.nodes = nodes;
  }
  return false;
}

// Nodes a and c round a node V (k - 1, k, k + 1) that the insertion would join by an edge shorter than
// tau (both new, sharing a triangle): a or c is dropped where it can be.
void State::dropCloseNeighbours(Track& track) {
  for (int guard = 0; guard < 16; ++guard) {
    bool changed = false;
    const size_t m = track.nodes.size();
    for (size_t k = 0; k < m && !changed; ++k) {
      if (!track.closed && (k == 0 || k + 1 >= m)) continue;
      const size_t a = (k + m - 1) % m, c = (k + 1) % m;
      const Node &A = track.nodes[a], &C = track.nodes[c];
      if (A.kind == NodeKind::Vertex || C.kind == NodeKind::Vertex || glm::length(A.p - C.p) >= tau) continue;
      if (!shareTriangle(A, nodeTriangles(track, a, A), nodeTriangles(track, c, C))) continue;
      changed = dropNode(track, a) || dropNode(track, c) || slideApart(track, c, A.p) || slideApart(track, a, C.p);
    }
    if (!changed) break;
  }
}

}  // namespace cut::contour
