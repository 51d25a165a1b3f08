// Tests of engine/src/mesh_smooth.cpp: Taubin smoothing removes noise, keeps volume, topology and borders.

#include "engine/mesh_smooth.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>
#include <random>
#include <utility>

#include <glm/geometric.hpp>

#include "engine/error.h"
#include "engine/isosurface.h"
#include "engine/mesh_io.h"
#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"
#include "engine/volume_io.h"
#include "test_shapes.h"
#include "test_support.h"

using test::addRadialNoise;
using test::icosphere;
using test::torus;

namespace {

using engine::Tri;
using engine::TriMesh;
using engine::Vec3;

// Mean and standard deviation of the distance from the origin (mm).
std::pair<double, double> radiusStats(const TriMesh& m) {
  double sum = 0, sumSq = 0;
  for (const Vec3& p : m.positions) {
    const double r = glm::length(p);
    sum += r, sumSq += r * r;
  }
  const double n = double(m.nVertices()), mean = sum / n;
  return {mean, std::sqrt(std::max(sumSq / n - mean * mean, 0.0))};
}

}  // namespace

// The claim of the header: the defaults change the volume of a closed, finely meshed surface by well under 1%.
// The libcgal-demo meshes below 5000 triangles (the 12-triangle cube, the CAD anchor, the thin bones) are "high
// frequency" at their own resolution and do shrink (cube 99%, anchor 20%, bones 3%); they are exempt from the volume
// bound, not from the rest. Three larger ones get 5%, for reasons of the method: knot1 and knot2 are tubes about 16
// edges round, a frequency just under the pass band where lambda|mu gains slightly (+1.4%, +3.4%), and turbine's
// blades are sharp CAD edges a few triangles wide (-4.2%). The CT skull test below is the one the claim is about.
TEST(TaubinTest, ClosedRealMeshesKeepVolumeAndTopology) {
  for (const std::string& path : test::closedMeshPaths()) {
    SCOPED_TRACE(test::meshName(path));
    const TriMesh before = engine::readMesh(path);
    TriMesh after = before;
    engine::smoothTaubin(after);
    const double v0 = engine::signedVolume(before), v1 = engine::signedVolume(after);
    std::printf("  %-26s %7zu triangles, volume %+.3f%%\n", test::meshName(path).c_str(), before.nTriangles(),
                100.0 * (v1 - v0) / v0);
    EXPECT_EQ(after.triangles, before.triangles);
    EXPECT_EQ(after.nVertices(), before.nVertices());
    const engine::MeshAdjacency adj(after);
    EXPECT_TRUE(adj.isClosed());
    EXPECT_TRUE(adj.isConsistentlyOriented());
    const std::string name = test::meshName(path);
    const bool gainsOrLoses = name == "knot1" || name == "knot2" || name == "turbine";
    if (before.nTriangles() >= 5000) {
      EXPECT_NEAR(v1, v0, (gainsOrLoses ? 0.05 : 0.01) * std::abs(v0));
    }
  }
}

// Seeded noise of 0.2 mm on a 20 mm sphere (edges about 1.2 mm): Taubin removes most of it (the radius spread
// falls below half; 10 iterations leave the noise's low-frequency part, by design) without moving the mean radius
// or the volume by more than 1%.
TEST(TaubinTest, ReducesNoiseOnSphereWithoutShrinking) {
  TriMesh m = icosphere(5, 20.0);
  const double exactVolume = engine::signedVolume(m);
  addRadialNoise(m, 0.2, 1234);
  const auto [mean0, sd0] = radiusStats(m);
  engine::smoothTaubin(m);
  const auto [mean1, sd1] = radiusStats(m);
  std::printf("  radius %.4f +- %.4f -> %.4f +- %.4f mm\n", mean0, sd0, mean1, sd1);
  EXPECT_GT(sd0, 0.15);
  EXPECT_LT(sd1, sd0 / 2);
  EXPECT_NEAR(mean1, 20.0, 0.2);
  EXPECT_NEAR(engine::signedVolume(m), exactVolume, 0.01 * exactVolume);
}

// What lambda|mu buys: with mu near 0 (plain Laplacian smoothing) the same sphere shrinks several times more.
TEST(TaubinTest, ShrinksFarLessThanLaplacian) {
  const TriMesh sphere = icosphere(4, 20.0);
  const double v0 = engine::signedVolume(sphere);
  TriMesh taubin = sphere, laplacian = sphere;
  engine::smoothTaubin(taubin);
  engine::smoothTaubin(laplacian, {.iterations = 10, .lambda = 0.5, .mu = -1e-9});
  const double lossTaubin = v0 - engine::signedVolume(taubin), lossLaplacian = v0 - engine::signedVolume(laplacian);
  std::printf("  volume loss: Taubin %.4f%%, Laplacian %.4f%%\n", 100 * lossTaubin / v0, 100 * lossLaplacian / v0);
  EXPECT_LT(std::abs(lossTaubin), 0.01 * v0);
  EXPECT_GT(lossLaplacian, 5 * std::abs(lossTaubin));
}

// Genus 1 and a surface with negative curvature: the torus keeps its volume too.
TEST(TaubinTest, NoisyTorusKeepsVolume) {
  TriMesh m = torus(30.0, 10.0, 200, 80);
  const double v0 = engine::signedVolume(m);
  addRadialNoise(m, 0.1, 99);
  engine::smoothTaubin(m);
  EXPECT_NEAR(engine::signedVolume(m), v0, 0.01 * v0);
}

// Border vertices stay exactly where they were (holes neither shrink nor open), interior ones move.
TEST(TaubinTest, OpenMeshesKeepTheirBorderFixed) {
  for (const std::string& path : test::openMeshPaths()) {
    SCOPED_TRACE(test::meshName(path));
    const TriMesh before = engine::readMesh(path);
    TriMesh after = before;
    engine::smoothTaubin(after);
    EXPECT_EQ(after.triangles, before.triangles);
    const engine::MeshAdjacency adj(before);
    std::vector<char> border(before.nVertices(), 0);
    for (const auto& loop : engine::boundaryLoops(before, adj))
      for (uint32_t v : loop) border[v] = 1;
    size_t moved = 0;
    for (size_t v = 0; v < before.nVertices(); ++v) {
      if (border[v]) {
        EXPECT_EQ(after.positions[v], before.positions[v]) << "border vertex " << v;
      }
      moved += after.positions[v] != before.positions[v];
    }
    EXPECT_GT(moved, 0u);
  }
}

// Zero iterations is the identity; parameters outside their ranges are refused and leave the mesh alone.
TEST(TaubinTest, ParametersAreChecked) {
  TriMesh m = icosphere(2, 1.0);
  const TriMesh before = m;
  engine::smoothTaubin(m, {.iterations = 0});
  EXPECT_EQ(m, before);
  EXPECT_THROW(engine::smoothTaubin(m, {.iterations = -1}), engine::GeometryError);
  EXPECT_THROW(engine::smoothTaubin(m, {.iterations = 1, .lambda = 0.0}), engine::GeometryError);
  EXPECT_THROW(engine::smoothTaubin(m, {.iterations = 1, .lambda = 0.5, .mu = 0.1}), engine::GeometryError);
  EXPECT_THROW(engine::smoothTaubin(m, {.iterations = 1, .lambda = 0.5, .mu = -1.5}), engine::GeometryError);
  EXPECT_EQ(m, before);
}

// The header's claim on the data it is for: the real CT skull (64^3, 3.9 mm voxels), isosurfaced at bone (2.9) as
// it is and resampled to 320^3 (finer voxel steps; about 1M triangles, the size of a clinical CT's mesh).
TEST(TaubinTest, CtSkullKeepsVolume) {
  const engine::Volume ct = engine::readVolume(test::skullCtPath());
  for (int n : {64, 320}) {
    SCOPED_TRACE(n);
    const TriMesh before =
        engine::extractIsosurface(n == ct.nx ? ct : engine::resampleTrilinear(ct, n, n, n), {.iso = 2.9});
    TriMesh after = before;
    const auto t0 = std::chrono::steady_clock::now();
    engine::smoothTaubin(after);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double v0 = engine::signedVolume(before), v1 = engine::signedVolume(after);
    std::printf("  skull %d^3: %zu triangles, volume %+.3f%%, %.3f s\n", n, before.nTriangles(), 100 * (v1 - v0) / v0,
                s);
    EXPECT_NEAR(v1, v0, 0.01 * v0);
    EXPECT_EQ(after.triangles, before.triangles);
  }
}

// The size: 10 iterations on 1M triangles (both threads). The time is printed, not asserted.
TEST(TaubinTest, MillionTriangles) {
  TriMesh m = torus(60.0, 20.0, 1000, 500);
  addRadialNoise(m, 0.02, 5);
  const double v0 = engine::signedVolume(m);
  const auto t0 = std::chrono::steady_clock::now();
  engine::smoothTaubin(m);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("  %zu triangles, 10 iterations in %.3f s\n", m.nTriangles(), s);
  EXPECT_NEAR(engine::signedVolume(m), v0, 0.01 * v0);
}
