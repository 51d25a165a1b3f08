#include "engine/pose.h"

#include <gtest/gtest.h>

namespace {

using engine::Pose;
using engine::Vec3;

void expectNear(const Vec3& a, const Vec3& b, double tol = 1e-12) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(Pose, RotationAboutACentreKeepsTheCentreFixed) {
  const Vec3 centre{10.0, -4.0, 2.5};
  const Pose p = Pose::rotationAbout(centre, {0.0, 0.0, 2.0}, 90.0);
  expectNear(p.apply(centre), centre);
  // A quarter turn about +z takes +x to +y (right-handed).
  expectNear(p.apply(centre + Vec3(3.0, 0.0, 0.0)), centre + Vec3(0.0, 3.0, 0.0));
}

TEST(Pose, CompositionAppliesRightToLeftAndInverseUndoes) {
  const Pose a = Pose::rotationAbout({1.0, 2.0, 3.0}, {1.0, 1.0, 0.0}, 37.0);
  const Pose b = Pose::translationBy({5.0, -1.0, 0.25}) * Pose::rotationAbout({0.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, -80.0);
  const Vec3 x{0.3, -7.0, 11.0};
  expectNear((a * b).apply(x), a.apply(b.apply(x)));
  expectNear(a.inverse().apply(a.apply(x)), x);
  expectNear((b * b.inverse()).apply(x), x);
  // The matrix agrees with apply().
  const glm::dvec4 m = (a * b).matrix() * glm::dvec4(x, 1.0);
  expectNear(Vec3(m), (a * b).apply(x));
}

TEST(Pose, IdentityTransformLeavesTheMeshBitForBit) {
  engine::TriMesh mesh;
  mesh.positions = {{0.1, 0.2, 0.3}, {1.0 / 3.0, 0.0, 0.0}, {0.0, 1.0, 0.0}};
  mesh.triangles = {{0, 1, 2}};
  EXPECT_TRUE(Pose{}.isIdentity());
  EXPECT_EQ(engine::transformed(mesh, Pose{}), mesh);
  EXPECT_NE(engine::transformed(mesh, Pose::translationBy({1e-9, 0.0, 0.0})), mesh);
}

}  // namespace
