#pragma once
// Shared by the tests and benchmarks: where the real data lives, and the real meshes in categories.

#include <string>
#include <vector>

namespace test {

std::string testDataDir();   // tests/data (hand-made and malformed files)
std::string cgalDataDir();   // libcgal-demo's data/, extracted at configure time
std::string skullCtPath();   // data/images/skull_2.9.inr, a real 64^3 CT, bone at iso 2.9
std::string scratchDir(const std::string& name);  // an empty folder under the build tree

// Real libcgal-demo meshes (data/meshes/*.off), by category.
std::vector<std::string> closedMeshPaths();  // closed, manifold, oriented
std::vector<std::string> openMeshPaths();    // with border
std::vector<std::string> inconsistentlyOrientedMeshPaths();  // closed, triangles facing both ways
std::vector<std::string> nonManifoldMeshPaths();             // with non-manifold vertices
std::string meshName(const std::string& path);               // "armadillo" for .../armadillo.off

}  // namespace test
