#include "test_support.h"

#include <filesystem>

namespace test {

std::string testDataDir() { return SKULLCUT_TEST_DATA_DIR; }
std::string cgalDataDir() { return SKULLCUT_CGAL_DATA_DIR; }
std::string skullCtPath() { return cgalDataDir() + "/images/skull_2.9.inr"; }

std::string scratchDir(const std::string& name) {
  std::filesystem::path dir = std::filesystem::path(SKULLCUT_BINARY_DIR) / "test-scratch" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

static std::vector<std::string> meshPaths(const std::vector<std::string>& names) {
  std::vector<std::string> paths;
  for (const std::string& n : names) paths.push_back(cgalDataDir() + "/meshes/" + n + ".off");
  return paths;
}

// Chosen by CGAL's own measures (is_closed, is_outward_oriented); the test of mesh_measures checks
// that claim again against CGAL, so a wrong entry here fails a test rather than hiding.
std::vector<std::string> closedMeshPaths() {
  return meshPaths({"anchor", "armadillo", "bear", "blobby", "bones", "cactus", "camel", "cow", "cross", "cube",
                    "double-torus-example", "dragknob", "elephant", "ellipsoid", "fandisk", "femur", "handle",
                    "hand", "homer", "sphere", "torus", "tripod", "eight", "elk"});
}

std::vector<std::string> openMeshPaths() {
  return meshPaths({"elephant-with-holes", "cube-ouvert", "hole", "holes", "head", "hedra_open", "bunny00"});
}

}  // namespace test
