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
    ++report.stripReroutes;
    for (uint32_t k : crossing) {
      std::array<uint32_t, 3> key{strip[k][0], strip[k][1], strip[k][2]};
      std::sort(key.begin(), key.end());
      forbidden.insert(key);
    }
  }
}

}  // namespace cut::contour
