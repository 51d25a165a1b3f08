#include "test_support.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <random>

#include "engine/default_data.h"
#include "engine/isosurface.h"

namespace test {

std::string testDataDir() { return SKULLCUT_TEST_DATA_DIR; }
std::string cgalDataDir() { return SKULLCUT_CGAL_DATA_DIR; }
std::string skullCtPath() { return cgalDataDir() + "/images/skull_2.9.inr"; }

// CTest runs every test in a process of its own, several at once: tests with the same folder name
// (the tests of one fixture) must not empty each other's folder, so the folder is NAME/PID, and the
// folders of processes that have ended are removed.
std::string scratchDir(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path parent = fs::path(SKULLCUT_BINARY_DIR) / "test-scratch" / name;
  std::error_code ignored;
  for (const fs::directory_entry& e : fs::directory_iterator(parent, ignored))
    if (!fs::exists(fs::path("/proc") / e.path().filename(), ignored)) fs::remove_all(e.path(), ignored);
  const fs::path dir = parent / std::to_string(getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

static std::vector<std::string> meshPaths(const std::vector<std::string>& names) {
  std::vector<std::string> paths;
  for (const std::string& n : names) paths.push_back(cgalDataDir() + "/meshes/" + n + ".off");
  return paths;
}

// Sorted by a scan with `skullcut info`; the CGAL referee test (mesh_measures_cgal_test.cpp) checks
// every entry again against CGAL's is_closed and volume, so a wrong entry fails a test.
std::vector<std::string> closedMeshPaths() {
  return meshPaths({"anchor_dense",
                    "armadillo",
                    "bear",
                    "bones",
                    "bull",
                    "bunny00",
                    "cactus",
                    "camel",
                    "couplingdown",
                    "cow",
                    "cube-meshed",
                    "diplodocus",
                    "dino",
                    "double-torus-example",
                    "eight",
                    "elephant",
                    "elk",
                    "fandisk",
                    "femur",
                    "hand",
                    "handle",
                    "homer",
                    "knot1",
                    "knot2",
                    "man",
                    "pinion",
                    "refined_elephant",
                    "rotor_small",
                    "sphere966",
                    "triceratops",
                    "turbine"});
}

std::vector<std::string> openMeshPaths() {
  return meshPaths({"b9_mesh", "blade", "boeing", "ChineseDragon-10kv", "cylinder", "elephant-with-holes", "head",
                    "horizons", "lion-head", "mannequin-devil", "mesh_with_border", "mushroom", "nefertiti", "pig",
                    "three_peaks"});
}

std::vector<std::string> inconsistentlyOrientedMeshPaths() {
  return meshPaths({"blobby-shuffled", "cube-shuffled", "cube4-shuffled", "tet-shuffled"});
}

std::vector<std::string> nonManifoldMeshPaths() { return meshPaths({"polygon_mesh"}); }

std::string meshName(const std::string& path) { return std::filesystem::path(path).stem().string(); }

Section sectionOf(const engine::TriMesh& mesh, double height) {
  Section s;
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> pointOf;
  auto point = [&](uint32_t a, uint32_t b) {
    if (a > b) std::swap(a, b);
    auto [it, inserted] = pointOf.emplace(std::make_pair(a, b), uint32_t(s.positions.size()));
    if (inserted) {
      const engine::Vec3 &p = mesh.positions[a], &q = mesh.positions[b];
      s.positions.push_back(p + (height - p.z) / (q.z - p.z) * (q - p));
    }
    return it->second;
  };
  for (const engine::Tri& t : mesh.triangles) {
    std::vector<uint32_t> crossing;
    for (int i = 0; i < 3; ++i) {
      const uint32_t a = t[i], b = t[(i + 1) % 3];
      if ((mesh.positions[a].z > height) != (mesh.positions[b].z > height)) crossing.push_back(point(a, b));
    }
    if (crossing.size() == 2) s.border.emplace_back(crossing[0], crossing[1]);
  }
  return s;
}

double Random::canonical() {
  const double low = engine_(), high = engine_();
  const double r = (low + high * 4294967296.0) / 18446744073709551616.0;  // (low + high 2^32) / 2^64
  return r < 1.0 ? r : std::nextafter(1.0, 0.0);
}

double Random::uniform(double lo, double hi) { return canonical() * (hi - lo) + lo; }

double Random::normal(double mean, double sd) {
  double value;
  if (haveSaved_) {
    haveSaved_ = false;
    value = saved_;
  } else {
    double x, y, r2;
    do {
      x = 2.0 * canonical() - 1.0;
      y = 2.0 * canonical() - 1.0;
      r2 = x * x + y * y;
    } while (r2 > 1.0 || r2 == 0.0);
    const double scale = std::sqrt(-2.0 * std::log(r2) / r2);
    saved_ = x * scale;
    haveSaved_ = true;
    value = y * scale;
  }
  return value * sd + mean;
}

engine::Vec3 Random::vector(const std::function<double(Random&)>& component) {
  const double z = component(*this), y = component(*this), x = component(*this);
  return {x, y, z};
}

std::pair<engine::Vec3, engine::Vec3> Random::plane(const engine::Aabb& box, double lo, double hi) {
  const engine::Vec3 point = box.lo + vector([&](Random& r) { return r.uniform(lo, hi); }) * box.size();
  return {point, vector([](Random& r) { return r.normal(); })};
}

std::vector<std::pair<engine::Vec3, engine::Vec3>> propertyTestPlanes(const engine::Aabb& box, int count) {
  Random random(42);
  std::vector<std::pair<engine::Vec3, engine::Vec3>> planes;
  for (int i = 0; i < count; ++i) planes.push_back(random.plane(box, 0.1, 0.9));
  return planes;
}

engine::TriMesh benchSkullMesh() {
  return engine::extractIsosurface(engine::resampleTrilinear(engine::loadVolumeInput("skull-ct"), 330, 330, 330),
                                   {engine::kDefaultSkullIso, 2});
}

std::pair<engine::Vec3, engine::Vec3> benchCutPlane(const engine::TriMesh& mesh, bool smallPiece) {
  const engine::Aabb box = mesh.bounds();
  const engine::Vec3 size = box.size();
  const int axis = size.x >= size.y && size.x >= size.z ? 0 : (size.y >= size.z ? 1 : 2);
  engine::Vec3 normal(0.0), point = box.center();
  normal[axis] = 1.0, normal[(axis + 1) % 3] = 0.1, normal[(axis + 2) % 3] = 0.05;
  if (smallPiece) point[axis] = box.hi[axis] - 0.05 * size[axis];
  return {point, normal};
}

}  // namespace test
