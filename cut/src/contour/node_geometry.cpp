// Our addition, for the re-routing of short stretches: where a node of the vertex contour lies, which
// chords the insertion may make without an edge shorter than tau, and distances to the traced contour.
#include "contour_state.h"

namespace cut::contour {

// Corners of the triangles on node n's edge (Edge nodes) or holding it (Inside nodes); before and after
// are the triangles of the contour's stretches before and after n.
void State::cornersAround(const Node& node, uint32_t before, uint32_t after, std::vector<uint32_t>& out) const {
  out.clear();
  const std::array<uint32_t, 2> t = trianglesAround(node, before, after);
  for (uint32_t f : t)
    if (f != kNone)
      for (uint32_t v : work.tri[f]) out.push_back(v);
}

// The working triangles (one or two) that node n lies in: both triangles of its edge, or the one it is
// inside. None for a vertex.
std::array<uint32_t, 2> State::trianglesAround(const Node& n, uint32_t before, uint32_t after) const {
  std::array<uint32_t, 2> out{kNone, kNone};
  if (n.kind == NodeKind::Vertex) return out;
  for (uint32_t t : {after, before}) {
    if (t == kNone) continue;
    if (n.kind == NodeKind::Inside) return {t, kNone};
    for (int i = 0; i < 3; ++i) {
      const uint32_t x = work.tri[t][i], y = work.tri[t][(i + 1) % 3];
      if (!((x == n.a && y == n.b) || (x == n.b && y == n.a))) continue;
      const uint32_t o = work.opp[3 * t + uint32_t(i)];
      return {t, o < engine::kNonManifold ? engine::triangleOf(o) : kNone};
    }
  }
  return out;
}

// The triangles of the stretches before and after node k of a track.
std::pair<uint32_t, uint32_t> State::gapsAround(const Track& track, size_t k) const {
  const size_t nG = track.gaps.size();
  const uint32_t after = track.gaps[k < nG ? k : nG - 1].triangle;
  const uint32_t before = track.gaps[k > 0 ? k - 1 : (track.closed ? nG - 1 : 0)].triangle;
  return {before, after};
}

std::array<uint32_t, 2> State::nodeTriangles(const Track& track, size_t k, const Node& n) const {
  const auto [before, after] = gapsAround(track, k);
  return trianglesAround(n, before, after);
}

// Whether the insertion may join node o (lying in triangles ot) and a new node lying in triangles qt:
// they share a triangle, or o is a vertex of one of qt.
bool State::shareTriangle(const Node& o, const std::array<uint32_t, 2>& ot, const std::array<uint32_t, 2>& qt) const {
  for (uint32_t q : qt) {
    if (q == kNone) continue;
    if (o.kind == NodeKind::Vertex ? work.cornerOf(q, o.a) >= 0 : (q == ot[0] || q == ot[1])) return true;
  }
  return false;
}

// Whether a chord between nodes x and y is an edge of the input (between two of its vertices: the
// chord of two corners is an edge of their triangle), so not a new edge however short.
bool State::inputEdge(const Node& x, const Node& y) const {
  return x.kind == NodeKind::Vertex && y.kind == NodeKind::Vertex && x.a < work.nV0 && y.a < work.nV0;
}

// Whether the chord x -> y of the contour in triangle t leaves t's insertion free of new edges shorter
// than tau where t holds only x and y: two crossings of edges A B and B C give the quad A x y C, whose
// diagonal the insertion chooses (one of A y and x C must be tau long); a crossing of an edge that the
// chord does not leave over (the other end a corner of that edge, or on the same edge) is joined to the
// opposite corner; a point inside keeps tau from every corner. The ends of a crossing's own edge are
// checked with its options.
bool State::chordEdgesOk(const Node& x, const Node& y, uint32_t t) const {
  if (t == kNone) return true;
  const Tri& T = work.tri[t];
  auto far = [&](const Node& n, uint32_t c) { return glm::length(work.pos[c] - n.p) >= tau; };
  auto opposite = [&](const Node& n) {  // the corner of t not on n's edge
    for (uint32_t c : T)
      if (c != n.a && c != n.b) return c;
    return kNone;
  };
  for (const Node* n : {&x, &y})
    if (n->kind == NodeKind::Inside)
      for (uint32_t c : T)
        if (!far(*n, c)) return false;
  if (x.kind == NodeKind::Edge && y.kind == NodeKind::Edge) {
    uint32_t B = kNone;
    for (uint32_t u : {x.a, x.b})
      if (u == y.a || u == y.b) B = u;
    if (B == kNone || std::minmax(x.a, x.b) == std::minmax(y.a, y.b)) {  // the same edge: both joined to the corner
      const uint32_t c = opposite(x);
      return c == kNone || (far(x, c) && far(y, c));
    }
    const uint32_t A = x.a == B ? x.b : x.a, C = y.a == B ? y.b : y.a;
    return far(x, C) || far(y, A);
  }
  for (const auto& [e, o] : {std::pair{&x, &y}, std::pair{&y, &x}}) {
    if (e->kind != NodeKind::Edge) continue;
    if (o->kind == NodeKind::Vertex && o->a != e->a && o->a != e->b) continue;  // the chord to the opposite corner
    if (o->kind == NodeKind::Inside) continue;  // a triangulation with a point inside: checked above
    const uint32_t c = opposite(*e);
    if (c != kNone && !far(*e, c)) return false;
  }
  return true;
}

// The traced segments of the track from segment lo - 3 to hi + 3, in order along the contour (round the
// start of a closed one, clipped to the ends of an open one).
std::vector<uint32_t> State::tracedSegmentsAround(const Track& track, long lo, long hi) {
  const uint32_t nT = uint32_t(track.points.size()), nSeg = track.closed ? nT : nT - 1;
  std::vector<uint32_t> segs;
  lo -= 3, hi += 3;
  if (track.closed && hi < lo + 3) hi += nT;
  for (long s = lo; s <= hi && segs.size() < nSeg; ++s) {
    if (track.closed) {
      segs.push_back(uint32_t(((s % long(nT)) + long(nT)) % long(nT)));
    } else if (s >= 0 && s < long(nSeg)) {
      segs.push_back(uint32_t(s));
    }
  }
  return segs;
}

// Distance (mm) from x to the traced segments segs of the track.
double State::tracedDistanceTo(const Track& track, const std::vector<uint32_t>& segs, const Vec3& x) {
  const uint32_t nT = uint32_t(track.points.size());
  double best = 1e300;
  for (uint32_t s : segs) best = std::min(best, pointSegmentDistance(x, track.points[s], track.points[(s + 1) % nT]));
  return best;
}

// Whether x lies within r (mm) of one of the traced segments segs: the first one near enough answers,
// tried from *hint on (null: from the start; see raiseToNearest).
bool State::tracedWithin(const Track& track, const std::vector<uint32_t>& segs, const Vec3& x, double r, size_t* hint) {
  auto seg = [&](uint32_t s) { return tracedSegment(track, s); };
  return raiseToNearest(r, x, segs, seg, hint) <= r;
}

// max(floor, the largest distance from the traced segments segs of samples along chord a b): the ends
// are left out (they are within tau already); a value above budget or limit as soon as it exceeds one
// of them. The scans start at traced segment near (one near a).
double State::chordDeviationFrom(const Track& track, const std::vector<uint32_t>& segs, const Vec3& a, const Vec3& b,
                                 uint32_t near, double limit, double floor, double budget) {
  const uint32_t nT = uint32_t(track.points.size());
  auto seg = [&](uint32_t s) { return tracedSegment(track, s); };
  double worst = floor;
  size_t hint = segs.empty() ? 0 : (near + nT - segs[0]) % nT;  // segs run on from segs[0]
  for (int j : {4, 2, 6, 1, 3, 5, 7}) {
    worst = raiseToNearest(worst, a + (j / 8.0) * (b - a), segs, seg, &hint);
    if (worst > limit || worst >= budget) break;
  }
  return worst;
}

// Whether p, a point on edge (u, v) of working triangle t, is tau from the corners opposite that edge in
// t and in the triangle across it (the insertion joins a crossing to both); true when t lacks the edge.
bool State::oppositeCornersClear(uint32_t t, uint32_t u, uint32_t v, const Vec3& p) const {
  for (int k = 0; k < 3; ++k) {
    if (std::minmax(work.tri[t][k], work.tri[t][(k + 1) % 3]) != std::minmax(u, v)) continue;
    const uint32_t o = work.opp[3 * t + uint32_t(k)];
    if (glm::length(work.pos[work.tri[t][(k + 2) % 3]] - p) < tau) return false;
    if (o < engine::kNonManifold && glm::length(work.pos[work.tri[engine::triangleOf(o)][(o % 3 + 2) % 3]] - p) < tau)
      return false;
  }
  return true;
}

bool folds(const std::vector<Vec3>& wide, size_t first, size_t last) {
  for (size_t i = first; i + 2 < last; ++i) {
    const Vec3 u = wide[i + 1] - wide[i], v = wide[i + 2] - wide[i + 1];
    if (glm::dot(u, v) < 0 && glm::length(glm::cross(u, v)) <= 1e-6 * glm::length(u) * glm::length(v)) return true;
  }
  return false;
}

bool tracedStaysNear(const Track& track, const std::vector<uint32_t>& segs, const std::vector<Chord>& around,
                     const std::vector<Chord>& oldChords, const std::vector<Chord>& newChords, double tau, double limit,
                     const Vec3* lone) {
  const uint32_t nT = uint32_t(track.points.size());
  for (uint32_t q : segs)
    for (int i = 0; i <= 4; ++i) {
      const Vec3 x = track.points[q] + (i / 4.0) * (track.points[(q + 1) % nT] - track.points[q]);
      double was = 1e300;
      for (const auto& [a, b] : around) was = std::min(was, pointSegmentDistance(x, a, b));
      double now = was;
      for (const auto& [a, b] : oldChords) was = std::min(was, pointSegmentDistance(x, a, b));
      if (was > tau) continue;  // served by chords farther off
      for (const auto& [a, b] : newChords) now = std::min(now, pointSegmentDistance(x, a, b));
      if (lone) now = std::min(now, glm::length(x - *lone));
      if (now > limit) return false;
    }
  return true;
}

}  // namespace cut::contour
