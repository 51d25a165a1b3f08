// Our addition: refinement vertices beside a short stretch moved within their input triangle (or
// along their input edge), so that the contour passes them at tau; the surface stays.
#include "contour_state.h"

namespace cut::contour {

// The directions vertex v (a refinement vertex, f one of its triangles) may move in: the plane of its
// input triangle (one direction returned: the plane's normal, plane = true), or the line of the input
// edge it lies on. False when it may not move (on the border, or where three input triangles meet).
bool State::moveFreedom(uint32_t v, uint32_t f, Vec3& axis, bool& plane) {
  if (v < work.nV0 || isBorderVertex(v, f)) return false;
  std::vector<uint32_t> fs;
  work.fan(v, f, fs);
  if (fs.size() < 3) return false;
  std::vector<uint32_t> line;  // the neighbours across which the input triangle changes
  for (size_t i = 0; i < fs.size(); ++i) {
    const uint32_t g = fs[i], h = fs[(i + 1) % fs.size()];
    if (work.origin(g) == work.origin(h)) continue;
    for (uint32_t z : work.tri[g])
      if (z != v && work.cornerOf(h, z) >= 0) line.push_back(z);
  }
  if (line.empty()) {
    plane = true;
    axis = work.normal(f);
    return true;
  }
  if (line.size() != 2) return false;
  const Vec3 a = work.pos[line[0]] - work.pos[v], b = work.pos[line[1]] - work.pos[v];
  if (!(glm::dot(a, b) < 0) || glm::length(glm::cross(a, b)) > 1e-9 * glm::length(a) * glm::length(b)) return false;
  plane = false;
  axis = glm::normalize(b - a);
  return true;
}

// Whether v may move to `to` (see above).
bool State::moveAllowed(uint32_t v, uint32_t f, const Vec3& to) {
  std::vector<uint32_t> fs;
  work.fan(v, f, fs);
  double oldSmallest = M_PI;
  for (uint32_t g : fs)
    oldSmallest =
        std::min(oldSmallest, engine::triangleMinAngle(work.corner(g, 0), work.corner(g, 1), work.corner(g, 2)));
  const double smallest = std::min(oldSmallest, kSmallestFanAngle);
  // The traced points in the fan: a fan triangle may grow past delta where it then holds none of them
  // (3.3.2 bounds the triangles that hold the contour's points).
  std::vector<Vec3> points;
  for (int k = 0; k < nTracks; ++k)
    for (uint32_t g : fs)
      if (auto it = tracks[k].pointsIn.find(g); it != tracks[k].pointsIn.end())
        for (uint32_t pi : it->second) points.push_back(tracks[k].points[pi]);
  for (uint32_t g : fs) {
    std::array<Vec3, 3> c{work.corner(g, 0), work.corner(g, 1), work.corner(g, 2)};
    const int k = work.cornerOf(g, v);
    const Vec3 n = work.normal(g);
    const double oldArea = work.area(g);
    c[k] = to;
    const Vec3 e = glm::cross(c[1] - c[0], c[2] - c[0]);
    if (!(glm::dot(e, n) > 0)) return false;
    const double area = 0.5 * glm::length(e);
    if (area > std::max(delta, oldArea)) {
      for (const Vec3& q : points) {
        bool in = true;
        for (int i = 0; i < 3 && in; ++i)
          in = glm::dot(glm::cross(c[(i + 1) % 3] - c[i], q - c[i]), n) >= -1e-9 * glm::dot(e, e);
        if (in) return false;
      }
    }
    if (engine::triangleMinAngle(c[0], c[1], c[2]) < smallest) return false;
    if (glm::length(c[(k + 1) % 3] - to) < tau || glm::length(c[(k + 2) % 3] - to) < tau) return false;
  }
  return true;
}

// Moves v (f one of its triangles) to `to`: the walks through its fan are walked again, the traced
// points in its fan go to the fan triangle now holding them.
void State::moveVertex(uint32_t v, uint32_t f, const Vec3& to) {
  std::vector<uint32_t> fs;
  work.fan(v, f, fs);
  work.pos[v] = to;
  for (int k = 0; k < nTracks; ++k) {
    Track& track = tracks[k];
    std::vector<uint32_t> points;
    for (uint32_t g : fs) {
      if (auto it = track.touched.find(g); it != track.touched.end())
        track.dirty.insert(it->second.begin(), it->second.end());
      if (auto it = track.pointsIn.find(g); it != track.pointsIn.end()) {
        points.insert(points.end(), it->second.begin(), it->second.end());
        track.pointsIn.erase(it);
      }
    }
    for (uint32_t pi : points) {
      uint32_t in = fs[0];
      double score = -1e300;
      for (uint32_t g : fs) {
        const auto b = work.barycentric(g, track.points[pi]);
        const double s = std::min({b[0], b[1], b[2]});
        if (s > score) score = s, in = g;
      }
      track.triangle[pi] = in;
      track.pointsIn[in].push_back(pi);
    }
  }
}

// Number of bad nodes (badNodes) of all tracks within radius of p.
size_t State::badNear(const std::vector<std::vector<uint8_t>>& bad, const Vec3& p, double radius) const {
  size_t count = 0;
  for (int k = 0; k < nTracks; ++k)
    for (size_t i = 0; i < tracks[k].nodes.size(); ++i)
      count += bad[k][i] && glm::length(tracks[k].nodes[i].p - p) < radius;
  return count;
}

void State::relocateRefinementVertices(const std::function<void()>& sampleAndReroute) {
  auto allBad = [&] {
    std::vector<std::vector<uint8_t>> bad(nTracks);
    for (int k = 0; k < nTracks; ++k) bad[k] = badNodes(tracks[k]);
    return bad;
  };
  auto total = [](const std::vector<std::vector<uint8_t>>& bad) {
    size_t n = 0;
    for (const auto& b : bad) n += size_t(std::count(b.begin(), b.end(), uint8_t(1)));
    return n;
  };
  std::vector<std::vector<uint8_t>> bad = allBad();
  const size_t badAtStart = total(bad);
  if (badAtStart == 0) return;
  struct Candidate {
    uint32_t v, f;
    Vec3 home;
    std::vector<Vec3> targets;
    size_t next = 0;
    bool settled = false;
  };
  std::vector<Candidate> candidates;
  std::unordered_set<uint32_t> seen;
  for (int k = 0; k < nTracks; ++k) {
    const Track& track = tracks[k];
    const uint32_t nT = uint32_t(track.points.size()), nSeg = track.closed ? nT : nT - 1;
    for (size_t i = 0; i < track.nodes.size(); ++i) {
      if (!bad[k][i]) continue;
      const auto [before, after] = gapsAround(track, i);
      for (uint32_t f : {before, after}) {
        if (f == kNone) continue;
        for (uint32_t v : work.tri[f]) {
          if (v < work.nV0 || glm::length(work.pos[v] - track.nodes[i].p) > 3 * tau || !seen.insert(v).second) continue;
          Vec3 axis;
          bool plane = false;
          if (!moveFreedom(v, f, axis, plane)) continue;
          // The nearest point of the traced contour.
          Vec3 c = track.points[0];
          double d = 1e300;
          for (uint32_t s = 0; s < nSeg; ++s) {
            const Vec3 a = track.points[s], b = track.points[(s + 1) % nT], ab = b - a;
            const double l2 = glm::dot(ab, ab);
            const Vec3 q = a + (l2 > 0 ? std::clamp(glm::dot(work.pos[v] - a, ab) / l2, 0.0, 1.0) : 0.0) * ab;
            const double e = glm::length(q - work.pos[v]);
            if (e < d) d = e, c = q;
          }
          Vec3 w = c - work.pos[v];
          w = plane ? w - glm::dot(w, axis) * axis : glm::dot(w, axis) * axis;
          const double l = glm::length(w);
          if (!(l > 1e-9 * tau)) continue;
          const Vec3 u = w / l, p = work.pos[v];
          std::vector<Vec3> targets{p - 1.5 * tau * u, p + w, p - tau * u, p + w + 1.5 * tau * u, p - 0.5 * tau * u};
          if (l > 0.8 * tau) targets.insert(targets.begin(), p + (l - 0.8 * tau) * u);  // just within the walk's reach
          candidates.push_back({v, f, p, std::move(targets)});
        }
      }
    }
  }
  if (candidates.empty()) return;
  const double radius = 6 * tau;
  for (int round = 0; round < 5; ++round) {
    std::vector<size_t> moved;
    std::vector<size_t> badBefore(candidates.size(), 0);
    for (size_t c = 0; c < candidates.size(); ++c) {
      Candidate& cand = candidates[c];
      if (cand.settled) continue;
      // Each target, or as far towards it as the fan allows.
      Vec3 to{0.0};
      bool found = false;
      for (; cand.next < cand.targets.size() && !found; ++cand.next)
        for (double s : {1.0, 0.7, 0.5, 0.35, 0.25}) {
          to = cand.home + s * (cand.targets[cand.next] - cand.home);
          if (moveAllowed(cand.v, cand.f, to)) {
            found = true;
            break;
          }
        }
      if (!found) {
        cand.settled = true;
        continue;
      }
      badBefore[c] = badNear(bad, cand.home, radius);
      moveVertex(cand.v, cand.f, to);
      moved.push_back(c);
    }
    if (moved.empty()) break;
    auto revert = [&](const std::vector<size_t>& which) {
      for (size_t c : which) moveVertex(candidates[c].v, candidates[c].f, candidates[c].home);
    };
    try {
      sampleAndReroute();
    } catch (const CutError&) {  // a walk that cannot be followed any more: back to before this round
      revert(moved);
      sampleAndReroute();
      bad = allBad();
      continue;
    }
    std::vector<std::vector<uint8_t>> now = allBad();
    std::vector<size_t> back;
    for (size_t c : moved) {
      if (badNear(now, candidates[c].home, radius) < badBefore[c]) {
        candidates[c].settled = true;
        candidates[c].home = work.pos[candidates[c].v];
      } else {
        back.push_back(c);
      }
    }
    if (!back.empty()) {
      revert(back);
      sampleAndReroute();
      now = allBad();
    }
    bad = std::move(now);
    if (total(bad) == 0) break;
  }
}

}  // namespace cut::contour
