// The gap of a solid cut (paper, section 4.3): the minimum-area strip between the outer and the inner
// loop, tested exactly against the surface and found again without the triangles that cross it.
#include "contour_state.h"

namespace cut::contour {

// The surface triangles (working, both sides of the cut) whose box meets box [lo, hi].
void State::trianglesNear(const Vec3& lo, const Vec3& hi, std::vector<uint32_t>& out) const {
  out.clear();
  auto meets = [&](const Vec3& a, const Vec3& b) {
    return glm::all(glm::lessThanEqual(a, hi)) && glm::all(glm::lessThanEqual(lo, b));
  };
  auto add = [&](uint32_t t) {
    Vec3 a = work.corner(t, 0), b = a;
    for (int i = 1; i < 3; ++i) a = glm::min(a, work.corner(t, i)), b = glm::max(b, work.corner(t, i));
    if (meets(a, b)) out.push_back(t);
  };
  tree.visit([&](const Vec3& a, const Vec3& b) { return meets(a, b); },
             [&](uint32_t t) {
               add(t);
               if (auto it = work.children.find(t); it != work.children.end())
                 for (uint32_t c : it->second) add(c);
             });
}

// === The gap (4.3): the minimum-area strip between the loops that crosses neither the surface nor
// itself. A strip triangle found crossing (exact test, contour_gap.h) is forbidden and the strip is
// found again, a few times; a strip that still crosses is refused (the part would intersect itself).
std::vector<Tri> State::closingStrip(const std::vector<uint32_t>& outerLoop, const std::vector<uint32_t>& inner) {
  std::set<std::array<uint32_t, 3>> forbidden;
  constexpr int kAttempts = 6;
  constexpr int kStarts = 4;
  std::vector<uint32_t> near, outer = outerLoop;
  int start = 0;
  for (int attempt = 0;; ++attempt) {
    std::vector<Tri> strip = minimumAreaStrip(work.pos, outer, inner, forbidden);
    if (strip.empty() || attempt >= kAttempts) {
      if (++start < kStarts) {  // another start pair (p0 and its closest q) gives another strip
        outer = outerLoop;
        std::rotate(outer.begin(), outer.begin() + long(start * outer.size() / size_t(kStarts)), outer.end());
        forbidden.clear();
        attempt = -1;
        continue;
      }
      if (strip.empty())
        throw CutError("the solid cut's gap cannot be closed without crossing the bone surface near " +
                       at(work.pos[outer[0]]) + "; refused (try another place or direction)");
    }
    // The surface near each strip triangle (1e-6 of its size around it).
    std::vector<Tri> surface;
    std::vector<std::vector<uint32_t>> candidates(strip.size());
    std::unordered_map<uint32_t, uint32_t> index;
    constexpr size_t kChunk = 8;  // consecutive strip triangles, queried together (they lie side by side)
    for (size_t k0 = 0; k0 < strip.size(); k0 += kChunk) {
      const size_t k1 = std::min(strip.size(), k0 + kChunk);
      Vec3 lo = work.pos[strip[k0][0]], hi = lo;
      for (size_t k = k0; k < k1; ++k)
        for (uint32_t v : strip[k]) lo = glm::min(lo, work.pos[v]), hi = glm::max(hi, work.pos[v]);
      const Vec3 pad(1e-6 * (1.0 + glm::length(hi - lo)));
      trianglesNear(lo - pad, hi + pad, near);
      for (uint32_t t : near) {
        auto [it, added] = index.emplace(t, uint32_t(surface.size()));
        if (added) surface.push_back(work.tri[t]);
        for (size_t k = k0; k < k1; ++k) candidates[k].push_back(it->second);
      }
    }
    const std::vector<uint32_t> crossing = crossingStripTriangles(work.pos, strip, surface, candidates);
    if (crossing.empty()) return strip;
    if (attempt >= kAttempts) {
      const Tri& t = strip[crossing[0]];
      throw CutError("the solid cut's gap strip would cross the bone surface near " +
                     at((work.pos[t[0]] + work.pos[t[1]] + work.pos[t[2]]) / 3.0) + " (" +
                     std::to_string(crossing.size()) + " strip triangles); refused (try another place or direction)");
    }
    ++report.diagnostics.stripReroutes;
    for (uint32_t k : crossing) {
      std::array<uint32_t, 3> key{strip[k][0], strip[k][1], strip[k][2]};
      std::sort(key.begin(), key.end());
      forbidden.insert(key);
    }
  }
}

// The loops of the outer and the inner contour (vertex ids), oriented for minimumAreaStrip: the outer
// against the fragment's disk, the inner along it.
std::array<std::vector<uint32_t>, 2> State::gapLoops() const {
  std::array<std::vector<uint32_t>, 2> loops;
  for (int k = 0; k < 2; ++k) {
    const Track& track = tracks[k];
    for (const Node& n : track.nodes) loops[k].push_back(n.id);
    // Does the fragment's disk run the loop forwards (its half-edge nodes[0] -> nodes[1])?
    const uint32_t h = findHalfEdge(loops[k][0], loops[k][1], track.gaps[0].triangle);
    const bool fragmentSide =
        std::find(track.region.begin(), track.region.end(), engine::triangleOf(h)) != track.region.end();
    const bool forward = (work.tri[engine::triangleOf(h)][h % 3] == loops[k][0]) == fragmentSide;
    // p must run against the outer disk, q along the inner disk.
    if ((k == 0) == forward) std::reverse(loops[k].begin(), loops[k].end());
  }
  return loops;
}

// Whether the remainder is closed with the reversed strip: it covers, in the opposite direction, each
// contour half-edge the fragment's removal leaves open (and the input was closed).
bool State::remainderClosedBy(const std::vector<Tri>& strip) const {
  std::unordered_set<uint32_t> regionSet;
  for (int k = 0; k < 2; ++k) regionSet.insert(tracks[k].region.begin(), tracks[k].region.end());
  std::unordered_map<uint64_t, int> open;
  for (const Tri& t : strip)
    for (int i = 0; i < 3; ++i) ++open[directedKey(t[(i + 1) % 3], t[i])];  // reversed: t[0] t[2] t[1]
  bool closedRemainder = true;
  for (int k = 0; k < 2; ++k) {
    const Track& track = tracks[k];
    for (size_t i = 0; i < track.gaps.size(); ++i) {
      const uint32_t a = track.nodes[i].id, b = track.nodes[(i + 1) % track.nodes.size()].id;
      uint32_t h = findHalfEdge(a, b, track.gaps[i].triangle);
      if (regionSet.count(engine::triangleOf(h))) h = work.opp[h];
      if (h >= engine::kNonManifold || regionSet.count(engine::triangleOf(h))) {
        closedRemainder = false;
        continue;
      }
      const uint32_t x = work.tri[engine::triangleOf(h)][h % 3], y = work.tri[engine::triangleOf(h)][(h + 1) % 3];
      auto it = open.find(directedKey(y, x));
      if (it == open.end() || it->second != 1) closedRemainder = false;
    }
  }
  return closedRemainder && target.adjacency().isClosed();
}

// The strip between the outer and the inner loop, facing out of the fragment.
std::vector<Tri> State::closeGap() {
  const std::array<std::vector<uint32_t>, 2> loops = gapLoops();
  std::vector<Tri> strip = closingStrip(loops[0], loops[1]);
  report.stripTriangles = strip.size();
  report.remainderClosed = remainderClosedBy(strip);
  return strip;
}

}  // namespace cut::contour
