#pragma once
// Mesh diagnosis: what is wrong with a mesh, in words a surgeon understands, where (a count
// and a bounding box per problem), and which tools can work on it. `skullcut check` prints it; the
// workbench offers repair (mesh_repair.h) when a loaded mesh cannot be cut as a solid.
//
// Topology is judged on the mesh as it would be after merging exactly coincident vertices and dropping
// repeated and collapsed triangles, so that one cause is reported once (a soup from STL is "unwelded",
// not ten thousand holes). Self-intersections are found exactly (CGAL's predicates, box intersection).

#include <cstddef>
#include <string>
#include <vector>

#include "engine/mesh.h"

namespace cut {

enum class MeshProblemKind {
  Empty,                    // no triangles at all
  SmallHoles,               // border loops no wider than MeshCheckParams::smallHoleFraction of the mesh
  LargeOpenings,            // wider border loops: an open surface, not a solid
  NonManifoldEdges,         // edges of three or more triangles
  NonManifoldVertices,      // vertices whose triangles form several fans (solids touching at a point)
  InconsistentOrientation,  // neighbouring triangles facing opposite ways
  InwardComponents,         // closed parts with negative volume that are not cavities of another part
  DuplicateTriangles,       // triangles on the same three vertices as another
  DegenerateTriangles,      // zero area: a repeated corner or three collinear corners
  UnweldedVertices,         // distinct vertices at exactly the same position
  TinyIslands,              // parts with few triangles or tiny volume next to the largest part
  SelfIntersections,        // triangles crossing triangles they do not share an edge or corner with
};

// "small_holes", "self_intersections", ...: the names of `skullcut check --json`.
std::string problemKindName(MeshProblemKind kind);

struct MeshProblem {
  MeshProblemKind kind;
  size_t count = 0;      // loops, edges, vertices, components, triangles or pairs, as words says
  bool atLeast = false;  // count was capped (self-intersection pairs beyond maxIntersectionPairs)
  engine::Aabb bbox;     // mm, where the problem is
  std::string words;     // one sentence: what it is, how many, and what it means
};

enum class MeshTool { PlaneCutSolid, PlaneCutSurface, ContourCut, Haptics, Printing3d };
std::string toolName(MeshTool tool);  // "plane_cut_solid", "plane_cut_surface", "contour_cut", ...

struct ToolVerdict {
  MeshTool tool;
  bool usable = false;
  std::string reason;  // why not (empty when usable)
};

struct MeshCheckParams {
  double smallHoleFraction = 0.1;        // a hole is small when its bbox diagonal is <= this x the mesh's diagonal
  double islandTriangleFraction = 0.01;  // a part is tiny below this fraction of the largest's triangles...
  double islandVolumeFraction = 1e-3;    // ...or, closed, below this fraction of the largest's |volume|
  size_t maxIntersectionPairs = 10000;   // stop counting self-intersecting pairs here (count is "at least")
  bool selfIntersections = true;         // the exact test; off, the check skips that problem
};

struct MeshDiagnosis {
  size_t vertices = 0, triangles = 0, components = 0;
  engine::Aabb bbox;
  std::vector<MeshProblem> problems;  // in MeshProblemKind order; empty for a clean mesh
  std::vector<ToolVerdict> tools;     // one per MeshTool, in MeshTool order
  double ms = 0;                      // time of the whole check

  bool clean() const { return problems.empty(); }
  bool has(MeshProblemKind kind) const { return find(kind) != nullptr; }
  const MeshProblem* find(MeshProblemKind kind) const;
  const ToolVerdict& verdict(MeshTool tool) const { return tools.at(size_t(tool)); }
  std::vector<MeshProblemKind> kinds() const;
};

// Diagnoses mesh (which must pass TriMesh::validate()). Never throws on bad geometry: every flaw is a
// problem record. Cost O(#T log #T): 0.4-1 s for the 151k-triangle CT skull, about 4 s for 944k triangles.
MeshDiagnosis checkMesh(const engine::TriMesh& mesh, const MeshCheckParams& params = {});

// Zero area numerically: a repeated corner, three exactly collinear corners, or twice the area below 1e-12
// of the longest edge squared. What checkMesh counts as degenerate and repair removes.
bool isDegenerateTriangle(const engine::TriMesh& mesh, const engine::Tri& t);

// For each vertex its representative once exactly coincident vertices are merged and each degenerate
// triangle's shortest edge is collapsed (the smallest index of each group). Repair collapses the same way.
std::vector<uint32_t> degenerateCollapseRoots(const engine::TriMesh& mesh);

// Pairs of triangles (indices into mesh) that intersect other than along a shared edge or corner, found
// exactly; corners are shared when degenerateCollapseRoots merges them. Triangles that are degenerate, or
// become so by the collapse, are skipped: their plane is noise. Stops
// after maxPairs. This is the test repair promises its output passes.
std::vector<std::pair<uint32_t, uint32_t>> selfIntersectingPairs(const engine::TriMesh& mesh, size_t maxPairs);

}  // namespace cut
