#include "haptic/surface_samples.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "engine/aabb_tree.h"
#include "engine/default_data.h"
#include "engine/isosurface.h"
#include "engine/mesh_measures.h"
#include "test_shapes.h"

namespace {

using namespace haptic;

const engine::TriMesh& ctSkull() {
  static const engine::TriMesh mesh =
      engine::extractIsosurface(engine::loadVolumeInput("skull-ct"), {engine::kDefaultSkullIso, 2});
  return mesh;
}

// Largest distance from any of the points to the nearest of the first k (how well a prefix covers).
double coverage(const std::vector<SurfaceSample>& s, size_t k) {
  double worst = 0.0;
  for (const SurfaceSample& p : s) {
    double best = 1e300;
    for (size_t i = 0; i < k; ++i) best = std::min(best, glm::length(p.point - s[i].point));
    worst = std::max(worst, best);
  }
  return worst;
}

TEST(SurfaceSamples, AreaWeightedOnABox) {
  // Faces of 10 x 20 x 40 mm: the z faces hold 200 mm^2 each, the x faces 800, the y faces 400 (of 2800).
  const engine::TriMesh box = test::box({0.0, 0.0, 0.0}, {10.0, 20.0, 40.0});
  const auto s = surfaceSamples(box, 2800, 5);
  ASSERT_GT(s.size(), 2400u);
  ASSERT_LE(s.size(), 2800u);
  size_t onX = 0, onY = 0, onZ = 0;
  for (const SurfaceSample& p : s) {
    if (std::abs(p.normal.x) > 0.9) ++onX;
    if (std::abs(p.normal.y) > 0.9) ++onY;
    if (std::abs(p.normal.z) > 0.9) ++onZ;
  }
  const double n = double(s.size());
  EXPECT_NEAR(onX / n, 1600.0 / 2800.0, 0.05);
  EXPECT_NEAR(onY / n, 800.0 / 2800.0, 0.05);
  EXPECT_NEAR(onZ / n, 400.0 / 2800.0, 0.05);
}

TEST(SurfaceSamples, CtSkullSamplesLieOnTheSurfaceSpreadEvenlyAndEveryPrefixCovers) {
  const engine::TriMesh& skull = ctSkull();
  const engine::AabbTree tree(skull);
  const auto s = surfaceSamples(skull, 2000, 1);
  ASSERT_GE(s.size(), 1800u);
  ASSERT_LE(s.size(), 2000u);
  for (const SurfaceSample& p : s) {
    ASSERT_LT(tree.closestPoint(p.point)->distance, 1e-9);
    ASSERT_NEAR(glm::length(p.normal), 1.0, 1e-9);
  }
  // Poisson-disk-like: no two samples much closer than the mean spacing (random points would have
  // many pairs almost on top of each other).
  const double spacing = std::sqrt(engine::surfaceArea(skull) / double(s.size()));
  std::vector<double> nearest;
  for (size_t i = 0; i < s.size(); ++i) {
    double best = 1e300;
    for (size_t j = 0; j < s.size(); ++j)
      if (i != j) best = std::min(best, glm::length(s[i].point - s[j].point));
    nearest.push_back(best);
  }
  std::sort(nearest.begin(), nearest.end());
  std::printf("spacing %.2f mm, nearest neighbour 1%% %.2f median %.2f\n", spacing, nearest[nearest.size() / 100],
              nearest[nearest.size() / 2]);
  EXPECT_GT(nearest[nearest.size() / 100], 0.15 * spacing);
  // A prefix of 100 covers the whole skull about as well as 100 evenly spread points can.
  const double c100 = coverage(s, 100), c500 = coverage(s, 500);
  const double spacing100 = std::sqrt(engine::surfaceArea(skull) / 100.0);
  std::printf("coverage of the first 100: %.1f mm (spacing %.1f), first 500: %.1f mm\n", c100, spacing100, c500);
  EXPECT_LT(c100, 2.0 * spacing100);
  EXPECT_LT(c500, c100);
  // Deterministic for a seed.
  const auto again = surfaceSamples(skull, 2000, 1);
  ASSERT_EQ(again.size(), s.size());
  EXPECT_EQ(again[17].point, s[17].point);
}

}  // namespace
