// Refinement (paper, section 3.3.2): the triangle holding a traced point is split at the midpoint of
// the edge giving the shortest median until its area is at most delta = 5 tau^2.
#include "contour_state.h"

namespace cut::contour {

// === Refinement (3.3.2): split edge i of t at its midpoint, and the triangle across it.
void State::split(uint32_t t, int i) {
  const Tri T = work.tri[t];
  const uint32_t a = T[i], b = T[(i + 1) % 3], c = T[(i + 2) % 3];
  const uint32_t hab = 3 * t + uint32_t(i);
  const uint32_t oBc = work.opp[3 * t + uint32_t((i + 1) % 3)], oCa = work.opp[3 * t + uint32_t((i + 2) % 3)];
  const uint32_t ho = work.opp[hab];
  const uint32_t m = uint32_t(work.pos.size());
  work.pos.push_back(0.5 * (work.pos[a] + work.pos[b]));
  const uint32_t from = work.origin(t);
  work.touch(t);
  work.tri[t] = {a, m, c};
  const uint32_t t2 = work.addTriangle({m, b, c}, from);
  work.link(3 * t + 1, 3 * t2 + 2);  // m->c with c->m
  work.link(3 * t + 2, oCa);
  work.link(3 * t2 + 1, oBc);
  uint32_t u = kNone, u2 = kNone;
  if (ho < engine::kNonManifold) {
    u = engine::triangleOf(ho);
    const int j = int(ho % 3);
    const Tri U = work.tri[u];
    const uint32_t d = U[(j + 2) % 3];  // U[j] = b, U[j+1] = a
    const uint32_t oAd = work.opp[3 * u + uint32_t((j + 1) % 3)], oDb = work.opp[3 * u + uint32_t((j + 2) % 3)];
    const uint32_t fromU = work.origin(u);
    work.touch(u);
    work.tri[u] = {b, m, d};
    u2 = work.addTriangle({m, a, d}, fromU);
    work.link(3 * u + 1, 3 * u2 + 2);  // m->d with d->m
    work.link(3 * u + 2, oDb);
    work.link(3 * u2 + 1, oAd);
    work.link(3 * t + 0, 3 * u2 + 0);  // a->m with m->a
    work.link(3 * t2 + 0, 3 * u + 0);  // m->b with b->m
  } else {
    work.opp[3 * t + 0] = engine::kBorder;
    work.opp[3 * t2 + 0] = engine::kBorder;
  }
  ++report.refinementSplits;
  for (int k = 0; k < nTracks; ++k) {
    Track& track = tracks[k];
    for (auto [old, added] : {std::pair{t, t2}, std::pair{u, u2}}) {
      if (old == kNone) continue;
      if (auto it = track.touched.find(old); it != track.touched.end()) {
        track.dirty.insert(it->second.begin(), it->second.end());
        track.touched.erase(it);
      }
      auto it = track.pointsIn.find(old);
      if (it == track.pointsIn.end()) continue;
      std::vector<uint32_t> points = std::move(it->second);
      track.pointsIn.erase(it);
      for (uint32_t pi : points) {
        const auto b0 = work.barycentric(old, track.points[pi]), b1 = work.barycentric(added, track.points[pi]);
        const uint32_t in = std::min({b1[0], b1[1], b1[2]}) > std::min({b0[0], b0[1], b0[2]}) ? added : old;
        track.triangle[pi] = in;
        track.pointsIn[in].push_back(pi);
      }
    }
  }
}

// Splits the triangle holding point pi until its area is at most delta.
void State::refine(Track& track, uint32_t pi) {
  for (int guard = 0; guard < 64; ++guard) {
    const uint32_t t = track.triangle[pi];
    if (work.area(t) <= delta) return;
    int best = -1;
    double shortest = 1e300;
    for (int i = 0; i < 3; ++i) {
      const Vec3 mid = 0.5 * (work.corner(t, i) + work.corner(t, (i + 1) % 3));
      const double l = glm::length(work.corner(t, (i + 2) % 3) - mid);
      // No split that makes an edge shorter than tau: the halves, the median, the neighbour's median.
      if (glm::length(work.corner(t, i) - mid) < tau || l < tau) continue;
      const uint32_t o = work.opp[3 * t + uint32_t(i)];
      if (o < engine::kNonManifold &&
          glm::length(work.pos[work.tri[engine::triangleOf(o)][(o % 3 + 2) % 3]] - mid) < tau)
        continue;
      if (l < shortest) shortest = l, best = i;
    }
    if (best < 0) return;
    split(t, best);
  }
}

}  // namespace cut::contour
