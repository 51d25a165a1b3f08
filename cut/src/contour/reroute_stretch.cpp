// Our addition: one stretch of the vertex contour re-routed by dynamic programming over each node's
// options (stay, slide along its edge, move onto an end of it; consecutive crossings that move onto the
// same corner merge into it), every chord tau long and within tau of the traced contour.
#include "contour_state.h"

namespace cut::contour {

namespace {

constexpr double kInf = 1e300;
// Crossings of one edge that a chord along that edge may leave out, at most.
constexpr long kMostSkipped = 4;

bool same(const Node& x, const Node& y) {
  return x.kind == NodeKind::Vertex && y.kind == NodeKind::Vertex && x.a == y.a;
}
// Whether x lies on y's edge (or y on x's): a chord between them runs along that edge.
bool onEdgeOf(const Node& x, const Node& y) {
  if (y.kind != NodeKind::Edge) return false;
  if (x.kind == NodeKind::Vertex) return x.a == y.a || x.a == y.b;
  return x.kind == NodeKind::Edge && std::minmax(x.a, x.b) == std::minmax(y.a, y.b);
}
bool onEdge(const Node& x, std::pair<uint32_t, uint32_t> e) {
  if (x.kind == NodeKind::Vertex) return x.a == e.first || x.a == e.second;
  return x.kind == NodeKind::Edge && std::pair(std::min(x.a, x.b), std::max(x.a, x.b)) == e;
}

// One stretch being re-routed: nodes [from, from + count) of the track between left and right, which
// stay. The stretch's nodes as the options are built for them (sn: a vertex may give way to the
// crossings round it), their options, and the dynamic programme over those.
struct StretchRouter {
  State& s;
  Track& track;
  size_t from, count;
  bool expand;
  size_t m = 0;
  uint32_t nT = 0;
  const Node* left = nullptr;
  const Node* right = nullptr;
  std::vector<uint32_t> segs;  // the traced segments round the stretch
  double limit = 0;
  size_t withinHint = 0;
  std::vector<State::Near> others;  // new nodes outside the stretch near it
  std::vector<Node> sn;
  std::vector<uint32_t> sg, own;  // the triangle after each node; the vertex an expanded crossing may take
  std::vector<uint8_t> sgAlong;   // whether the stretch after the node runs along an edge
  uint32_t gapBefore = kNone;
  std::vector<std::vector<Node>> options;
  std::vector<std::vector<double>> cost;
  std::vector<std::vector<int>> back;
  std::vector<std::vector<long>> backNode;  // the node the route comes from (i - 1, or before when skipping)

  StretchRouter(State& state, Track& tr, size_t first, size_t n, bool expanding)
      : s(state), track(tr), from(first), count(n), expand(expanding) {}

  double tracedDistance(const Vec3& x) const { return State::tracedDistanceTo(track, segs, x); }
  bool withinLimit(const Vec3& x) { return State::tracedWithin(track, segs, x, limit, &withinHint); }
  // max(floor, the chord's deviation): below floor (the route's cost so far) and past budget (a route no
  // cheaper than one found) its exact value is not needed.
  double chordDeviation(const Node& a, const Node& b, double floor, double budget) const {
    return State::chordDeviationFrom(track, segs, a.p, b.p, a.seg, limit, floor, budget);
  }
  uint32_t beforeOf(size_t i) const { return i == 0 ? gapBefore : sg[i - 1]; }

  // New nodes outside the stretch near it, with their triangles: an option must keep tau from those
  // that share a triangle with it (the insertion joins points of one triangle only).
  void collectOthers() {
    engine::Aabb box;
    for (size_t i = from; i < from + count; ++i) box.extend(track.nodes[i].p);
    box.lo -= Vec3(6 * s.tau), box.hi += Vec3(6 * s.tau);
    auto inBox = [&](const Vec3& q) {
      return glm::all(glm::lessThanEqual(box.lo, q)) && glm::all(glm::lessThanEqual(q, box.hi));
    };
    for (int t = 0; t < s.nTracks; ++t)
      for (size_t i = 0; i < s.tracks[t].nodes.size(); ++i) {
        if (&s.tracks[t] == &track && i >= from && i < from + count) continue;
        const Node& q = s.tracks[t].nodes[i];
        if (q.kind == NodeKind::Vertex || !inBox(q.p)) continue;
        others.push_back({q.p, s.nodeTriangles(s.tracks[t], i, q)});
      }
  }
  // The crossings of the fan edges round vertex node n between triangles before and after, on the
  // shorter side (at most one, six when expanding), each placed nearest the traced contour; with the
  // fan triangle after each. False where the fan does not allow it.
  bool crossingsRound(const Node& n, uint32_t before, uint32_t after, std::vector<Node>& crossings,
                      std::vector<uint32_t>& side) {
    Work& work = s.work;
    std::vector<uint32_t>& fan = s.fanScratch;
    work.fan(n.a, before, fan);
    const size_t nf = fan.size();
    const size_t k2 = size_t(std::find(fan.begin(), fan.end(), after) - fan.begin());
    if (!(k2 < nf && std::min(k2, nf - k2) <= (expand ? 6u : 1u))) return false;
    side.clear();  // before, ..., after around the vertex
    if (k2 <= nf - k2) {
      side.assign(fan.begin(), fan.begin() + long(k2) + 1);
    } else {
      side.push_back(fan[0]);
      for (size_t j = nf - 1; j >= k2; --j) side.push_back(fan[j]);
    }
    for (size_t j = 0; j + 1 < side.size(); ++j) {
      uint32_t z = kNone;
      for (uint32_t c : work.tri[side[j]])
        if (c != n.a && work.cornerOf(side[j + 1], c) >= 0) z = c;
      if (z == kNone) return false;
      const Vec3 x = work.pos[n.a], y = work.pos[z];
      const double len = glm::length(y - x);
      double sBest = 0.5, dBest = 1e300;
      for (int q = 1; q < 16; ++q) {
        const double d = tracedDistance(x + (q / 16.0) * (y - x));
        if (d < dBest) dBest = d, sBest = q / 16.0;
      }
      if (len > 2 * s.tau) sBest = std::clamp(sBest, s.tau / len, 1 - s.tau / len);
      crossings.push_back({NodeKind::Edge, n.a, z, x + sBest * (y - x), n.seg, kNone});
    }
    return true;
  }
  // The stretch's nodes, each with the triangle of the stretch after it. A vertex the walk took,
  // between two triangles of its fan (not along an edge), gives way to the crossings of the fan's edges
  // between them on the shorter side: each may still move onto the vertex, consecutive ones merging,
  // so the route through the vertex stays among the options.
  void buildStretchNodes() {
    gapBefore = track.gaps[from - 1].triangle;
    std::vector<Node> crossings;
    std::vector<uint32_t> side;
    for (size_t i = 0; i < count; ++i) {
      const Node& n = track.nodes[from + i];
      const uint32_t before = sn.empty() ? gapBefore : sg.back(), after = track.gaps[from + i].triangle;
      crossings.clear();
      if (n.kind == NodeKind::Vertex && before != after && !track.gaps[from + i - 1].alongEdge &&
          !track.gaps[from + i].alongEdge && !s.isBorderVertex(n.a, before) &&
          crossingsRound(n, before, after, crossings, side)) {
        for (size_t j = 0; j < crossings.size(); ++j) {
          sn.push_back(crossings[j]);
          sg.push_back(side[j + 1]);
          sgAlong.push_back(0);
          own.push_back(n.a);
        }
        continue;
      }
      sn.push_back(n);
      sg.push_back(after);
      sgAlong.push_back(track.gaps[from + i].alongEdge);
      own.push_back(kNone);
    }
  }
  // Where a crossing of edge u v (node i) may go: tau from the edge's ends and from the corners around it
  // and the new nodes sharing a triangle with it, within tau of the traced contour. The feasible runs are
  // found every tau/8 and their ends by bisection (the ends matter: a zig-zag over thin corners takes
  // the extremes), and each run gives its ends and the samples inside it.
  void addSlides(size_t i, uint32_t u, uint32_t v, const std::vector<uint32_t>& corners, std::vector<Node>& all) {
    const double tau = s.tau;
    const Node& n = sn[i];
    const Vec3 x = s.work.pos[u], y = s.work.pos[v];
    const double len = glm::length(y - x);
    if (len < 2 * tau) return;
    const Node probe{NodeKind::Edge, u, v, x, n.seg, kNone};
    const std::array<uint32_t, 2> ot = s.trianglesAround(probe, beforeOf(i), sg[i]);
    auto at = [&](double d) { return x + (d / len) * (y - x); };
    auto feasible = [&](double d) {
      const Vec3 q = at(d);
      for (uint32_t c : corners)
        if (glm::length(s.work.pos[c] - q) < tau) return false;
      for (const State::Near& o : others)
        if (glm::length(o.p - q) < tau && s.shareTriangle(probe, ot, o.triangles)) return false;
      return withinLimit(q);
    };
    const int steps = std::max(1, std::min(96, int(std::ceil((len - 2 * tau) / (tau / 8)))));
    const double lo = tau * (1 + 1e-9), hi = len - tau * (1 + 1e-9), h = (hi - lo) / steps;
    auto edgeOf = [&](double in, double out) {  // bisects between a feasible and an infeasible distance
      for (int k = 0; k < 7; ++k) {
        const double mid = 0.5 * (in + out);
        (feasible(mid) ? in : out) = mid;
      }
      return in;
    };
    bool previous = false;
    for (int j = 0; j <= steps; ++j) {
      const double d = lo + j * h;
      const bool ok = feasible(d);
      if (ok && !previous && j > 0) all.push_back({NodeKind::Edge, u, v, at(edgeOf(d, d - h)), n.seg, kNone});
      if (!ok && previous) all.push_back({NodeKind::Edge, u, v, at(edgeOf(d - h, d)), n.seg, kNone});
      if (ok) all.push_back({NodeKind::Edge, u, v, at(d), n.seg, kNone});
      previous = ok;
    }
  }
  // Each node's options: as it is, onto an end of its edge (a vertex not taken elsewhere), slid along
  // its edge; those tau from the corners and nearby new nodes, within tau of the traced contour. False
  // when a node has none.
  bool buildOptions(const std::unordered_set<uint32_t>& usedVertices) {
    const size_t N = sn.size();
    std::vector<uint32_t> corners;
    options.assign(N, {});
    for (size_t i = 0; i < N; ++i) {
      const Node& n = sn[i];
      // A crossing keeps tau from its edge's ends; from the opposite corners as the chords allow
      // (chordEdgesOk). A point inside keeps tau from the corners of its triangle.
      s.cornersAround(n, beforeOf(i), sg[i], corners);
      if (n.kind == NodeKind::Edge) corners = {n.a, n.b};
      std::vector<Node> all{n};
      if (n.kind == NodeKind::Edge) {
        for (uint32_t w : {n.a, n.b})
          if (w == own[i] || (own[i] == kNone && !usedVertices.count(w) && !s.frozenVertices.count(w)))
            all.push_back({NodeKind::Vertex, w, 0, s.work.pos[w], n.seg, kNone});
        addSlides(i, n.a, n.b, corners, all);
      }
      for (const Node& o : all) {
        bool ok = true;
        if (o.kind != NodeKind::Vertex)
          for (uint32_t c : corners) ok = ok && glm::length(s.work.pos[c] - o.p) >= s.tau;
        const std::array<uint32_t, 2> ot = s.trianglesAround(o, beforeOf(i), sg[i]);
        for (const State::Near& q : others)
          ok = ok && !(glm::length(q.p - o.p) < s.tau && s.shareTriangle(o, ot, q.triangles));
        if (ok && withinLimit(o.p)) options[i].push_back(o);
      }
      if (options[i].empty()) return false;
    }
    return true;
  }
  // max(floor, the deviation of the chord x -> y in triangle t), or kInf where it may not be taken: a
  // merge (the same corner) costs nothing; ox, oy are the nodes as sampled.
  double step(const Node& x, const Node& y, const Node& ox, const Node& oy, uint32_t t, double floor,
              double budget) const {
    if (same(x, y)) return floor;
    if (glm::length(y.p - x.p) < s.tau && !s.inputEdge(x, y)) return kInf;
    if (!s.chordEdgesOk(x, y, t)) return kInf;
    // Along an edge the contour keeps its direction (else it would fold back over itself).
    if ((onEdgeOf(x, y) || onEdgeOf(y, x)) && glm::dot(y.p - x.p, oy.p - ox.p) <= 0) return kInf;
    const double d = chordDeviation(x, y, floor, budget);
    return d <= limit ? d : kInf;
  }
  // Skipping nodes: crossings of one edge E (where the contour runs along it, weaving over it) may be
  // left out when the route before and after them lies on E too: the chord between runs along E. A new
  // point on E is joined to the corners opposite E on both sides, which must be tau from it.
  double alongStep(const Node& x, const Node& y, const Node& ox, const Node& oy, std::pair<uint32_t, uint32_t> e,
                   uint32_t t, double floor, double budget) const {
    if (same(x, y) || !onEdge(x, e) || !onEdge(y, e)) return kInf;
    if (glm::length(y.p - x.p) < s.tau && !s.inputEdge(x, y)) return kInf;
    if (glm::dot(y.p - x.p, oy.p - ox.p) <= 0) return kInf;
    for (const Node* n : {&x, &y})
      if (n->kind == NodeKind::Edge && !s.oppositeCornersClear(t, e.first, e.second, n->p)) return kInf;
    const double d = chordDeviation(x, y, floor, budget);
    return d <= limit ? d : kInf;
  }
  // The edge shared by nodes (j, i) exclusive, all crossings of it; none when they are not.
  std::optional<std::pair<uint32_t, uint32_t>> skippedEdge(long j, long i) const {
    if (i - j < 2 || i - j - 1 > kMostSkipped) return std::nullopt;
    if (sn[size_t(j + 1)].kind != NodeKind::Edge) return std::nullopt;
    const Node& first = sn[size_t(j + 1)];
    const std::pair<uint32_t, uint32_t> e{std::min(first.a, first.b), std::max(first.a, first.b)};
    for (long k = j + 1; k < i; ++k)
      if (!onEdge(sn[size_t(k)], e) || sn[size_t(k)].kind != NodeKind::Edge) return std::nullopt;
    return e;
  }
  // Routes to y (an option of node i, or right when i is N; oy its node as sampled) that skip crossings
  // of one edge just before it: the cheapest lowers best, with the option and the node it comes from
  // (-1 and -1: from left).
  void relaxSkips(long i, const Node& y, const Node& oy, double& best, int& fromOption, long& fromNode) const {
    for (long j = i - 2; j >= -1; --j) {
      const auto e = skippedEdge(j, i);
      if (!e) break;  // more skipped nodes cannot all be on one edge either
      if (!onEdge(y, *e)) continue;
      if (j < 0) {
        const double c = alongStep(*left, y, *left, oy, *e, gapBefore, 0.0, best);
        if (c < best) best = c, fromOption = -1, fromNode = -1;
        continue;
      }
      for (size_t a = 0; a < options[size_t(j)].size(); ++a) {
        const double bound = cost[size_t(j)][a];
        if (bound >= best) continue;
        const double c = alongStep(options[size_t(j)][a], y, sn[size_t(j)], oy, *e, sg[size_t(j)], bound, best);
        if (c < best) best = c, fromOption = int(a), fromNode = j;
      }
    }
  }
  // The dynamic programme: cost[i][b], the least deviation of a route from left to option b of node i.
  void programme() {
    const size_t N = sn.size();
    cost.assign(N, {});
    back.assign(N, {});
    backNode.assign(N, {});
    std::vector<size_t> order;  // options of node i - 1 by their cost
    for (size_t i = 0; i < N; ++i) {
      cost[i].assign(options[i].size(), kInf);
      back[i].assign(options[i].size(), -1);
      backNode[i].assign(options[i].size(), long(i) - 1);
      if (i > 0) {
        order.resize(options[i - 1].size());
        std::iota(order.begin(), order.end(), size_t(0));
        std::sort(order.begin(), order.end(), [&](size_t x, size_t y) { return cost[i - 1][x] < cost[i - 1][y]; });
      }
      for (size_t b = 0; b < options[i].size(); ++b) {
        const Node& y = options[i][b];
        if (i == 0) {
          if (!same(*left, y)) cost[i][b] = step(*left, y, *left, sn[0], gapBefore, 0.0, kInf);
        } else {
          for (size_t a : order) {  // the cheapest routes first: the rest cannot do better once bound >= best
            const double bound = cost[i - 1][a];
            if (bound >= kInf || bound >= cost[i][b]) break;
            const double c = step(options[i - 1][a], y, sn[i - 1], sn[i], sg[i - 1], bound, cost[i][b]);
            if (c < cost[i][b]) cost[i][b] = c, back[i][b] = int(a);
          }
        }
        relaxSkips(long(i), y, sn[i], cost[i][b], back[i][b], backNode[i][b]);
      }
    }
  }
  // The route of least deviation, node by node (skipped nodes left out) with whether the chord after
  // each skips nodes, and whether the chord from left does; false when there is none.
  bool bestRoute(std::vector<std::pair<size_t, Node>>& route, std::vector<uint8_t>& alongAfter, bool& leftAlong) const {
    const size_t N = sn.size();
    int at = -1;
    long atNode = long(N) - 1;
    double bestCost = kInf;
    for (size_t b = 0; b < options[N - 1].size(); ++b) {
      double c = cost[N - 1][b];
      if (c >= kInf) continue;
      if (same(options[N - 1][b], *right)) continue;
      c = step(options[N - 1][b], *right, sn[N - 1], *right, sg[N - 1], c, bestCost);
      if (c < bestCost) bestCost = c, at = int(b);
    }
    relaxSkips(long(N), *right, *right, bestCost, at, atNode);  // skipping the last nodes
    if (bestCost >= kInf) return false;
    long i = atNode;
    long next = long(N);  // the node after i in the route (N: right)
    while (i >= 0) {
      route.push_back({size_t(i), options[size_t(i)][size_t(at)]});
      alongAfter.push_back(next - i > 1);
      const int a = back[size_t(i)][size_t(at)];
      const long j = backNode[size_t(i)][size_t(at)];
      next = i;
      i = j;
      at = a;
    }
    leftAlong = next > 0;
    std::reverse(route.begin(), route.end());
    std::reverse(alongAfter.begin(), alongAfter.end());
    return true;
  }
  // Whether the new stretch (chain: left, its nodes, right) keeps the traced contour within tau of the
  // vertex contour: sampled traced points served by the old chords must be served by the new ones.
  bool keepsTracedWithin(const std::vector<Vec3>& chain) const {
    const bool closed = track.closed;
    std::vector<std::pair<Vec3, Vec3>> oldChords, newChords;
    for (size_t i = from - 1; i + 1 <= std::min(from + count, m - 1); ++i)
      oldChords.push_back({track.nodes[i].p, track.nodes[i + 1].p});
    for (size_t i = 0; i + 1 < chain.size(); ++i) newChords.push_back({chain[i], chain[i + 1]});
    std::vector<std::pair<Vec3, Vec3>> around;  // chords beyond the stretch, four each way
    for (long d = 1; d <= 4; ++d) {
      const long lo = long(from) - 1 - d, hi = long(from + count) + d;
      if (lo >= 0 || closed)
        around.push_back({track.nodes[size_t((lo % long(m) + long(m)) % long(m))].p,
                          track.nodes[size_t(((lo + 1) % long(m) + long(m)) % long(m))].p});
      if (hi < long(m) || closed)
        around.push_back({track.nodes[size_t((hi - 1) % long(m))].p, track.nodes[size_t(hi % long(m))].p});
    }
    return tracedStaysNear(track, segs, around, oldChords, newChords, s.tau, limit, nullptr);
  }
  // Checks over the whole new stretch: no fold, no vertex twice, the traced contour within tau.
  bool valid(const std::vector<Node>& nodes) const {
    const bool closed = track.closed;
    std::vector<Vec3> chain{left->p};
    for (const Node& n : nodes) chain.push_back(n.p);
    chain.push_back(right->p);
    {  // no fold: the contour never turns straight back (along an edge it would run over itself)
      std::vector<Vec3> wide = chain;
      wide.insert(wide.begin(), track.nodes[(from + m - 2) % m].p);
      wide.push_back(track.nodes[(from + count + 1) % m].p);
      const size_t first = !closed && from < 2 ? 1 : 0,
                   last = !closed && from + count + 1 >= m ? wide.size() - 1 : wide.size();
      if (folds(wide, first, last)) return false;
    }
    for (size_t i = 0; i < nodes.size(); ++i) {
      if (nodes[i].kind == NodeKind::Vertex) {
        for (size_t j = i + 1; j < nodes.size(); ++j)
          if (same(nodes[i], nodes[j])) return false;
        if (same(*left, nodes[i]) || same(*right, nodes[i])) return false;
      }
    }
    return keepsTracedWithin(chain);
  }
  // Puts the new stretch in place of the old one; false when nothing changes.
  bool apply(std::vector<Node>& nodes, const std::vector<Gap>& gaps, const std::vector<uint8_t>& skipAlong,
             bool leftAlong) {
    // The nearest traced segment of each node, in order along the contour (for the deviation measure).
    size_t lo = 0;
    for (Node& n : nodes) {
      size_t best = lo;
      double d = 1e300;
      for (size_t i = lo; i < segs.size(); ++i) {
        const double e = pointSegmentDistance(n.p, track.points[segs[i]], track.points[(segs[i] + 1) % nT]);
        if (e < d) d = e, best = i;
      }
      n.seg = segs[best];
      lo = best;
    }
    bool changed = nodes.size() != count;
    for (size_t i = 0; i < nodes.size() && !changed; ++i) changed = nodes[i].p != track.nodes[from + i].p;
    if (!changed) return false;
    track.nodes.erase(track.nodes.begin() + long(from), track.nodes.begin() + long(from + count));
    track.nodes.insert(track.nodes.begin() + long(from), nodes.begin(), nodes.end());
    track.gaps.erase(track.gaps.begin() + long(from), track.gaps.begin() + long(from + count));
    track.gaps.insert(track.gaps.begin() + long(from), gaps.begin(), gaps.end());
    // A crossing (maybe where a vertex was) never has a stretch along an edge next to it, unless the
    // stretch skips crossings of that edge.
    for (size_t j = 0; j < nodes.size(); ++j)
      if (nodes[j].kind == NodeKind::Edge) {
        track.gaps[from + j - 1].alongEdge = false;
        track.gaps[from + j].alongEdge = false;
      }
    if (leftAlong) track.gaps[from - 1].alongEdge = true;
    for (size_t j = 0; j < nodes.size(); ++j)
      if (skipAlong[j]) track.gaps[from + j].alongEdge = true;
    return true;
  }
  bool run(const std::unordered_set<uint32_t>& usedVertices) {
    m = track.nodes.size();
    const bool closed = track.closed;
    nT = uint32_t(track.points.size());
    if (count == 0 || count + 2 > m) return false;
    if (!closed && (from == 0 || from + count >= m)) return false;  // an open contour's ends stay on the border
    if (closed && (from == 0 || from + count + 1 > m)) {  // no wrap: rotate the start (gaps follow their nodes)
      const size_t r = (from + m - 1) % m;
      std::rotate(track.nodes.begin(), track.nodes.begin() + long(r), track.nodes.end());
      std::rotate(track.gaps.begin(), track.gaps.begin() + long(r), track.gaps.end());
      from = 1;
    }
    if (!s.frozenTriangles.empty())
      for (size_t i = from > 0 ? from - 1 : 0; i <= std::min(from + count, track.gaps.size() - 1); ++i)
        if (s.frozenTriangles.count(track.gaps[i].triangle)) return false;
    left = from > 0 ? &track.nodes[from - 1] : nullptr;
    right = from + count < m ? &track.nodes[from + count] : nullptr;
    segs = State::tracedSegmentsAround(track, long((left ? *left : track.nodes[from]).seg),
                                       long((right ? *right : track.nodes[from + count - 1]).seg));
    limit = s.tau * (1 - 1e-6);
    collectOthers();
    buildStretchNodes();
    if (!buildOptions(usedVertices)) return false;
    programme();
    std::vector<std::pair<size_t, Node>> route;
    std::vector<uint8_t> alongAfter;  // per route node: the chord after it skips nodes
    bool leftAlong = false;
    if (!bestRoute(route, alongAfter, leftAlong)) return false;
    // The new stretch: merged corners once; a node's gap is the stretch after it (after a merge, the one
    // after the last merged node).
    std::vector<Node> nodes;
    std::vector<Gap> gaps;
    std::vector<uint8_t> skipAlong;
    for (size_t r = 0; r < route.size(); ++r) {
      const size_t i = route[r].first;
      const Node& n = route[r].second;
      const Gap g{sg[i], alongAfter[r] != 0 || sgAlong[i] != 0};
      if (!nodes.empty() && same(nodes.back(), n)) {
        gaps.back() = g;
        skipAlong.back() = alongAfter[r];
        continue;
      }
      nodes.push_back(n);
      gaps.push_back(g);
      skipAlong.push_back(alongAfter[r]);
    }
    if (!valid(nodes)) return false;
    return apply(nodes, gaps, skipAlong, leftAlong);
  }
};

}  // namespace

// Re-routes nodes [from, from + count) of the track (the others stay) by dynamic programming over
// their options (stay, slide along the edge, move onto an end of it; consecutive crossings that move
// onto the same corner merge into it): each chord tau long at least and within tau of the traced
// contour, each new vertex tau from the corners and nodes around it; the route of least deviation.
bool State::rerouteStretch(Track& track, size_t from, size_t count, const std::unordered_set<uint32_t>& usedVertices,
                           bool expand) {
  StretchRouter router(*this, track, from, count, expand);
  if (!router.run(usedVertices)) return false;
  ++rerouted;
  return true;
}

}  // namespace cut::contour
