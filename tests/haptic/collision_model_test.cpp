#include "haptic/collision_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <random>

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

TEST(CollisionModel, SignedDistanceOfASphereFromTheTreeAndFromAWarmWalk) {
  const auto model = CollisionModel::build(engine::FragmentGeometry::make(test::icosphere(4, 20.0)));
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-30.0, 30.0);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p{u(rng), u(rng), u(rng)};
    uint32_t warm = kNoTriangle;
    CollisionModel::SignedClosest c;
    ASSERT_TRUE(model->closest(p, warm, 1e300, false, c));
    // The mesh's chords lie within 0.04 mm inside the sphere of radius 20 (level 4).
    EXPECT_NEAR(c.distance, glm::length(p) - 20.0, 0.05) << i;
    if (glm::length(p) > 20.0) {  // the mesh lies inside its sphere
      EXPECT_GT(c.distance, 0.0) << i;
    }
    if (glm::length(p) < 19.95) {
      EXPECT_LT(c.distance, 0.0) << i;
    }
    EXPECT_EQ(warm, c.triangle);
    // Moved a little, the walk from the last triangle finds the same as a fresh tree query.
    const Vec3 q = p + Vec3(0.05, -0.03, 0.02);
    CollisionModel::SignedClosest walked, fresh;
    uint32_t none = kNoTriangle;
    ASSERT_TRUE(model->closest(q, warm, 1e300, false, walked));
    ASSERT_TRUE(model->closest(q, none, 1e300, false, fresh));
    // Near the surface (the contact regime) a local minimum is the global one; deep inside, the nearest
    // face can jump across the body, which verify = true catches.
    if (std::abs(fresh.distance) < 5.0) {
      EXPECT_NEAR(walked.distance, fresh.distance, 1e-5) << i;  // the walk compares in float
    }
    uint32_t again = walked.triangle;
    CollisionModel::SignedClosest verified;
    ASSERT_TRUE(model->closest(q + Vec3(0.0, 0.0, 0.04), again, 1e300, true, verified));
    uint32_t none2 = kNoTriangle;
    ASSERT_TRUE(model->closest(q + Vec3(0.0, 0.0, 0.04), none2, 1e300, false, fresh));
    EXPECT_NEAR(verified.distance, fresh.distance, 1e-5) << i;
  }
}

TEST(CollisionModel, CtSkullPseudoNormalSignMatchesRayParityNearTheSurface) {
  const auto geometry = engine::FragmentGeometry::make(ctSkull());
  const auto model = CollisionModel::build(geometry);
  const engine::TriMesh& skull = geometry->mesh();
  std::mt19937 rng(5);
  std::uniform_int_distribution<size_t> vertex(0, skull.nVertices() - 1);
  std::normal_distribution<double> n(0.0, 0.7);
  int inside = 0, mismatches = 0, walkMisses = 0;
  for (int i = 0; i < 3000; ++i) {
    // Near vertices and edges, where a face normal alone gets the sign wrong.
    const Vec3 p = skull.positions[vertex(rng)] + Vec3(n(rng), n(rng), n(rng));
    uint32_t warm = kNoTriangle;
    CollisionModel::SignedClosest c;
    ASSERT_TRUE(model->closest(p, warm, 1e300, false, c));
    const bool parity = geometry->tree().isInside(p);
    if (parity) ++inside;
    if ((c.distance < 0.0) != parity && std::abs(c.distance) > 1e-9) ++mismatches;
    EXPECT_NEAR(std::abs(c.distance), geometry->tree().closestPoint(p)->distance, 1e-4);  // float corners
    // verify = true makes the warm walk exact even from a far triangle.
    uint32_t far = uint32_t((i * 7919) % skull.nTriangles());
    CollisionModel::SignedClosest v;
    ASSERT_TRUE(model->closest(p, far, 1e300, true, v));
    if (std::abs(v.distance - c.distance) > 1e-5) ++walkMisses;
  }
  EXPECT_GT(inside, 500);
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(walkMisses, 0);
  EXPECT_GE(model->samples().size(), 4000u);
}

}  // namespace
