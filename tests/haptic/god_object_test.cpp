#include "haptic/god_object.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>

#include "engine/default_data.h"
#include "engine/isosurface.h"
#include "test_shapes.h"

namespace {

using namespace haptic;

const engine::TriMesh& ctSkull() {
  static const engine::TriMesh mesh =
      engine::extractIsosurface(engine::loadVolumeInput("skull-ct"), {engine::kDefaultSkullIso, 2});
  return mesh;
}

TEST(GodObject, BoxFaceGivesASpringAlongTheNormal) {
  // Why exact: the box's top face is the plane z = 10; the proxy rests skin above it.
  const auto box = engine::FragmentGeometry::make(test::box({0.0, 0.0, 0.0}, {10.0, 10.0, 10.0}));
  const PosedModel f{nullptr, box.get(), Pose{}, 7};
  GodObject proxy({0.5, 1e-3});
  proxy.reset({5.0, 5.0, 15.0});
  EXPECT_EQ(glm::length(proxy.update({5.0, 5.0, 12.0}, &f, 1)), 0.0);  // free space: no force
  EXPECT_FALSE(proxy.inContact());
  const Vec3 force = proxy.update({5.0, 5.0, 8.0}, &f, 1);  // 2 mm into the box
  EXPECT_TRUE(proxy.inContact());
  EXPECT_EQ(proxy.contactFragment(), 7u);
  EXPECT_NEAR(proxy.proxy().z, 10.0 + 1e-3, 1e-9);
  EXPECT_NEAR(force.z, 0.5 * (2.0 + 1e-3), 1e-9);
  EXPECT_NEAR(std::abs(force.x) + std::abs(force.y), 0.0, 1e-9);
  // Sliding under the surface: the proxy follows along the face, the force stays normal.
  const Vec3 slid = proxy.update({7.0, 4.0, 8.0}, &f, 1);
  EXPECT_NEAR(proxy.proxy().x, 7.0, 1e-9);
  EXPECT_NEAR(proxy.proxy().y, 4.0, 1e-9);
  EXPECT_NEAR(slid.z, 0.5 * (2.0 + 1e-3), 1e-9);
  // Into the edge between the top (z = 10) and the side (y = 10): the proxy stays outside both.
  proxy.update({5.0, 9.0, 9.0}, &f, 1);
  const Vec3 corner = proxy.update({5.0, 11.0, 9.0}, &f, 1);
  EXPECT_TRUE(proxy.proxy().z >= 10.0 || proxy.proxy().y >= 10.0);
  EXPECT_GT(corner.z + corner.y, 0.0);
  // Back out: no contact, no force.
  EXPECT_EQ(glm::length(proxy.update({5.0, 5.0, 14.0}, &f, 1)), 0.0);
  EXPECT_FALSE(proxy.inContact());
}

TEST(GodObject, CtSkullProxyStaysOnTheSurfaceAndTheForceGrowsWithDepth) {
  const auto skull = engine::FragmentGeometry::make(ctSkull());
  const PosedModel f{nullptr, skull.get(), Pose{}, 1};
  const engine::Aabb box = skull->bounds();
  const Vec3 above{box.center().x, box.center().y, box.hi.z + 10.0};
  const auto hit = skull->tree().rayCast(above, {0.0, 0.0, -1.0});
  ASSERT_TRUE(hit.has_value());
  const Vec3 top = above + Vec3(0.0, 0.0, -hit->t);
  GodObject proxy({0.8, 1e-3});
  proxy.reset(above);
  double previous = 0.0;
  for (double depth = 0.25; depth <= 3.0; depth += 0.25) {
    const Vec3 device = top - Vec3(0.0, 0.0, depth);
    const Vec3 force = proxy.update(device, &f, 1);
    EXPECT_TRUE(proxy.inContact());
    EXPECT_LT(skull->tree().closestPoint(proxy.proxy())->distance, 0.01);  // on the surface
    EXPECT_FALSE(skull->tree().isInside(proxy.proxy()));
    EXPECT_GT(force.z, previous);  // pushes up, more the deeper
    previous = force.z;
  }
}

TEST(GodObject, AFastMoveThroughThinBoneStopsAtTheFirstSurface) {
  // One servo period from 10 mm above the vault to 60 mm below it: through the outer and inner tables
  // and into the cranial cavity. A nearest-point contact would pop out on the inner table; the proxy
  // must stay on the outer surface where the segment first met bone.
  const auto skull = engine::FragmentGeometry::make(ctSkull());
  const PosedModel f{nullptr, skull.get(), Pose{}, 1};
  const engine::Aabb box = skull->bounds();
  const Vec3 above{box.center().x, box.center().y, box.hi.z + 10.0};
  const Vec3 deep = above - Vec3(0.0, 0.0, 70.0);
  const auto first = skull->tree().rayCast(above, deep - above);
  ASSERT_TRUE(first.has_value());
  const Vec3 entry = above + (deep - above) * first->t;
  const auto second = skull->tree().rayCast(entry, deep - above, 1e-9);  // where the ray leaves the bone
  ASSERT_TRUE(second.has_value());
  const Vec3 exit = entry + (deep - above) * second->t;
  ASSERT_FALSE(skull->tree().isInside(deep)) << "the test wants the device point past the bone, in the cavity";
  GodObject proxy;
  proxy.reset(above);
  const Vec3 force = proxy.update(deep, &f, 1);
  EXPECT_TRUE(proxy.inContact());
  // On the outer surface (it may slide along it toward the device point's projection), not inside,
  // nearer the entry than the inner table.
  EXPECT_LT(skull->tree().closestPoint(proxy.proxy())->distance, 0.01);
  EXPECT_FALSE(skull->tree().isInside(proxy.proxy()));
  EXPECT_LT(glm::length(proxy.proxy() - entry), glm::length(proxy.proxy() - exit));
  EXPECT_GT(proxy.proxy().z, 0.5 * (entry.z + exit.z));
  EXPECT_GT(force.z, 0.0);
  // Keeps holding it there while the device stays deep, and lets go when it comes back up.
  for (int i = 0; i < 10; ++i) proxy.update(deep + Vec3(0.1 * i, 0.0, 0.0), &f, 1);
  EXPECT_GT(proxy.proxy().z, 0.5 * (entry.z + exit.z));
  EXPECT_FALSE(skull->tree().isInside(proxy.proxy()));
}

TEST(GodObject, TheProxyMovesWithTheTouchedFragment) {
  const auto box = engine::FragmentGeometry::make(test::box({0.0, 0.0, 0.0}, {10.0, 10.0, 10.0}));
  PosedModel f{nullptr, box.get(), Pose{}, 3};
  GodObject proxy;
  proxy.reset({5.0, 5.0, 15.0});
  proxy.update({5.0, 5.0, 9.0}, &f, 1);
  ASSERT_TRUE(proxy.inContact());
  f.pose = Pose::translationBy({0.0, 0.0, 1.0});  // the fragment rises 1 mm under the finger
  proxy.update({5.0, 5.0, 9.0}, &f, 1);
  EXPECT_NEAR(proxy.proxy().z, 11.0 + 1e-3, 1e-9);
}

}  // namespace
