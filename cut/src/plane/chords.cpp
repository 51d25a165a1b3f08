// Not the paper's: chords, edges inside one side whose two ends are both on the border. Where the cap
// takes the same two vertices as one of its edges, that edge would have three triangles. If the cap's two
// triangles at it make a convex quad seen along n (or do once a side of the quad is flipped), the cap
// takes the quad's other diagonal instead (unless that is an edge of the surface or of the cap already),
// or the cap around it is triangulated anew; else the chord is split at its midpoint (it stays within
// rho of the plane, the surface is unchanged), which a chord shorter than 2 rho puts within rho of an
// input vertex. The others stay whole, and settling makes no cap edge of them (out.chords).

#include <limits>
#include <optional>
#include <unordered_map>

#include "plane/attempt.h"
#include "plane/cap_flips.h"

namespace cut::plane {

namespace {

// Where the chord a b's quad is not convex (or its other diagonal is taken), flipping one of the quad's
// sides first may make it so; that flip is undone where the chord's still fails.
bool flipWithASideFirst(CapFlips& flips, const std::vector<Tri>& cap, uint32_t a, uint32_t b) {
  std::vector<std::pair<uint32_t, uint32_t>> sides;
  for (uint32_t c : flips.at(a, b))
    for (int i = 0; i < 3; ++i) {
      const uint32_t x = cap[c][i], y = cap[c][(i + 1) % 3];
      if (edgeKey(x, y) != edgeKey(a, b)) sides.emplace_back(x, y);
    }
  for (const auto& [x, y] : sides) {
    const size_t mark = flips.log().size();
    if (!flips.flip(x, y)) continue;
    if (flips.flip(a, b)) return true;
    flips.undoTo(mark);
  }
  return false;
}

// The chords split at their midpoints (chord -> midpoint): every element at one split in two, or three.
void splitAtMidpoints(const Border& border, const std::unordered_map<uint64_t, uint32_t>& chordMidpoint,
                      SectionCut& out) {
  std::vector<Tri>& tris = out.tris;
  const size_t count = tris.size();
  auto chordAt = [&](uint32_t a, uint32_t b) {
    return border.on(a) && border.on(b) && chordMidpoint.count(edgeKey(a, b));
  };
  for (size_t t = 0; t < count; ++t) {
    const Tri& here = tris[t];
    if (!chordAt(here[0], here[1]) && !chordAt(here[1], here[2]) && !chordAt(here[2], here[0])) continue;
    std::vector<Tri> pending{tris[t]}, done;
    while (!pending.empty()) {
      const Tri tri = pending.back();
      pending.pop_back();
      int i = 0;
      while (i < 3 && !chordMidpoint.count(edgeKey(tri[i], tri[(i + 1) % 3]))) ++i;
      if (i == 3) {
        done.push_back(tri);
        continue;
      }
      const uint32_t a = tri[i], b = tri[(i + 1) % 3], c = tri[(i + 2) % 3], m = chordMidpoint.at(edgeKey(a, b));
      pending.push_back({a, m, c});
      pending.push_back({m, b, c});
    }
    if (done.size() == 1) continue;
    tris[t] = done[0];
    out.isNew[t] = 1;
    for (size_t k = 1; k < done.size(); ++k) emitElement(out, done[k], out.side[t], out.parent[t], true);
  }
}

}  // namespace

size_t keepChords(const AttemptSetup& setup, const ChordStage& in, Section& s, SectionCapper& capper,
                  std::vector<uint8_t>& capIsNew, std::vector<std::pair<uint32_t, uint32_t>>& newFrom,
                  std::vector<uint32_t>& flatEars, SectionCut& out, PlaneCutDiagnostics& diagnostics) {
  std::vector<Vec3>& positions = s.positions;
  std::vector<Tri>& cap = out.cap;
  std::vector<uint64_t> chords;
  for (const EdgeUse& e : in.band.edges) {
    const uint32_t a = uint32_t(e.key >> 32), b = uint32_t(e.key & 0xffffffffu);
    if (!(e.above == 1 && e.below == 1) && in.border.on(a) && in.border.on(b)) chords.push_back(e.key);
  }
  std::optional<CapFlips> flips;
  auto isBandEdge = [&](uint32_t a, uint32_t b) { return in.band.has(a, b); };
  if (!chords.empty()) flips.emplace(cap, positions, setup.n, isBandEdge);
  // Else the polygon of the cap triangles at the chord and up to four rings around them, triangulated
  // anew (largest smallest angle) without an edge of the surface inside it.
  constexpr int kChordRings = 4;
  std::vector<uint32_t> region;
  auto triangulateAroundChord = [&](uint32_t a, uint32_t b) {
    region = flips->at(a, b);
    return region.size() == 2 &&
           flips->triangulateRegion(region, kChordRings, std::numeric_limits<uint32_t>::max(), {});
  };
  std::unordered_map<uint64_t, uint32_t> chordMidpoint;
  for (const uint64_t key : chords) {
    const uint32_t a = uint32_t(key >> 32), b = uint32_t(key & 0xffffffffu);
    const bool taken = !flips->at(a, b).empty();
    if (!taken || flips->flip(a, b) || flipWithASideFirst(*flips, cap, a, b) || triangulateAroundChord(a, b)) {
      diagnostics.chordsFlipped += taken;
      out.chords.push_back(key);  // in key order, as the band's edges
      continue;
    }
    if (in.allowEars && flatEarsAt(a, b, in.split, out, in.band, flatEars)) continue;
    chordMidpoint.emplace(key, uint32_t(positions.size()));
    positions.push_back(0.5 * (positions[a] + positions[b]));
    newFrom.emplace_back(a, b);
  }
  // The capper forgets what the flips replaced, and the next attempt tests their triangles again.
  if (flips)
    for (const auto& [c, before] : flips->log()) {
      capper.forget(positions, before);
      if (capIsNew.size() == cap.size()) capIsNew[c] = 1;
    }
  diagnostics.chordsKeptWhole = out.chords.size();
  if (!chordMidpoint.empty()) splitAtMidpoints(in.border, chordMidpoint, out);
  return chordMidpoint.size();
}

}  // namespace cut::plane
