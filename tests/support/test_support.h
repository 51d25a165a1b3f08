#pragma once
// Shared by the tests and benchmarks: where the real data lives, the real meshes in categories, and
// a real mesh's section as a planar cut makes it.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "engine/mesh.h"

// A test that cannot run here (a missing OSMesa, Xvfb or data package) skips, the VTK way, so a
// developer's machine without them still runs the rest. Under SKULLCUT_NO_SKIP (set by CI, which
// installs every dependency) the skip is a failure, so a missing dependency cannot pass as a pass.
// Use as GTEST_SKIP(): `SKULLCUT_SKIP() << "needs xvfb-run";`.
#define SKULLCUT_SKIP()                                                                        \
  return ::testing::internal::AssertHelper(::test::skipsFail() ? ::testing::TestPartResult::kFatalFailure \
                                                               : ::testing::TestPartResult::kSkip,      \
                                           __FILE__, __LINE__,                                          \
                                           ::test::skipsFail() ? "skipped, and SKULLCUT_NO_SKIP is set" \
                                                               : "Skipped") = ::testing::Message()

namespace test {

inline bool skipsFail() {
  const char* v = std::getenv("SKULLCUT_NO_SKIP");
  return v != nullptr && *v != '\0' && std::string(v) != "0";
}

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

// Random numbers that are the same with every standard library: std::mt19937 is specified bit for bit,
// but the distributions are not. uniform() and normal() are this file's own transforms of it (the
// canonical double from two 32-bit draws, Marsaglia's polar method); they happen to give what
// libstdc++'s uniform_real_distribution and normal_distribution give, so the cuts chosen did not change.
class Random {
 public:
  explicit Random(uint32_t seed) : engine_(seed) {}
  double canonical();                  // uniform in [0, 1)
  double uniform(double lo, double hi);  // uniform in [lo, hi)
  double normal(double mean = 0.0, double sd = 1.0);
  // A vector of three draws, z first, then y, then x: the order in which the planes the tests name
  // were drawn.
  engine::Vec3 vector(const std::function<double(Random&)>& component);
  // A plane (point, normal) through box: the point uniform in fractions lo to hi of each side, the
  // normal of standard normal components.
  std::pair<engine::Vec3, engine::Vec3> plane(const engine::Aabb& box, double lo, double hi);

 private:
  std::mt19937 engine_;
  double saved_ = 0.0;  // the polar method makes two normal numbers at a time
  bool haveSaved_ = false;
};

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
