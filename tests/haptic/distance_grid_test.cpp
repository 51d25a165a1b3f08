#include "haptic/distance_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <random>

#include "engine/aabb_tree.h"
#include "engine/default_data.h"
#include "engine/isosurface.h"
#include "engine/mesh_io.h"
#include "test_shapes.h"
#include "test_support.h"

namespace {

using namespace haptic;

// The real CT skull meshed at its own resolution (about 38k triangles): closed and manifold.
const engine::TriMesh& ctSkull() {
  static const engine::TriMesh mesh =
      engine::extractIsosurface(engine::loadVolumeInput("skull-ct"), {engine::kDefaultSkullIso, 2});
  return mesh;
}

// Exact signed distance by the tree and ray parity (slow; for checking only).
double referenceDistance(const engine::AabbTree& tree, const Vec3& p) {
  const double d = tree.closestPoint(p)->distance;
  return tree.isInside(p) ? -d : d;
}

TEST(DistanceGrid, SphereValuesAreTheDistanceWithinTheErrorBound) {
  const engine::TriMesh sphere = test::icosphere(4, 20.0);
  const auto grid = DistanceGrid::build(sphere, {0.8, 3, 2});
  const engine::AabbTree tree(sphere);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-26.0, 26.0);
  double worst = 0.0;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 p{u(rng), u(rng), u(rng)};
    const double d = referenceDistance(tree, p), g = grid->value(p);
    if (d > grid->errorBound()) {
      EXPECT_GT(g, 0.0) << i;
    }
    if (d < -grid->errorBound()) {
      EXPECT_LT(g, 0.0) << i;
    }
    if (std::abs(d) < grid->band() - grid->errorBound()) {
      EXPECT_LE(std::abs(g - d), grid->errorBound()) << i;
      worst = std::max(worst, std::abs(g - d));
    }
  }
  // Trilinear interpolation of a smooth distance is far better than the Lipschitz bound.
  EXPECT_LT(worst, 0.25 * grid->errorBound());
  // Far outside the grid the value still says "outside".
  EXPECT_GT(grid->value({500.0, 0.0, 0.0}), 400.0);
  EXPECT_GT(grid->value({NAN, 0.0, 0.0}), 1e20);
}

TEST(DistanceGrid, CtSkullSignAgreesWithRayParityAndTheScreenNeverHidesBone) {
  const engine::TriMesh& skull = ctSkull();
  const auto grid = DistanceGrid::build(skull);
  const engine::AabbTree tree(skull);
  std::printf("ct skull: %zu triangles, grid %dx%dx%d, voxel %.2f mm, band %.2f mm, %.1f MB\n", skull.nTriangles(),
              grid->nx(), grid->ny(), grid->nz(), grid->voxel(), grid->band(), grid->bytes() / 1e6);
  // Points near the surface (where signs are hard), from surface vertices moved along random directions.
  std::mt19937 rng(11);
  std::uniform_int_distribution<size_t> vertex(0, skull.nVertices() - 1);
  std::normal_distribution<double> n(0.0, 2.0);
  int checked = 0, exactChecked = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p = skull.positions[vertex(rng)] + Vec3(n(rng), n(rng), n(rng));
    const double d = referenceDistance(tree, p), g = grid->value(p);
    if (g > grid->errorBound()) {
      EXPECT_GT(d, 0.0) << "the screen called a point in bone outside, " << i;
      ++checked;
    }
    if (std::abs(d) < grid->band() - grid->errorBound()) {
      EXPECT_LE(std::abs(g - d), grid->errorBound() + 1e-9) << i;
      ++exactChecked;
    }
  }
  EXPECT_GT(checked, 150);
  EXPECT_GT(exactChecked, 1000);
}

// The real closed meshes of libcgal-demo (test_support.h), up to 60k triangles to keep the test short:
// wherever the grid is sure (|value| > errorBound), its sign is the ray-parity answer.
TEST(DistanceGrid, ClosedLibraryMeshesSignAgreesWithRayParity) {
  int meshes = 0;
  for (const std::string& path : test::closedMeshPaths()) {
    const engine::TriMesh mesh = engine::readMesh(path);
    if (mesh.nTriangles() > 60000) continue;
    const auto grid = DistanceGrid::build(mesh);
    const engine::AabbTree tree(mesh);
    const engine::Aabb box = mesh.bounds();
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int sure = 0, wrong = 0;
    for (int i = 0; i < 300; ++i) {
      const Vec3 p = box.lo - 0.1 * box.size() + 1.2 * box.size() * Vec3(u(rng), u(rng), u(rng));
      const double g = grid->value(p);
      if (std::abs(g) <= grid->errorBound()) continue;
      ++sure;
      if ((g < 0.0) != tree.isInside(p)) ++wrong;
    }
    std::printf("%-22s %7zu triangles, voxel %.4g, %d sure points, %d wrong\n", test::meshName(path).c_str(),
                mesh.nTriangles(), grid->voxel(), sure, wrong);
    EXPECT_EQ(wrong, 0) << test::meshName(path);
    EXPECT_GT(sure, 100) << test::meshName(path);
    ++meshes;
  }
  EXPECT_GT(meshes, 10);
}

}  // namespace
