// Volume, area, edge and angle statistics, and the info summary.
#include "engine/mesh_measures.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>

using namespace engine;

namespace {

TriMesh unitCube(Vec3 offset = Vec3(0.0)) {
  TriMesh m;
  for (int c = 0; c < 8; ++c) m.positions.push_back(offset + Vec3(c & 1, c >> 1 & 1, c >> 2 & 1));
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

}  // namespace

TEST(MeshMeasures, UnitCube) {
  const MeshInfo info = meshInfo(unitCube());
  EXPECT_EQ(info.vertices, 8u);
  EXPECT_EQ(info.triangles, 12u);
  EXPECT_EQ(info.components, 1u);
  EXPECT_TRUE(info.closed);
  EXPECT_TRUE(info.oriented);
  EXPECT_DOUBLE_EQ(info.volume, 1.0);
  EXPECT_DOUBLE_EQ(info.area, 6.0);
  EXPECT_DOUBLE_EQ(info.edges.min, 1.0);
  EXPECT_DOUBLE_EQ(info.edges.max, std::sqrt(2.0));  // why: the face diagonals
  EXPECT_NEAR(info.minAngleDeg, 45.0, 1e-12);         // why: right isosceles triangles
  EXPECT_EQ(info.degenerateTriangles, 0u);
}

TEST(MeshMeasures, VolumeStaysExactFarFromTheOrigin) {
  // why: compensated summation keeps 1 mm^3 to 1e-9 even 1 m away from the origin.
  EXPECT_NEAR(signedVolume(unitCube(Vec3(1000.0, -2000.0, 500.0))), 1.0, 1e-9);
}

TEST(MeshMeasures, VolumesOfPartsAddUp) {
  // Split the cube's volume into two closed halves along x = 0.5 by hand: each half is a box.
  TriMesh a = unitCube(), b = unitCube();
  for (Vec3& p : a.positions) p.x *= 0.5;
  for (Vec3& p : b.positions) p.x = 0.5 + 0.5 * p.x;
  EXPECT_NEAR(signedVolume(a) + signedVolume(b), signedVolume(unitCube()), 1e-15);
}

TEST(MeshMeasures, DegenerateTrianglesAreCounted) {
  TriMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}, {0, 0, 3}, {0, 1, 3}};  // collinear, repeated vertex, fine
  EXPECT_EQ(nDegenerateTriangles(m), 2u);
  EXPECT_EQ(nDegenerateTriangles(m, 0.6), 3u);  // why: the fine one has area 0.5
}

TEST(MeshMeasures, JsonHasTheKeysOfDesign) {
  const auto j = nlohmann::json::parse(toJson(meshInfo(unitCube())));
  for (const char* key : {"vertices", "triangles", "components", "boundary_edges", "non_manifold_edges", "closed",
                          "oriented", "volume", "area", "min_edge", "median_edge", "min_angle_deg", "bbox"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["triangles"], 12);
  EXPECT_EQ(j["bbox"]["size"][0], 1.0);
}
