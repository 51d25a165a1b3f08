#pragma once
// Private to the planar cut, not the paper's: split points that came within rho of an input vertex,
// moved along their edge, where the cap allows it. Section 3.2 drops an intersection point "that does
// not come within the distance rho of the other triangle vertices"; a released vertex (release.cpp)
// breaks that, and settling takes such points just over rho away again, up to rho off the plane.

#include <cstdint>
#include <vector>

#include "plane/near_input.h"
#include "plane/section.h"

namespace cut::plane {

// What settling reads besides the section and the attempt's cut.
struct SettleSetup {
  double rho = 0;
  Vec3 n;  // unit normal of the plane
  const InputVerticesNear& inputNear;
  const BandVertices& band;  // the section's input vertices within rho of the plane
};

struct Settling {
  double largestDistance = 0.0;  // of a moved point from the plane (mm)
  size_t newFans = 0;            // moved points whose fan was triangulated anew
  // The input corners within rho of the plane and of a point that had a place to go but that no place
  // held: where such a corner is on the plane, releasing it may free the point (a second cut tries that).
  std::vector<uint32_t> stuckAt;
};

// Moves the split points ([nInput, cut.nSplit) of s.positions) that came within rho of an input corner of
// their triangles, or of another input vertex within rho of the plane (another part of the surface close
// by: the band), along their edge to the nearest point further than rho from every such vertex and within
// rho of the plane (the nearer side first, then the other). The surface does not change (a point stays on
// its edge), nor do the parts' volumes; the border moves along the surface by less than rho. A point moves
// only where the cap at it holds, seen along n: its new border edges cross no other border edge and no
// far edge of its fan, and where it moves out of its fan, no border vertex of its solid lies in what the
// cap gains. Where its fan would turn over, or it goes beyond its fan into the cap, the fan's polygon (or
// that of the fan and up to six rings of cap triangles around it) is triangulated anew, if the new
// triangles cross no surface triangle at their corners. Then no cap triangle at a moved point may cross
// the surface next to it (the exact test of the attempts); a crossing bans points and the moves start
// over. Chord midpoints pin the ends of their chords, and no new fan takes a chord kept whole as an edge.
// Appends the points moved to cut.offPlane, sets cut.tilted for them, and sets settledCap to the cap with
// its new fans (same size; left empty where no fan changed).
Settling settleSplitPoints(Section& s, SectionCut& cut, const SettleSetup& setup, std::vector<Tri>& settledCap);

}  // namespace cut::plane
