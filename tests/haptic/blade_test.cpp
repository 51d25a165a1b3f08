#include "haptic/blade.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "engine/default_data.h"
#include "engine/isosurface.h"

namespace {

using namespace haptic;

const std::shared_ptr<const CollisionModel>& skullModel() {
  static const auto model = CollisionModel::build(engine::FragmentGeometry::make(
      engine::extractIsosurface(engine::loadVolumeInput("skull-ct"), {engine::kDefaultSkullIso, 2})));
  return model;
}

// The vault's top point (from above) and the outward normal there.
Vec3 vaultTop() {
  const auto& g = skullModel()->geometry();
  const engine::Aabb box = g.bounds();
  const Vec3 from{box.center().x, box.center().y, box.hi.z + 10.0};
  return from + Vec3(0.0, 0.0, -g.tree().rayCast(from, {0.0, 0.0, -1.0})->t);
}

TEST(Blade, InsideBoneTheForceOpposesTheVelocityAndOutsideThereIsNone) {
  const PosedModel skull{skullModel().get(), &skullModel()->geometry(), Pose{}, 4};
  BladeParams params;
  params.viscosity = 0.004;
  Blade blade(params);
  const Vec3 start = vaultTop() - Vec3(0.0, 0.0, 1.0);  // 1 mm into the outer table
  const Vec3 velocity{20.0, 5.0, 0.0};                  // [mm/s]
  Blade::Step s;
  int inside = 0;
  for (int k = 0; k < 200; ++k) {
    s = blade.update(start + velocity * (0.001 * k), 0.001, &skull, 1);
    if (s.inside) {
      ++inside;
      EXPECT_LE(glm::dot(s.force, velocity), 0.0) << k;  // never pushes along the motion
    }
  }
  ASSERT_GT(inside, 150) << "the path should stay in the bone of the vault";
  ASSERT_TRUE(s.inside);
  // After the filter settles (time constant 4 ms), F = -b v.
  EXPECT_LT(glm::length(s.force + params.viscosity * velocity), 0.01 * glm::length(params.viscosity * velocity));
  EXPECT_EQ(s.fragment, 4u);
  // Faster means more force: viscosity, not friction.
  Blade fast(params);
  for (int k = 0; k < 100; ++k) s = fast.update(start + 2.0 * velocity * (0.001 * k), 0.001, &skull, 1);
  ASSERT_TRUE(s.inside);
  EXPECT_NEAR(glm::length(s.force), 2.0 * params.viscosity * glm::length(velocity), 0.02 * glm::length(s.force));
  // Above the skull: no force, nothing recorded.
  Blade air(params);
  for (int k = 0; k < 50; ++k)
    s = air.update(vaultTop() + Vec3(0.0, 0.0, 10.0) + velocity * (0.001 * k), 0.001, &skull, 1);
  EXPECT_FALSE(s.inside);
  EXPECT_FALSE(s.record);
  EXPECT_EQ(glm::length(s.force), 0.0);
}

TEST(Blade, TheTipPathIsRecordedOnTheSurfaceAtTheGivenSpacing) {
  const PosedModel skull{skullModel().get(), &skullModel()->geometry(), Pose{}, 4};
  BladeParams params;
  params.pathSpacing = 0.5;
  Blade blade(params);
  const Vec3 start = vaultTop() - Vec3(0.0, 0.0, 0.5);
  std::vector<Vec3> path;
  for (int k = 0; k < 1000; ++k) {
    const Blade::Step s = blade.update(start + Vec3(0.02 * k, 0.0, 0.0), 0.001, &skull, 1);  // 20 mm/s for 1 s
    if (s.record) path.push_back(s.pathPoint);
  }
  // 20 mm traced at 0.5 mm spacing: about 40 points, each on the surface and spaced at least 0.5 mm.
  ASSERT_GT(path.size(), 25u);
  ASSERT_LT(path.size(), 50u);
  for (size_t i = 0; i < path.size(); ++i) {
    EXPECT_LT(skullModel()->geometry().tree().closestPoint(path[i])->distance, 1e-4);
    if (i > 0) {
      EXPECT_GE(glm::length(path[i] - path[i - 1]), 0.5 - 1e-9);
    }
  }
}

}  // namespace
