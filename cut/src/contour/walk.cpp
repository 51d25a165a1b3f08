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

// === Intersection points (3.3.3): walk over the surface from point i to the next one.
SegmentWalk State::walk(const Track& track, uint32_t i) {
  const uint32_t j = (i + 1) % uint32_t(track.points.size());
  const Vec3 s0 = track.points[i], s1 = track.points[j];
  const uint32_t goal = track.triangle[j];
  SegmentWalk out;
  Vec3 p = s0;
  uint32_t t = track.triangle[i], atVertex = kNone;
  int excluded = -1;
  std::vector<uint32_t> visited;  // vertices this walk passed: never snapped to twice
  std::vector<uint32_t> crossed;  // triangles crossed since the last vertex
  auto snap = [&](const Vec3& e, std::initializer_list<uint32_t> candidates) {
    uint32_t best = kNone;
    double bestDistance = tau;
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
      if (d < bestDistance && pointSegmentDistance(work.pos[w], s0, s1) < tau) bestDistance = d, best = w;
    }
    return best;
  };
  for (int step = 0; step < 20000; ++step) {
    if (atVertex == kNone) {
      if (t == goal) {
        out.gaps.push_back({t, false});
        return out;
      }
      if (std::find(crossed.begin(), crossed.end(), t) != crossed.end()) {
        // Circling round a vertex (the segment passes right over it): go through that vertex.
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
        out.crossings.push_back({NodeKind::Vertex, w, 0, work.pos[w], i, kNone});
        atVertex = w;
        visited.push_back(w);
        crossed.clear();
        continue;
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
      if (exitEdge < 0 || exitS >= 1.0 - 1e-9) {
        // q lies in t (projected), but was located in the goal triangle next to it: it is on their
        // shared edge or vertex, where the contour passes from one to the other.
        int shared = -1;
        for (int k = 0; k < 3 && shared < 0; ++k) {
          const uint32_t o = work.opp[3 * t + uint32_t(k)];
          if (o < engine::kNonManifold && engine::triangleOf(o) == goal) shared = k;
        }
        if (shared >= 0) {
          const uint32_t x = work.tri[t][shared], y = work.tri[t][(shared + 1) % 3];
          const double s = clampOnEdge(x, y, closestOnSegmentToSegment(work.pos[x], work.pos[y], s1, s1));
          const Vec3 e = work.pos[x] + s * (work.pos[y] - work.pos[x]);
          out.gaps.push_back({t, false});
          const uint32_t w = snap(e, {x, y});
          if (w != kNone) {
            out.crossings.push_back({NodeKind::Vertex, w, 0, work.pos[w], i, kNone});
          } else {
            out.crossings.push_back({NodeKind::Edge, x, y, e, i, kNone});
          }
          out.gaps.push_back({goal, false});
          return out;
        }
        for (int k = 0; k < 3; ++k) {
          const uint32_t w = work.tri[t][k];
          if (work.cornerOf(goal, w) < 0 || glm::length(work.pos[w] - s1) >= tau) continue;
          out.gaps.push_back({t, false});
          out.crossings.push_back({NodeKind::Vertex, w, 0, work.pos[w], i, kNone});
          out.gaps.push_back({goal, false});
          return out;
        }
      }
      if (exitEdge < 0) {  // q lies straight above p: leave through the edge nearest to q
        double nearest = 1e300;
        for (int k = 0; k < 3; ++k) {
          if (k == excluded) continue;
          const double dist = pointSegmentDistance(s1, work.corner(t, k), work.corner(t, (k + 1) % 3));
          if (dist < nearest) nearest = dist, exitEdge = k;
        }
      }
      const uint32_t x = work.tri[t][exitEdge], y = work.tri[t][(exitEdge + 1) % 3],
                     c = work.tri[t][(exitEdge + 2) % 3];
      const double s = clampOnEdge(x, y, closestOnSegmentToSegment(work.pos[x], work.pos[y], s0, s1));
      const Vec3 e = work.pos[x] + s * (work.pos[y] - work.pos[x]);
      out.gaps.push_back({t, false});
      const uint32_t w = snap(e, {x, y, c});
      if (w != kNone) {
        out.crossings.push_back({NodeKind::Vertex, w, 0, work.pos[w], i, kNone});
        atVertex = w;
        visited.push_back(w);
        continue;  // t holds w
      }
      const uint32_t o = work.opp[3 * t + uint32_t(exitEdge)];
      if (o >= engine::kNonManifold) throw CutError("the contour leaves the mesh over its border near " + at(e));
      out.crossings.push_back({NodeKind::Edge, x, y, e, i, kNone});
      t = engine::triangleOf(o);
      excluded = int(o % 3);
      p = e;
    } else {
      const uint32_t v = atVertex;
      work.fan(v, t, fanScratch);
      if (std::find(fanScratch.begin(), fanScratch.end(), goal) != fanScratch.end()) {
        out.gaps.push_back({goal, false});
        return out;
      }
      // The fan triangle whose wedge at v holds the direction to q; else the one whose far edge is nearest.
      uint32_t best = kNone;
      double bestScore = 1e300;
      bool bestInWedge = false;
      for (uint32_t g : fanScratch) {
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
      const double s = clampOnEdge(x, y, closestOnSegmentToSegment(work.pos[x], work.pos[y], s0, s1));
      const Vec3 e = work.pos[x] + s * (work.pos[y] - work.pos[x]);
      const uint32_t w = snap(e, {x, y});
      if (w != kNone) {
        out.gaps.push_back({g, true});
        out.crossings.push_back({NodeKind::Vertex, w, 0, work.pos[w], i, kNone});
        atVertex = w;
        visited.push_back(w);
        t = g;
        continue;
      }
      out.gaps.push_back({g, false});
      const uint32_t o = work.opp[3 * g + uint32_t((k + 1) % 3)];
      if (o >= engine::kNonManifold) throw CutError("the contour leaves the mesh over its border near " + at(e));
      out.crossings.push_back({NodeKind::Edge, x, y, e, i, kNone});
      t = engine::triangleOf(o);
      excluded = int(o % 3);
      p = e;
      atVertex = kNone;
    }
  }
  throw CutError("the contour cannot be followed over the surface near " + at(s0));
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
    ++report.rewalks;
    try {
      storeWalk(track, i, walk(track, i));
    } catch (...) {
      track.dirty.insert(i);
      throw;
    }
  }
}

}  // namespace cut::contour
