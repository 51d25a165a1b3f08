#pragma once
// Contour (blade) cut (paper, sections 3.3 and 4.3). One-shot: cutByContour(target, polyline, params);
// interactive: a ContourCutSession fed one traced point at a time, finished when the blade lifts.
//
// Steps (3.3): each traced point is projected to its closest surface point; (a) triangles holding a
// point are split at the midpoint of the edge giving the shortest new edge until their area is at most
// delta = 5 tau^2; (b) consecutive points on different triangles are joined over the surface through
// points on the crossed edges (an existing vertex within tau is taken instead); (c) Douglas-Peucker
// with upsilon = tau between those intersection points; (d) each affected triangle is re-triangulated
// by constrained Delaunay with the contour segments as constraints (CGAL), so every segment is an edge.
// The cut region is then found by two simultaneous breadth-first searches (3.3.6): cost follows the
// smaller region. A solid cut (4.3) casts every outer point along the blade direction to the inner
// surface, cuts both, and closes the gap by the minimum-area strip between the loops (contour_gap.h).
//
// Promises, checked by the tests on every cut: the vertex contour stays within tau of the traced one;
// every contour segment is an edge; fragment and remainder share the contour as border (surface cut)
// or are both closed, manifold and oriented (solid cut); their volumes add up to the input's. New edges
// shorter than tau are avoided where a route within tau allows it (refinement never makes one; short
// stretches of the vertex contour are re-routed: crossings slide along their edges, move onto an end or
// merge into a shared corner, a vertex the walk took gives way to crossings round it; the insertion
// takes the diagonal that is not short and flips short edges inside a triangle); the rest (thin corners,
// mostly round refinement vertices, passed at tau to 2 tau) are counted in the report, see
// docs/contour-cut.md. A solid cut's gap strip is tested exactly against the surface and
// found again without the crossing triangles, or refused. A contour that does not separate is returned
// as an incision (separated = false). A contour that crosses itself, leaves the surface, or cannot give
// a closed solid whose parts are free of crossings at the strip throws CutError; the input is never modified.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cut/plane_cut.h"
#include "engine/aabb_tree.h"
#include "engine/mesh.h"

namespace cut {

struct ContourCutParams {
  double tau = 0.25;           // mm: accuracy (and aimed-at shortest new edge); upsilon = tau, delta = 5 tau^2
  double maxOffSurface = 1.0;  // mm: a traced point farther than this from the surface is refused
  double closeDistance = 2.0;  // mm: a contour whose two ends come this close is closed
  bool solid = false;          // cut through the bone wall (4.3); needs a closed mesh and a closed contour
  engine::Vec3 direction{0.0, 0.0, -1.0};  // solid cuts: the blade's direction, into the bone
};

// Counters of the cut's own heuristics (not the paper's): for the regression tests about them, written
// as report.json's `diagnostics`.
struct ContourCutDiagnostics {
  size_t rewalks = 0;        // segments walked again after a refinement split a triangle they crossed
  size_t stripReroutes = 0;  // times the gap strip was found again, avoiding triangles that crossed the surface
};

struct ContourCutReport {
  double tau = 0, upsilon = 0, delta = 0;  // mm, mm, mm^2
  bool solid = false;
  bool closed = false;            // the traced contour was closed (its ends came within closeDistance)
  bool separated = false;         // the vertex contour cut the mesh in two; else an incision
  size_t tracedPoints = 0;        // over the outer and (solid cuts) the inner contour
  size_t refinementSplits = 0;    // midpoint edge splits (each splits one or two triangles)
  size_t intersectionPoints = 0;  // contour points on crossed edges (new vertices)
  size_t snappedToVertex = 0;     // crossings replaced by an existing vertex within tau
  size_t samples = 0;             // Douglas-Peucker samples inside triangles
  size_t vertexContourPoints = 0, affectedTriangles = 0;
  double hausdorff = 0;        // mm, between the vertex contour(s) and the traced contour(s)
  double shortestNewEdge = 0;  // mm, over edges with a new vertex (0 when there is none)
  size_t newEdgesShorterThanTau = 0;
  double smallestNewAngleDeg = 0;  // over the triangles the cut created
  size_t fragmentTriangles = 0, remainderTriangles = 0, stripTriangles = 0;
  bool fragmentClosed = false, remainderClosed = false;
  double inputVolume = 0, fragmentVolume = 0, remainderVolume = 0;  // mm^3 (signed; open meshes too)
  // project, refine, intersect (accumulated over addPoint), sample (with reroute, the re-routing of
  // short stretches), insert, separate, gap (with the strip's test), assemble, measure; finish (the work
  // after the blade lifts); cut (the whole cut, points included)
  std::map<std::string, double> timingsMs;
  ContourCutDiagnostics diagnostics;
};

constexpr uint32_t kStripTriangle = 0xfffffffeu;  // parent of a gap-closing triangle

struct ContourCutResult {
  // separated: the region inside the contour (the smaller one) and the rest. Not separated: fragment is
  // empty and remainder is the mesh with the incision's vertex contour inserted. The remainder keeps
  // the input's vertex numbering (vertex i < #V of the input is input vertex i); it may hold vertices
  // no triangle uses (the fragment's own), which compactMesh() drops.
  engine::TriMesh fragment, remainder;
  std::vector<uint32_t> fragmentParent, remainderParent;        // input triangle, or kStripTriangle
  std::vector<engine::Vec3> vertexContour;                      // outer (or only) contour, in order
  std::vector<engine::Vec3> innerVertexContour;                 // solid cuts
  std::vector<engine::Vec3> tracedContour, innerTracedContour;  // the projected traced points
  ContourCutReport report;
};

// Stateful blade: addPoint for each traced point (mm), finish() when the blade lifts. Holds references
// to target and tree (both must outlive it) and a working copy of the mesh (O(#T) at construction).
// addPoint projects, refines and intersects at once (well under a millisecond); finish() samples,
// inserts, separates and builds the parts. Throws CutError as the one-shot does; a point refused by
// addPoint is not added (refinement it did stays; it does not change the surface) and tracing goes on.
class ContourCutSession {
 public:
  ContourCutSession(const CutTarget& target, const engine::AabbTree& tree, const ContourCutParams& params = {});
  ~ContourCutSession();
  ContourCutSession(const ContourCutSession&) = delete;
  ContourCutSession& operator=(const ContourCutSession&) = delete;

  void addPoint(const engine::Vec3& p);
  size_t nPoints() const;
  // Once; the session cannot be used afterwards.
  ContourCutResult finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One-shot: builds the target and tree, feeds every point, finishes.
ContourCutResult cutByContour(const engine::TriMesh& mesh, const std::vector<engine::Vec3>& polyline,
                              const ContourCutParams& params = {});
ContourCutResult cutByContour(const CutTarget& target, const engine::AabbTree& tree,
                              const std::vector<engine::Vec3>& polyline, const ContourCutParams& params = {});

// Drops the vertices no triangle uses, renumbering the rest in order (O(#V + #T)).
void compactMesh(engine::TriMesh& mesh);

}  // namespace cut
