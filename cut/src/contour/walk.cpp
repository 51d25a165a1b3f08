// Intersection points (paper, section 3.3.3): the walk over the surface from one traced point to the
// next, through the points where it crosses edges (an existing vertex within tau taken instead).
#include "contour_state.h"

namespace cut::contour {

// A crossing that does not take an end of its edge keeps tau/2 from it (1e-3 of the edge at least):
// a new edge that short would be a sliver; the crossing moves by less than tau/2 along the edge.
double State::clampOnEdge(uint32_t x, uint32_t y, double s) const {
  const double len = glm::length(work.pos[y] - work.pos[x]);
  const double margin = std::clamp(0.5 * tau / std::max(len, 1e-300), 1e-3, 0.5);
  return std::clamp(s, margin, 1 - margin);
}

namespace {

// One walk in progress from traced point i to the next (s0 -> s1, ending in triangle goal): inside
// triangle t at p (entered over edge `excluded`), or at vertex atVertex; what it has passed.
struct Walker {
  State& state;
  const Track& track;
  uint32_t i;
  Vec3 s0, s1;
  uint32_t goal;
  SegmentWalk out;
  Vec3 p;
  uint32_t t, atVertex = kNone;
  int excluded = -1;
  std::vector<uint32_t> visited;  // vertices this walk passed: never snapped to twice
  std::vector<uint32_t> crossed;  // triangles crossed since the last vertex

  Walker(State& st, const Track& tr, uint32_t from)
      : state(st),
        track(tr),
        i(from),
        s0(tr.points[from]),
        s1(tr.points[(from + 1) % uint32_t(tr.points.size())]),
        goal(tr.triangle[(from + 1) % uint32_t(tr.points.size())]),
        p(s0),
        t(tr.triangle[from]) {}

  // The vertex among candidates that a crossing at e snaps to (within tau of e and of the traced
  // segment, not passed by this walk nor by a walk far from it along the contour), or kNone.
  uint32_t snap(const Vec3& e, std::initializer_list<uint32_t> candidates) const {
    const Work& work = state.work;
    uint32_t best = kNone;
    double bestDistance = state.tau;
    for (uint32_t w : candidates) {
      if (std::find(visited.begin(), visited.end(), w) != visited.end()) continue;
      if (auto it = track.vertexWalks.find(w); it != track.vertexWalks.end()) {
        bool far = false;  // passed by a walk that is not a neighbour of this one: it would touch itself
        const uint32_t n = uint32_t(track.points.size());
        for (uint32_t other : it->second) {
          const uint32_t d = other > i ? other - i : i - other;
          far |= std::min(d, n - d) > kNearWalks;
        }
        if (far) continue;
      }
      const double d = glm::length(work.pos[w] - e);
      if (d < bestDistance && pointSegmentDistance(work.pos[w], s0, s1) < state.tau) bestDistance = d, best = w;
    }
    return best;
  }
  Node vertexNode(uint32_t w) const { return {NodeKind::Vertex, w, 0, state.work.pos[w], i, kNone}; }
  void takeVertex(uint32_t w) {
    out.crossings.push_back(vertexNode(w));
    atVertex = w;
    visited.push_back(w);
  }
  // The point of edge x y where the walk crosses it (closest to the traced segment, kept off its ends).
  Vec3 crossingOf(uint32_t x, uint32_t y, const Vec3& a, const Vec3& b) const {
    const Work& work = state.work;
    const double s = state.clampOnEdge(x, y, closestOnSegmentToSegment(work.pos[x], work.pos[y], a, b));
    return work.pos[x] + s * (work.pos[y] - work.pos[x]);
  }
  // Circling round a vertex (the segment passes right over it): go through the corner of t nearest it.
  void throughNearestCorner() {
    const Work& work = state.work;
    uint32_t w = kNone;
    double nearest = 1e300;
    for (int k = 0; k < 3; ++k) {
      const uint32_t c = work.tri[t][k];
      const double d = pointSegmentDistance(work.pos[c], s0, s1);
      if (d < nearest && std::find(visited.begin(), visited.end(), c) == visited.end()) nearest = d, w = c;
    }
    if (w == kNone) {
      throw CutError("the contour cannot be followed over the surface near " + at(p));
    }
    out.gaps.push_back({t, false});
    takeVertex(w);
    crossed.clear();
  }
  // s1 lies in t (projected) but was located in the goal triangle next to it: on their shared edge or
  // vertex, where the contour passes from one to the other. True when the walk ends so.
  bool endOnSharedEdgeOrVertex() {
    const Work& work = state.work;
    int shared = -1;
    for (int k = 0; k < 3 && shared < 0; ++k) {
      const uint32_t o = work.opp[3 * t + uint32_t(k)];
      if (o < engine::kNonManifold && engine::triangleOf(o) == goal) shared = k;
    }
    if (shared >= 0) {
      const uint32_t x = work.tri[t][shared], y = work.tri[t][(shared + 1) % 3];
      const Vec3 e = crossingOf(x, y, s1, s1);
      out.gaps.push_back({t, false});
      const uint32_t w = snap(e, {x, y});
      if (w != kNone) {
        out.crossings.push_back(vertexNode(w));
      } else {
        out.crossings.push_back({NodeKind::Edge, x, y, e, i, kNone});
      }
      out.gaps.push_back({goal, false});
      return true;
    }
    for (int k = 0; k < 3; ++k) {
      const uint32_t w = work.tri[t][k];
      if (work.cornerOf(goal, w) < 0 || glm::length(work.pos[w] - s1) >= state.tau) continue;
      out.gaps.push_back({t, false});
      out.crossings.push_back(vertexNode(w));
      out.gaps.push_back({goal, false});
      return true;
    }
    return false;
  }
  // One step from inside triangle t: out over the edge the direction to s1 leaves by (its crossing, or
  // the vertex it snaps to). True when the walk has reached the goal.
  bool stepFromTriangle() {
    const Work& work = state.work;
    if (t == goal) {
      out.gaps.push_back({t, false});
      return true;
    }
    if (std::find(crossed.begin(), crossed.end(), t) != crossed.end()) {
      throughNearestCorner();
      return false;
    }
    crossed.push_back(t);
    // Leave t: clip the ray from p towards q (in t's plane) against t's edges.
    const Vec3 n = work.normal(t);
    Vec3 d = s1 - p;
    d -= glm::dot(d, n) * n;
    int exitEdge = -1;
    double exitS = 1e300;
    for (int k = 0; k < 3; ++k) {
      if (k == excluded) continue;
      const Vec3 x = work.corner(t, k), y = work.corner(t, (k + 1) % 3);
      const Vec3 inward = glm::cross(n, y - x);
      const double speed = glm::dot(d, inward);
      if (!(speed < 0)) continue;
      const double s = std::max(glm::dot(p - x, inward), 0.0) / -speed;
      if (s < exitS) exitS = s, exitEdge = k;
    }
    if ((exitEdge < 0 || exitS >= 1.0 - 1e-9) && endOnSharedEdgeOrVertex()) return true;
    if (exitEdge < 0) {  // q lies straight above p: leave through the edge nearest to q
      double nearest = 1e300;
      for (int k = 0; k < 3; ++k) {
        if (k == excluded) continue;
        const double dist = pointSegmentDistance(s1, work.corner(t, k), work.corner(t, (k + 1) % 3));
        if (dist < nearest) nearest = dist, exitEdge = k;
      }
    }
    const uint32_t x = work.tri[t][exitEdge], y = work.tri[t][(exitEdge + 1) % 3], c = work.tri[t][(exitEdge + 2) % 3];
    const Vec3 e = crossingOf(x, y, s0, s1);
    out.gaps.push_back({t, false});
    const uint32_t w = snap(e, {x, y, c});
    if (w != kNone) {
      takeVertex(w);
      return false;  // t holds w
    }
    crossOver(3 * t + uint32_t(exitEdge), x, y, e);
    return false;
  }
  // Crosses half-edge h (x -> y) at e into the triangle beyond.
  void crossOver(uint32_t h, uint32_t x, uint32_t y, const Vec3& e) {
    const uint32_t o = state.work.opp[h];
    if (o >= engine::kNonManifold) throw CutError("the contour leaves the mesh over its border near " + at(e));
    out.crossings.push_back({NodeKind::Edge, x, y, e, i, kNone});
    t = engine::triangleOf(o);
    excluded = int(o % 3);
    p = e;
    atVertex = kNone;
  }
  // One step from vertex atVertex: through the fan triangle whose wedge holds the direction to s1, over
  // its far edge (or onto the vertex that crossing snaps to). True when the fan holds the goal.
  bool stepFromVertex() {
    Work& work = state.work;
    std::vector<uint32_t>& fan = state.fanScratch;
    const uint32_t v = atVertex;
    work.fan(v, t, fan);
    if (std::find(fan.begin(), fan.end(), goal) != fan.end()) {
      out.gaps.push_back({goal, false});
      return true;
    }
    // The fan triangle whose wedge at v holds the direction to q; else the one whose far edge is nearest.
    uint32_t best = kNone;
    double bestScore = 1e300;
    bool bestInWedge = false;
    for (uint32_t g : fan) {
      const int k = work.cornerOf(g, v);
      const Vec3 x = work.corner(g, (k + 1) % 3), y = work.corner(g, (k + 2) % 3), n = work.normal(g);
      Vec3 qp = s1 - work.pos[v];
      qp -= glm::dot(qp, n) * n;
      const bool inWedge =
          glm::dot(glm::cross(x - work.pos[v], qp), n) >= 0 && glm::dot(glm::cross(qp, y - work.pos[v]), n) >= 0;
      const double sx = closestOnSegmentToSegment(x, y, work.pos[v], s1);
      const double score = pointSegmentDistance(x + sx * (y - x), work.pos[v], s1);
      if ((inWedge && !bestInWedge) || (inWedge == bestInWedge && score < bestScore))
        best = g, bestScore = score, bestInWedge = inWedge;
    }
    if (best == kNone)
      throw CutError("the contour cannot be followed over the surface (no fan) near " + at(work.pos[v]));
    const uint32_t g = best;
    const int k = work.cornerOf(g, v);
    const uint32_t x = work.tri[g][(k + 1) % 3], y = work.tri[g][(k + 2) % 3];
    const Vec3 e = crossingOf(x, y, s0, s1);
    const uint32_t w = snap(e, {x, y});
    if (w != kNone) {
      out.gaps.push_back({g, true});
      takeVertex(w);
      t = g;
      return false;
    }
    out.gaps.push_back({g, false});
    crossOver(3 * g + uint32_t((k + 1) % 3), x, y, e);
    return false;
  }
};

}  // namespace

SegmentWalk State::walk(const Track& track, uint32_t i) {
  Walker walker(*this, track, i);
  for (int step = 0; step < 20000; ++step)
    if (walker.atVertex == kNone ? walker.stepFromTriangle() : walker.stepFromVertex()) return std::move(walker.out);
  throw CutError("the contour cannot be followed over the surface near " + at(walker.s0));
}

void State::storeWalk(Track& track, uint32_t i, SegmentWalk w) {
  for (const Gap& g : w.gaps) track.touched[g.triangle].push_back(i);
  if (i < track.walks.size())
    for (const Node& n : track.walks[i].crossings)
      if (n.kind == NodeKind::Vertex) {
        auto& v = track.vertexWalks[n.a];
        v.erase(std::remove(v.begin(), v.end(), i), v.end());
      }
  for (const Node& n : w.crossings)
    if (n.kind == NodeKind::Vertex) track.vertexWalks[n.a].push_back(i);
  if (track.walks.size() <= i) track.walks.resize(i + 1);
  track.walks[i] = std::move(w);
}

void State::rewalkDirty(Track& track) {
  while (!track.dirty.empty()) {
    const uint32_t i = *track.dirty.begin();
    track.dirty.erase(track.dirty.begin());
    if (i >= track.walks.size()) continue;
    ++report.diagnostics.rewalks;
    try {
      storeWalk(track, i, walk(track, i));
    } catch (...) {
      track.dirty.insert(i);
      throw;
    }
  }
}

}  // namespace cut::contour
