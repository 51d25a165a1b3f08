// Not the paper's: the attempts at the cut of the section. Vertices within rho of the plane are on it
// (section 3.2), which tilts the cap where they lie off it; an attempt whose cap would cross the surface
// names vertices to release, and the next attempt cuts them as above or below. Clean vertices (whose
// edges split rho from every corner) are released from the start.

#include "plane/one_cut.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>
#include <limits>
#include <memory>
#include <string>
#include <exception>

#include "common/timing.h"
#include "plane/clean_vertices.h"

namespace cut::plane {

using detail::nowMs;

// === Cut the section. A few attempts at most: each releases, per crossing, a vertex whose tilt made
// the cap cross the surface (up to six rounds, as one vertex per crossing may take more than the four
// that sufficed when every corner went). Should the section still fold within rho (its border crossing
// itself once projected, or the cap still crossing the surface), the last attempt releases every
// vertex off the plane: the border then runs through points on the plane only and cannot fold, at the
// price of new vertices near input ones, which the report counts.
void OneCut::cutTheSection() {
  // Per local input vertex: not snapped to the plane. The clean vertices from the start; nReleased counts
  // the others, released where the cap crossed the surface.
  released = cleanVertices(s, rho);
  nClean = size_t(std::count(released.begin(), released.end(), uint8_t(1)));
  nReleased = 0;
  for (uint32_t v = 0; v < s.nInput && !alsoReleased.empty(); ++v)
    if (!released[v] && s.dist[v] != 0.0 && std::abs(s.dist[v]) <= rho &&
        std::binary_search(alsoReleased.begin(), alsoReleased.end(), s.globalOf[v]))
      released[v] = 1, ++nReleased;
  attempts = 0;
  tLast = tFound;
  capper.emplace(n);
  leftAsItWas = false;
  // The searches beside stop early only when this throws: when and where they stop must not
  // depend on how fast the attempts are, so that a cut gives the same pieces every time.
  struct Failed {
    std::atomic<bool>& flag;
    ~Failed() {
      if (std::uncaught_exceptions() > 0) flag.store(true, std::memory_order_relaxed);
    }
  } guard{failed};
  try {
    for (int round = 0; round < 6 && !cutSection; ++round) {
      Retry attempted;
      cutSection = runAttempt(false, attempted);
      if (cutSection) break;
      const std::vector<uint32_t>& retry = attempted.vertices;
      // Release the vertices the attempt named (one per crossing pair), not their neighbours in the
      // band as well: those that release cleanly already are, and the others would leave more new
      // vertices near input ones.
      // A vertex named that was released already had an edge collapsed on it: that edge is split at a
      // new vertex again (released 2). A vertex may be named twice.
      std::vector<uint32_t> fresh;
      for (uint32_t v : retry)
        if (released[v] == 1) released[v] = 2;
      for (uint32_t v : retry)
        if (!released[v]) released[v] = 1, ++nReleased;
      for (uint32_t v : retry)
        if (std::find(fresh.begin(), fresh.end(), v) == fresh.end()) fresh.push_back(v);
      // What the next attempt changes: the triangles at the vertices released now, and their corners.
      changed.assign(s.nInput, 0);
      for (uint32_t v : fresh) changed[v] = 2;
      for (const Tri& t : s.local)
        if (changed[t[0]] == 2 || changed[t[1]] == 2 || changed[t[2]] == 2)
          for (uint32_t v : t) changed[v] = std::max<uint8_t>(changed[v], 1);
    }
  } catch (const CutError&) {
    // fall through to the last attempt; a plane that misses fails the same way there
  }
  if (!cutSection) {
    Retry retry;
    try {
      cutSection = runAttempt(true, retry);
    } catch (const CutError& e) {
      // With every vertex off the plane released, the border is the exact section: if it still crosses
      // itself, the surface does.
      if (std::string(e.what()).find("crosses itself") != std::string::npos)
        throw CutError(
            "the section crosses itself: the surface intersects itself at the plane; repair the mesh "
            "first (skullcut repair) or move the plane");
      throw;
    }
    if (!cutSection)
      throw CutError(
          "the cap keeps crossing the surface next to it (the plane grazes it); move the plane by more "
          "than rho");
  }
}

std::optional<SectionCut> OneCut::runAttempt(bool releaseAll, Retry& retry) {
  const AttemptSetup setup{target, inputNear, n, rho, capped};
  report = PlaneCutReport{};
  tLast = nowMs();
  ++attempts;
  const std::vector<uint8_t>* since = attempts > 1 && !releaseAll && !leftAsItWas ? &changed : nullptr;
  leftAsItWas = false;
  std::optional<SectionCut> made = attempt(s, setup, {released, nReleased, releaseAll, since}, *capper, retry, report);
  leftAsItWas = retry.leftAsItWas;
  return made;
}

}  // namespace cut::plane
