#pragma once
// Private to the planar cut, not the paper's: split points that came within rho of an input vertex moved
// along their edge, where the cap allows it.

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <optional>
#include <string>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

#include "plane/near_input.h"
#include "plane/section.h"

namespace cut::plane {

// Moves the split points that came within rho of an input corner of their triangles (most often the end
// of their edge: an input vertex within rho of the plane that an attempt released, its edge split where
// it meets the plane), or of another input vertex within rho of the plane (another part of the surface
// close by: band), along their edge to the nearest point further than rho from every such vertex and
// within rho of the plane (on either side of them: the nearer first, then the other), so that they are
// no new vertices near input ones: the promise of section 3.2,
// which drops such points. The surface does not change (a point stays on its edge, its triangles in their
// input triangle's plane), nor do the parts' volumes; the border moves along the surface by less than
// rho. A point moves only where the cap at it holds, seen along n: its new border edges cross no other
// border edge and no far edge of its fan, and where it moves out of its fan, no border vertex of its
// solid lies in what the cap gains. Where its fan would turn over, or it goes beyond its fan into the cap, the fan's
// polygon (or that of the fan and up to six rings of cap triangles around it) is triangulated anew
// (triangulatePolygon), if the new triangles cross no surface triangle at their corners. Then no cap
// triangle at a moved point may cross the surface next to it (the exact test of the attempts); a
// crossing bans points and the moves start over. Points move one after
// another, each checked against the points moved before. [nv, nSplit): the split points, splitting
// newFrom's edges; later new vertices (chord midpoints) pin the ends of their chords. surface: the
// section's elements; nearBorder, tilted: as the attempt's cap check took them (tilted is set for the
// points moved); cap, border, borderSolid: the attempt's; chords: the chords it kept whole (edgeKey, sorted), which
// no new fan or region may take as an edge; inputNear: the input vertices (a point moves only where
// none is within rho of it). Appends the points moved to settled and sets settledCap to the cap with
// its new fans (same size, left empty where no fan changed).
struct Settling {
  double largestDistance = 0.0;  // of a moved point from the plane (mm)
  size_t newFans = 0;            // moved points whose fan was triangulated anew
  // The input corners within rho of the plane and of a point that had a place to go but that no place
  // held: where such a corner is on the plane, releasing it may free the point (a second cut tries that).
  std::vector<uint32_t> stuckAt;
};
Settling settleSplitPoints(std::vector<Vec3>& positions, uint32_t nv, uint32_t nSplit,
                           const std::vector<std::pair<uint32_t, uint32_t>>& newFrom, const std::vector<double>& dist,
                           double rho, const Vec3& n, const std::vector<Tri>& surface,
                           const std::vector<Tri>& nearBorder, const std::vector<Tri>& cap,
                           const std::vector<std::pair<uint32_t, uint32_t>>& border,
                           const std::vector<uint32_t>& borderSolid, const std::vector<uint64_t>& chords,
                           const InputVerticesNear& inputNear, const BandVertices& band, std::vector<uint8_t>& tilted,
                           std::vector<uint32_t>& settled, std::vector<Tri>& settledCap);

}  // namespace cut::plane
