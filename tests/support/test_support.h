#pragma once
// Shared by the tests and benchmarks: where the real data lives, the real meshes in categories, and
// a real mesh's section as a planar cut makes it.

#include <string>
#include <utility>
#include <vector>

#include "engine/mesh.h"

namespace test {

std::string testDataDir();                        // tests/data (hand-made and malformed files)
std::string cgalDataDir();                        // libcgal-demo's data/, extracted at configure time
std::string skullCtPath();                        // data/images/skull_2.9.inr, a real 64^3 CT, bone at iso 2.9
std::string scratchDir(const std::string& name);  // an empty folder under the build tree

// Real libcgal-demo meshes (data/meshes/*.off), by category.
std::vector<std::string> closedMeshPaths();                  // closed, manifold, oriented
std::vector<std::string> openMeshPaths();                    // with border
std::vector<std::string> inconsistentlyOrientedMeshPaths();  // closed, triangles facing both ways
std::vector<std::string> nonManifoldMeshPaths();             // with non-manifold vertices
std::string meshName(const std::string& path);               // "armadillo" for .../armadillo.off

// The section of a mesh by the plane z = height, as a planar cut makes it: one point per crossed edge,
// one border edge per crossed triangle (no vertex exactly at the height assumed).
struct Section {
  std::vector<engine::Vec3> positions;
  std::vector<std::pair<uint32_t, uint32_t>> border;
};
Section sectionOf(const engine::TriMesh& mesh, double height);

// The planes of the plane cut's property test through box: count (point, normal) pairs, each point
// uniform in the box's middle (fractions 0.1 to 0.9 of each side), each normal of standard normal
// components; the same planes every time, from the seed 42.
std::vector<std::pair<engine::Vec3, engine::Vec3>> propertyTestPlanes(const engine::Aabb& box, int count);

// The plane cut bench's 1M-triangle case (app/src/verb_bench.cpp): the CT skull meshed at 330^3, and its
// plane (point, normal) across the longest axis, tilted a little, through the middle or 5% of the length
// from the end (smallPiece). The bench cuts with rho = 1e-4 of the bounding box's diagonal.
engine::TriMesh benchSkullMesh();
std::pair<engine::Vec3, engine::Vec3> benchCutPlane(const engine::TriMesh& mesh, bool smallPiece);

}  // namespace test
