// The procedural skull phantom: one closed solid with two tables 4 to 8 mm apart, orbits and a jaw.
#include "engine/phantom.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <glm/geometric.hpp>

#include "engine/aabb_tree.h"
#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"

using namespace engine;

TEST(Phantom, IsOneClosedOutwardSolidOfSkullSize) {
  const TriMesh m = skullPhantom({2.0});
  const MeshInfo info = meshInfo(m);
  EXPECT_TRUE(info.closed);
  EXPECT_TRUE(info.oriented);
  EXPECT_EQ(info.nonManifoldVertices, 0u);
  EXPECT_EQ(info.degenerateTriangles, 0u);
  EXPECT_EQ(info.components, 1u);  // why: the rami join the jaw to the cranial base
  EXPECT_GT(info.volume, 0.0);
  EXPECT_NEAR(info.bbox.size().x, 140.0, 2.0);  // why: the cranium's semi-axis is 70 mm
  EXPECT_NEAR(info.bbox.size().y, 180.0, 2.0);
  // why: the shell's outer and inner surfaces are two spheres (chi 4); the first of the three openings
  // (two orbits, the foramen magnum) joins them into one (chi 2), the other two add a handle each,
  // and the jaw arch with its two rami closes one more loop: chi = 2 - 2 * 3 = -4.
  const long euler = long(info.vertices) - long(info.triangles / 2);  // V - E + F with E = 3F / 2
  EXPECT_EQ(euler, -4);
}

TEST(Phantom, VaultHasTwoTablesFourToEightMillimetresApart) {
  const TriMesh m = skullPhantom({1.0});
  const AabbTree tree(m);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI), up(0.3, 0.9);
  double thinnest = 1e9, thickest = 0;
  for (int i = 0; i < 100; ++i) {
    const double a = angle(rng), z = up(rng), s = std::sqrt(1 - z * z);
    const Vec3 d(s * std::cos(a), s * std::sin(a), z);
    // From the centre outward: the inner table, then the outer table.
    const auto inner = tree.rayCast(Vec3(0.0), d);
    ASSERT_TRUE(inner);
    const auto outer = tree.rayCast(Vec3(0.0), d, inner->t + 1e-6);
    ASSERT_TRUE(outer);
    EXPECT_FALSE(tree.rayCast(Vec3(0.0), d, outer->t + 1e-6));
    thinnest = std::min(thinnest, outer->t - inner->t);
    thickest = std::max(thickest, outer->t - inner->t);
  }
  // why: radial distance between the tables is at least the normal thickness (4 mm) and, on the
  // elongated ellipsoid, up to a little more than the largest normal thickness (8 mm).
  EXPECT_GT(thinnest, 3.8);
  EXPECT_LT(thickest, 9.5);
  EXPECT_GT(thickest - thinnest, 2.0);  // the thickness does vary
}

TEST(Phantom, OrbitsOpenTheFaceAndTheJawIsBone) {
  EXPECT_LT(phantomBoneValue(Vec3(28.0, 88.0, -5.0)), 0.0);   // inside an orbit: air
  EXPECT_GT(phantomBoneValue(Vec3(0.0, 82.0, 25.0)), 0.0);    // the forehead: bone
  EXPECT_GT(phantomBoneValue(Vec3(0.0, 25.0 + 42.0, -78.0)), 0.0);  // the chin
  EXPECT_LT(phantomBoneValue(Vec3(0.0, 0.0, 0.0)), 0.0);      // the cranial cavity
}
