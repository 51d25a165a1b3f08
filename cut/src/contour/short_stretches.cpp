// Our addition: the nodes of a vertex contour that would give a new edge shorter than tau, found and
// re-routed in stretches (rerouteStretch), then the nodes the re-routing leaves moved or dropped.
#include "contour_state.h"

namespace cut::contour {

void State::nodeCorners(const Track& track, size_t k, std::vector<uint32_t>& out) const {
  const auto [before, after] = gapsAround(track, k);
  cornersAround(track.nodes[k], before, after, out);
}

// The nodes of a track that would give a new edge shorter than tau: a chord shorter than tau (not an
// input edge), a new node within tau of an end of its edge (or a corner of its triangle, inside one), a
// chord whose triangle cannot be re-triangulated without a short edge (chordEdgesOk), a vertex taken twice.
std::vector<uint8_t> State::badNodes(const Track& track) const {
  std::vector<uint32_t> corners;
  const size_t m = track.nodes.size();
  std::vector<uint8_t> bad(m, 0);
  std::unordered_map<uint32_t, int> taken;
  for (int u = 0; u < nTracks; ++u)
    for (const Node& n : tracks[u].nodes)
      if (n.kind == NodeKind::Vertex) ++taken[n.a];
  for (size_t k = 0; k < m; ++k)
    if (track.nodes[k].kind == NodeKind::Vertex && taken[track.nodes[k].a] > 1) bad[k] = 1;
  for (size_t k = 0; k < m; ++k) {
    if (!track.closed && k + 1 >= m) break;
    const size_t k1 = (k + 1) % m;
    if (glm::length(track.nodes[k1].p - track.nodes[k].p) < tau && !inputEdge(track.nodes[k], track.nodes[k1]))
      bad[k] = bad[k1] = 1;
  }
  for (size_t k = 0; k < m; ++k) {
    const Node& n = track.nodes[k];
    if (n.kind == NodeKind::Vertex) continue;
    nodeCorners(track, k, corners);
    if (n.kind == NodeKind::Edge) corners = {n.a, n.b};  // the opposite corners: as the chords allow
    for (uint32_t c : corners)
      if (glm::length(work.pos[c] - n.p) < tau) bad[k] = 1;
  }
  for (size_t k = 0; k < m; ++k) {
    if (!track.closed && k + 1 >= m) break;
    const size_t k1 = (k + 1) % m;
    if (!track.gaps[k].alongEdge && !chordEdgesOk(track.nodes[k], track.nodes[k1], track.gaps[k].triangle))
      bad[k] = bad[k1] = 1;
  }
  return bad;
}

// === Dropping a node: where the insertion would join two nodes that are not consecutive on the contour
// by an edge shorter than tau (crossings a and c of two edges of one triangle round a vertex V the
// contour passes, a V or V c running along an edge of that triangle), a or c is left out and its
// neighbours are joined directly, inside the triangle they share, when that chord keeps every promise.
// Whether node n (node k of the track) lies in working triangle t.
bool State::nodeIn(const Track& track, size_t k, const Node& n, uint32_t t) const {
  if (t == kNone) return false;
  if (n.kind == NodeKind::Vertex) return work.cornerOf(t, n.a) >= 0;
  if (n.kind == NodeKind::Edge) return work.cornerOf(t, n.a) >= 0 && work.cornerOf(t, n.b) >= 0;
  const auto [before, after] = gapsAround(track, k);
  return t == before || t == after;
}

// Whether the nodes [lo, hi] of the track (indices may run past the end of a closed contour; for an open
// one, lo may be 0 or hi m - 1: an end goes) may be replaced by repl: every new chord tau long (or an
// input edge) and within tau of the traced contour, and the traced contour within tau of the new chords.
bool State::replacementOk(const Track& track, long lo, long hi, const std::vector<Node>& repl) const {
  const long m = long(track.nodes.size());
  const bool closed = track.closed;
  auto at = [&](long i) -> const Node& { return track.nodes[size_t(((i % m) + m) % m)]; };
  const bool hasLeft = closed || lo > 0, hasRight = closed || hi + 1 < m;
  std::vector<const Node*> chain;
  if (hasLeft) chain.push_back(&at(lo - 1));
  for (const Node& n : repl) chain.push_back(&n);
  if (hasRight) chain.push_back(&at(hi + 1));
  if (chain.empty()) return false;
  const std::vector<uint32_t> segs =
      tracedSegmentsAround(track, long(at(hasLeft ? lo - 1 : lo).seg), long(at(hasRight ? hi + 1 : hi).seg));
  const double limit = tau * (1 - 1e-6);
  for (size_t i = 0; i + 1 < chain.size(); ++i) {
    const Node &x = *chain[i], &y = *chain[i + 1];
    if (glm::length(y.p - x.p) < tau && !inputEdge(x, y)) return false;
    size_t hint = 0;
    for (int j = 0; j <= 8; ++j)
      if (!tracedWithin(track, segs, x.p + (j / 8.0) * (y.p - x.p), limit, &hint)) return false;
  }
  // No fold: the contour never turns straight back.
  std::vector<Vec3> wide;
  if (closed || lo - 2 >= 0) wide.push_back(at(lo - 2).p);
  for (const Node* n : chain) wide.push_back(n->p);
  if (closed || hi + 2 < m) wide.push_back(at(hi + 2).p);
  if (folds(wide, 0, wide.size())) return false;
  std::vector<std::pair<Vec3, Vec3>> around, oldChords, newChords;
  for (long d = 1; d <= 4; ++d) {
    const long a = lo - 1 - d, b = hi + 1 + d;
    if (closed || a >= 0) around.push_back({at(a).p, at(a + 1).p});
    if (closed || b < m) around.push_back({at(b - 1).p, at(b).p});
  }
  for (long i = hasLeft ? lo - 1 : lo; i < (hasRight ? hi + 1 : hi); ++i) oldChords.push_back({at(i).p, at(i + 1).p});
  for (size_t i = 0; i + 1 < chain.size(); ++i) newChords.push_back({chain[i]->p, chain[i + 1]->p});
  return tracedStaysNear(track, segs, around, oldChords, newChords, tau, limit,
                         chain.size() == 1 ? &chain[0]->p : nullptr);
}

// Whether a node at x in triangles ct stays tau from every other node sharing a triangle with it (the
// nodes `mine` of the track, the one that moves and its neighbours, left out).
bool State::clearOfOtherNodes(const Track& track, std::array<size_t, 3> mine, const Vec3& x,
                              const std::array<uint32_t, 2>& ct) const {
  for (int u = 0; u < nTracks; ++u)
    for (size_t i = 0; i < tracks[u].nodes.size(); ++i) {
      if (&tracks[u] == &track && (i == mine[0] || i == mine[1] || i == mine[2])) continue;
      const Node& o = tracks[u].nodes[i];
      if (glm::length(o.p - x) < tau && shareTriangle(o, nodeTriangles(tracks[u], i, o), ct)) return false;
    }
  return true;
}

// The ends of an incision (an open contour's end not on the mesh border) may go: where the end or its
// neighbour would give a new edge shorter than tau, the end is left out or moved onto a corner of its
// stretch's triangle (within tau of the traced contour, a vertex not taken), one or two steps, when the
// contour's short stretches become fewer.
bool State::onBorder(const Track& track, size_t k) const {
  const Node& n = track.nodes[k];
  const uint32_t t = track.gaps[std::min(k, track.gaps.size() - 1)].triangle;
  if (n.kind == NodeKind::Vertex) return isBorderVertex(n.a, t);
  if (n.kind != NodeKind::Edge) return false;
  for (int e = 0; e < 3; ++e) {
    const uint32_t x = work.tri[t][e], y = work.tri[t][(e + 1) % 3];
    if (std::minmax(x, y) == std::minmax(n.a, n.b)) return work.opp[3 * t + uint32_t(e)] == engine::kBorder;
  }
  return false;
}

size_t State::badCount(const Track& track) const {
  const std::vector<uint8_t> bad = badNodes(track);
  return size_t(std::count(bad.begin(), bad.end(), uint8_t(1)));
}

// === Samples inside a triangle moved apart. The re-routing moves crossings and vertices only; a sample
// inside a triangle (NodeKind::Inside) with a chord shorter than tau (a contour smaller than a triangle,
// Douglas-Peucker's samples then closer than tau) may move within its triangle, off the traced contour
// but within tau of it: along the contour's normal there (both ways) or away from its neighbours, up to
// 0.9 tau. A move is kept when every promise holds (replacementOk, tau from the triangle's corners and
// from the other nodes in it, the traced contour within tau of the new chords) and the short stretches
// become fewer (badNodes), or as many and shorter by less (so that two moves may take two chords apart).
// Short chords' deficit: sum over chords shorter than tau (not input edges) of tau minus their length.
double State::shortDeficit(const Track& track) const {
  const size_t m = track.nodes.size();
  double sum = 0;
  for (size_t k = 0; k < m; ++k) {
    if (!track.closed && k + 1 >= m) break;
    const Node &x = track.nodes[k], &y = track.nodes[(k + 1) % m];
    const double l = glm::length(y.p - x.p);
    if (l < tau && !inputEdge(x, y)) sum += tau - l;
  }
  return sum;
}

// Whether point x lies in working triangle t (in its plane), margin a fraction of its size.
bool State::insideTriangle(uint32_t t, const Vec3& x) const {
  const Vec3 nrm = work.normal(t);
  for (int i = 0; i < 3; ++i) {
    const Vec3 a = work.corner(t, i), b = work.corner(t, (i + 1) % 3);
    if (glm::dot(glm::cross(b - a, x - a), nrm) <= 1e-9 * glm::dot(b - a, b - a)) return false;
  }
  return true;
}

// Re-routes every stretch of nodes that would give a new edge shorter than tau (see above).
void State::rerouteShortSegments() {
  for (int t = 0; t < nTracks; ++t) {
    Track& track = tracks[t];
    for (int pass = 0; pass < 4; ++pass) {
      std::unordered_set<uint32_t> used;
      for (int u = 0; u < nTracks; ++u)
        for (const Node& n : tracks[u].nodes)
          if (n.kind == NodeKind::Vertex) used.insert(n.a);
      const size_t m = track.nodes.size();
      const std::vector<uint8_t> bad = badNodes(track);
      // Stretches: the bad nodes and pass + 1 more on each side (free to move too), in runs; a stretch
      // that found no route is tried again wider in the next pass.
      const size_t widen = 1 + size_t(pass);
      std::vector<uint8_t> free(m, 0);
      for (size_t k = 0; k < m; ++k)
        if (bad[k])
          for (long d = -long(widen); d <= long(widen); ++d) {
            const long j = long(k) + d;
            if (track.closed) {
              free[size_t((j % long(m) + long(m)) % long(m))] = 1;
            } else if (j >= 0 && j < long(m)) {
              free[size_t(j)] = 1;
            }
          }
      if (!track.closed) free.front() = free.back() = 0;
      if (std::find(bad.begin(), bad.end(), 1) == bad.end()) break;
      // A closed contour starts at a fixed node (one is made fixed when all are free), so that no run
      // wraps round; runs longer than kLongestStretch are cut in pieces (elsewhere in each pass).
      if (track.closed) {
        size_t start = m;
        for (size_t i = 0; i < m && start == m; ++i)
          if (!free[(i + pass * 7) % m]) start = (i + pass * 7) % m;
        if (start == m) start = (pass * 7) % m, free[start] = 0;
        std::rotate(track.nodes.begin(), track.nodes.begin() + long(start), track.nodes.end());
        std::rotate(track.gaps.begin(), track.gaps.begin() + long(start), track.gaps.end());
        std::rotate(free.begin(), free.begin() + long(start), free.end());
      }
      constexpr size_t kLongestStretch = 32;
      std::vector<std::pair<size_t, size_t>> runs;  // (from, count)
      for (size_t k = 0; k < m; ++k) {
        if (!free[k]) continue;
        const bool cut = !runs.empty() && runs.back().second >= kLongestStretch &&
                         (k + pass * (kLongestStretch / 3)) % kLongestStretch == 0;
        if (!runs.empty() && runs.back().first + runs.back().second == k && runs.back().second < 2 * kLongestStretch &&
            !cut) {
          ++runs.back().second;
        } else {
          runs.push_back({k, 1});
        }
      }
      bool changed = false;
      // Back to front so that the indices of the runs not yet done stay valid; a run that reaches the end
      // of a closed contour (rerouteStretch rotates the contour for it) goes last, found from the end.
      std::sort(runs.begin(), runs.end(), [](auto x, auto y) { return x.first > y.first; });
      if (track.closed && !runs.empty() && runs.front().first + runs.front().second == m)
        std::rotate(runs.begin(), runs.begin() + 1, runs.end());
      for (auto [from, count] : runs) {
        if (track.closed && from + count == m) from = track.nodes.size() - count;
        // First with the walk's vertices as they are; where no route is found, round them.
        if (rerouteStretch(track, from, count, used, false) || rerouteStretch(track, from, count, used, true)) {
          changed = true;
          used.clear();
          for (int u = 0; u < nTracks; ++u)
            for (const Node& n : tracks[u].nodes)
              if (n.kind == NodeKind::Vertex) used.insert(n.a);
        }
      }
      if (!changed && pass > 0) break;
    }
    // What the re-routing leaves: incision ends, and nodes that the insertion would join though they are
    // not consecutive. Counted as re-routed, so that a contour that then crosses itself falls back.
    const std::vector<Node> nodes = track.nodes;
    spreadInsideNodes(track);
    trimIncisionEnds(track);
    dropCloseNeighbours(track);
    if (track.nodes.size() != nodes.size() ||
        !std::equal(nodes.begin(), nodes.end(), track.nodes.begin(),
                    [](const Node& x, const Node& y) { return x.p == y.p && x.kind == y.kind; }))
      ++rerouted;
  }
}

}  // namespace cut::contour
