#pragma once
// Measures of a TriMesh: signed volume, area, edge-length and angle statistics, and the summary
// printed by `skullcut info`.

#include <string>

#include "engine/mesh.h"

namespace engine {

// Signed volume (mm^3) by the divergence theorem, positive for a closed outward mesh. Tetrahedra
// from the origin with compensated summation, so the parts of a cut add up to 1e-9 relative.
double signedVolume(const TriMesh& mesh);
// The same sum over triangles [first, end) only: a mesh's volume in parts that add up as exactly.
double signedVolume(const TriMesh& mesh, size_t first, size_t end);
double surfaceArea(const TriMesh& mesh);  // mm^2
double triangleArea(const TriMesh& mesh, uint32_t t);

struct EdgeStats {
  double min = 0, median = 0, max = 0;  // mm, over undirected edges
};
EdgeStats edgeStats(const TriMesh& mesh);
double minAngleDeg(const TriMesh& mesh);  // smallest interior angle over all triangles, degrees
double triangleMinAngle(const Vec3& a, const Vec3& b, const Vec3& c);  // radians, robust for slivers
// tan of the smallest interior angle (at most 60 degrees): orders triangles as triangleMinAngle does,
// without a trigonometric call; 0 for a degenerate triangle.
double triangleMinAngleTan(const Vec3& a, const Vec3& b, const Vec3& c);
// Triangles with a repeated vertex, area <= minArea (mm^2), or numerically collinear corners.
size_t nDegenerateTriangles(const TriMesh& mesh, double minArea = 0.0);

// What `skullcut info` reports.
struct MeshInfo {
  size_t vertices = 0, triangles = 0, components = 0;
  size_t boundaryEdges = 0, nonManifoldEdges = 0, nonManifoldVertices = 0, degenerateTriangles = 0;
  bool closed = false, oriented = false;
  double volume = 0, area = 0;
  EdgeStats edges;
  double minAngleDeg = 0;
  Aabb bbox;
};
MeshInfo meshInfo(const TriMesh& mesh);
std::string toJson(const MeshInfo& info);  // one JSON object, the keys of DESIGN.md

}  // namespace engine
