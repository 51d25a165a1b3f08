#pragma once
// Mesh repair: a dirty segmentation made closed, manifold, oriented outward and free of
// self-intersections, with a report of what each step changed. `skullcut repair` prints it; the workbench
// offers it when checkMesh says a mesh cannot be cut as a solid.
//
// Steps, in order: weld exactly coincident vertices; collapse degenerate triangles (shortest edge); drop
// duplicates; remove the triangles of non-manifold edges; split non-manifold vertices; remove tiny islands;
// orient outward; stitch borders and fill small holes (CGAL PMP triangulate_and_refine_hole); remove
// self-intersections (CGAL PMP experimental remove_self_intersections); pull apart vertex copies left at one
// position. When the result is still not a closed manifold without self-intersections, the input is wrapped
// instead (CGAL alpha_wrap_3): a new closed surface within about offset (mm) outside the input.

#include <map>
#include <string>
#include <vector>

#include "cut/mesh_check.h"
#include "engine/mesh.h"

namespace cut {

struct RepairParams {
  MeshCheckParams check;   // what counts as a small hole (filled) and a tiny island (removed)
  bool allowWrap = true;   // fall back to alpha wrapping when the local repairs are not enough
  bool forceWrap = false;  // wrap straight away (skullcut repair --wrap)
  // Wrapping: alpha (mm) is the smallest gap the wrap closes and the finest detail it keeps; offset (mm)
  // is how far outside the input it lies. 0 = defaults: alpha 1/100 of the bbox diagonal, offset alpha/30
  // (CGAL's default ratio), about 3 mm and 0.1 mm for a 300 mm skull.
  double alpha = 0.0;
  double offset = 0.0;
};

struct RepairStep {
  std::string name;   // "weld", "degenerate", "duplicates", "non_manifold_edges", ... "wrap"
  size_t count = 0;   // what the step changed: vertices merged, triangles removed, holes filled, ...
  std::string words;  // one line for the report
};

struct RepairReport {
  std::vector<RepairStep> steps;  // in order, count 0 where nothing changed; empty for a clean input
  bool wrapped = false;
  double alpha = 0, offset = 0;  // mm, when wrapped
  // Measured through engine::AabbTree::closestPoint (vertices only: a Hausdorff-like bound, not exact).
  double outputToInput = 0;   // mm: largest distance of an output vertex from the input surface
  double inputToOutput = 0;   // mm: largest distance of an input vertex from the output surface
  double statedDistance = 0;  // mm: what repair promises outputToInput stays within (see mesh_repair.cpp)
  MeshDiagnosis before, after;
  std::map<std::string, double> timingsMs;  // "check", "repair", "wrap", "verify", "distance", "total"
};

struct RepairResult {
  engine::TriMesh mesh;
  RepairReport report;
};

// Repairs mesh (which must pass TriMesh::validate()). Throws engine::GeometryError when the mesh is empty
// (nothing to repair) or when neither the local repairs nor the wrap give a closed, manifold, outward mesh
// without self-intersections: never a silently bad result. The input is not modified; a clean input (checkMesh
// finds nothing) comes back as it is. Cost: two checkMesh calls plus the steps; a wrap costs seconds.
RepairResult repairMesh(const engine::TriMesh& mesh, const RepairParams& params = {});

// The alpha wrap alone: a closed, manifold, outward mesh at about offset outside the triangles of mesh
// (degenerate ones skipped). alpha, offset in mm, both positive. Throws engine::GeometryError.
engine::TriMesh alphaWrap(const engine::TriMesh& mesh, double alpha, double offset);

}  // namespace cut
