#pragma once
// Planar cut (paper, sections 3.2 and 4.2). One-shot: cutByPlane(mesh, plane, params) returns the
// pieces on each side, a report of what was measured, and for every piece triangle the input triangle
// it came from.
//
// Vertices within rho (mm) of the plane are "on" it and stay where they are; every edge from a vertex
// above to one below is split where it meets the plane, once for both its triangles, so the parts
// meet without a crack. The point set of each split triangle is re-triangulated with the Delaunay
// choice of diagonal (the split points lie on the triangle's edges, so the only freedom is one quad's
// diagonal; choosing it exactly avoids the slivers a floating-point Delaunay leaves on near-collinear
// hull points). Elements take the side of their vertices; an element lying within rho of the plane
// takes the side where more of its area is (the paper's rule). Closed input is capped (section_cap.h),
// open input is not.
//
// Promises, checked by the tests on every cut: every border vertex lies within rho of the plane; a
// closed input gives closed, manifold, oriented pieces whose volumes add up to the input's, and the
// cap does not cross the surface next to it (checked exactly; a vertex whose offset from the plane
// would make it cross is released from the band and the cut made again); no new vertex lies within
// rho of an input vertex, except where the input has features finer than rho or a vertex was released
// (both counted in the report). A cut that cannot keep them is refused with a reason (CutError) and
// changes nothing; on valid input that happens only where the surface intersects itself.

#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "cut/cut_error.h"
#include "cut/cut_target.h"
#include "engine/mesh.h"

namespace cut {

struct Plane {
  engine::Vec3 point{0.0};             // mm, any point of the plane
  engine::Vec3 normal{0.0, 0.0, 1.0};  // points to the "above" side; need not be unit length
};

struct PlaneCutParams {
  double rho = 0.05;  // mm: tolerance of the cut; vertices this close to the plane count as on it
  bool open = false;  // cut a closed mesh as a surface, without caps (open input is never capped)
};

enum class Side { Above, Below };

// One connected piece of a side. The largest piece of a prepared cut (cutByPlane(target, ...)), and any
// other holding more than a quarter of the input's triangles, share the input's arrays until first
// asked for their mesh: the cut only marks which input triangles they keep, and mesh() or
// parentTriangle() compacts them then, once (O(#T) of the input, on two threads; thread-safe). Until
// then the input mesh must stay alive and unchanged, as for the CutTarget (the scene's targets keep
// their geometry alive). The cut compacts the other pieces. Copies share one mesh.
class PlaneCutPiece {
 public:
  Side side = Side::Above;
  double volume = 0;  // mm^3 (meaningful when capped); the largest piece's: the input's less the others'
  const engine::TriMesh& mesh() const;
  // #T of mesh: the input triangle each came from; cap: kCapTriangle
  const std::vector<uint32_t>& parentTriangle() const;
  bool sharesInput() const;  // not compacted yet: mesh() will copy from the input
  struct Storage;            // the mesh, or what makes it (plane_cut.cpp)
  std::shared_ptr<Storage> storage;

 private:
  const Storage& compacted() const;
};
constexpr uint32_t kCapTriangle = 0xffffffffu;

// What the heuristics that keep new vertices off input ones did in a cut (cut/src/plane/'s additions
// to the paper): for the regression tests about them and for report.json's "diagnostics"; a user reads
// PlaneCutReport.
struct PlaneCutDiagnostics {
  // Vertices within rho (and off the plane) cut as above or below rather than as on the plane, because
  // splitting their edges at the plane puts no new vertex within rho of a triangle's corner: the border
  // runs through points exactly on the plane there.
  size_t cleanVertices = 0;
  // The other vertices within rho that were not snapped to the plane, because their tilt made the cap
  // cross the shallow surface next to it; their edges are split at the plane instead (counted above if near).
  size_t releasedVertices = 0;
  // Split points that came within rho of an input vertex (mostly a released one) and were moved along
  // their edge to just over rho from it, up to rho off the plane, where the cap allowed it.
  size_t settledVertices = 0;
  // Of those, the ones whose move would have turned their cap fan over or left it (into the cap), so that
  // the fan's polygon, or that of the fan and up to six rings of cap triangles around it, was
  // triangulated anew (largest smallest angle).
  size_t settledWithNewFan = 0;
  // Chords: edges inside one side whose two ends are on the border. Those the cap does not take as an
  // edge stay whole, and so do those where the cap can do without them (chordsFlipped): by the other
  // diagonal of its two triangles at them, or with its triangles around them triangulated anew; the
  // others are split at their midpoint.
  size_t chordsKeptWhole = 0;
  size_t chordsFlipped = 0;
  // Triangles wholly within rho of the plane that made an ear of the border (two of their edges border
  // edges, the third a chord the cap could not do without) and went to the other side instead of the one
  // with more of their area: the border runs along the chord there, which stays whole.
  size_t flatEarsMoved = 0;
  // Edges from a released vertex to the other side that are split at that vertex, not at a new one: no
  // point of them within rho of the plane is rho from both ends (an edge shorter than 2 rho), so the
  // border runs through the vertex there (up to rho off the plane) where the cap allows it.
  size_t collapsedEdges = 0;
  // Cap edges flipped to the other diagonal of their quad where a cap triangle crossed the surface next to
  // it and the flip held: crossings that released no vertex (in the attempt that made the cut).
  size_t capFlips = 0;
  // Crossings no flip held where the cap triangles around the crossing cap triangle (up to three rings) were
  // triangulated anew with triangles that each hold off the surface: regions, in the attempt that made the cut.
  size_t capRegions = 0;
  // Far triangles the breadth-first searches took: the smaller pieces whole, and of the largest only
  // as many as the searches took in turn before the others ended (section 3.3.6).
  size_t searchedTriangles = 0;
  size_t attempts = 1;  // cuts made: more than one when vertices were released (both cuts' where a second was made)
};

struct PlaneCutReport {
  double rho = 0;
  bool capped = false;
  size_t straddlingTriangles = 0;  // triangles with a vertex above and one below
  size_t splitEdges = 0;           // = new vertices
  size_t newTriangles = 0;         // sub-triangles of the split triangles
  size_t capTriangles = 0;
  size_t borderLoops = 0;
  size_t piecesAbove = 0, piecesBelow = 0;
  // New vertices within rho of an input vertex. Zero unless the input has features finer than rho
  // there (a triangle thinner than rho, or an edge shorter than 2 rho between two vertices on the plane),
  // or a split point could not move away from it (see diagnostics.settledVertices); where a split point near a
  // corner on the plane stays, a second cut releases that corner and is kept if it leaves fewer.
  size_t newVerticesNearInput = 0;
  // Of those, the ones that no cut keeping the surface as it is could avoid: split points of an edge whose
  // ends lie further than rho from the plane, on either side of it, every point of which within rho of
  // the plane lies within rho of an input vertex (the input is finer than rho there).
  size_t unavoidablyNearInput = 0;
  double maxBorderDistance = 0;                              // mm, largest distance of a border vertex from the plane
  double shortestNewEdge = 0;                                // mm, over edges with a new vertex (0 when there is none)
  double smallestNewAngleDeg = 0;                            // over the new triangles (split and cap)
  double inputVolume = 0, volumeAbove = 0, volumeBelow = 0;  // mm^3
  double inputArea = 0, capArea = 0;                         // mm^2
  // find (the section), label, split, border, cap, cap_check (of the last attempt), retries (the
  // attempts before it), separate (the searches after the attempts), pieces (all but the largest),
  // cavities, measure; settle (the split points moved off input vertices, on a second thread while
  // separate runs, before measure there); beside (on a second thread while the attempts ran, not in their sum: the
  // searches by far region and the copies of the small regions); one-shot calls only: prepare (the
  // CutTarget) and compact (the largest piece's mesh); cut (the whole call), in ms
  std::map<std::string, double> timingsMs;
  PlaneCutDiagnostics diagnostics;
};

struct PlaneCutResult {
  std::vector<PlaneCutPiece> pieces;  // above pieces first, each side's largest first
  PlaneCutReport report;
};

// Cuts mesh by plane. Precondition: edge-manifold mesh (CutError otherwise). Throws CutError when the
// plane misses the mesh or the cut cannot keep its promises; the input is never modified.
// Cost: the section's work (the triangles within rho of the plane, found through the target's tree)
// plus the simultaneous breadth-first searches of section 3.3.6, which take the target's patches away
// from the plane whole and stop as soon as every piece but the largest is found, so they follow the
// smaller side; the other pieces are copied (a large one streamed from the marks on two threads), and
// the largest is left as marks on the input until its mesh is asked for (PlaneCutPiece). Uses two
// threads (one per side). Cuts twice where a split point stays near a corner on the plane that releasing
// may free (rare); the cut that leaves fewer new vertices near input
// ones is returned.
PlaneCutResult cutByPlane(const CutTarget& target, const Plane& plane, const PlaneCutParams& params = {});
// One-shot: prepares the target (adjacency, components, patches), cuts, and compacts every piece.
PlaneCutResult cutByPlane(const engine::TriMesh& mesh, const Plane& plane, const PlaneCutParams& params = {});

// The pieces of one side merged into one mesh (as `skullcut cut-plane` writes above and below).
engine::TriMesh mergePieces(const PlaneCutResult& result, Side side);

}  // namespace cut
