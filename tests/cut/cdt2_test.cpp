// The constrained Delaunay triangulation both cuts use (cut/src/common/cdt2.h): nesting levels with a
// hole, constraints as edges, and the refusals (coincident points, crossing constraints).
#include "../../cut/src/common/cdt2.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <vector>

namespace {

double area(const std::vector<std::array<double, 2>>& xy, const std::array<uint32_t, 3>& t) {
  const auto &a = xy[t[0]], &b = xy[t[1]], &c = xy[t[2]];
  return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}

}  // namespace

TEST(Cdt2, ASquareWithASquareHoleNestsAtLevelsOneAndTwo) {
  // why: the outer square (side 4) is crossed once from outside, the hole (side 2) twice: the ring
  // between them (area 16 - 4 = 12) is odd, the hole (4) even, and every triangle is counter-clockwise.
  const std::vector<std::array<double, 2>> xy = {{0, 0}, {4, 0}, {4, 4}, {0, 4}, {1, 1}, {3, 1}, {3, 3}, {1, 3}};
  cut::common::Cdt2 cdt;
  ASSERT_TRUE(cdt.insertAll(xy));
  for (uint32_t i = 0; i < 4; ++i) {
    ASSERT_TRUE(cdt.insertConstraint(i, (i + 1) % 4));
    ASSERT_TRUE(cdt.insertConstraint(4 + i, 4 + (i + 1) % 4));
  }
  EXPECT_TRUE(cdt.isConstrainedEdge(0, 1));
  EXPECT_FALSE(cdt.isConstrainedEdge(0, 4));
  double ring = 0, hole = 0;
  for (const auto& [t, nesting] : cdt.trianglesWithNesting()) {
    EXPECT_GT(area(xy, t), 0);
    EXPECT_TRUE(nesting == 1 || nesting == 2) << nesting;
    (nesting == 1 ? ring : hole) += area(xy, t);
  }
  EXPECT_DOUBLE_EQ(ring, 12.0);
  EXPECT_DOUBLE_EQ(hole, 4.0);
}

TEST(Cdt2, PointsInsertedOneByOneKeepTheirIds) {
  cut::common::Cdt2 cdt;
  EXPECT_TRUE(cdt.insert(40, 0, 0));
  EXPECT_TRUE(cdt.insert(7, 1, 0));
  EXPECT_TRUE(cdt.insert(99, 0, 1));
  EXPECT_TRUE(cdt.insert(7, 1, 0));   // the same id again: already there
  EXPECT_FALSE(cdt.insert(5, 0, 0));  // another id at a point already there
  const auto triangles = cdt.trianglesWithNesting();
  ASSERT_EQ(triangles.size(), 1u);
  std::array<uint32_t, 3> ids = triangles[0].first;
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::array<uint32_t, 3>{7, 40, 99}));
  EXPECT_EQ(triangles[0].second, 0);  // no constraint: reached from the outside without crossing one
}

TEST(Cdt2, CrossingConstraintsAndCoincidentPointsAreRefused) {
  cut::common::Cdt2 cdt;
  ASSERT_TRUE(cdt.insertAll({{0, 0}, {2, 2}, {2, 0}, {0, 2}}));
  ASSERT_TRUE(cdt.insertConstraint(0, 1));
  EXPECT_FALSE(cdt.insertConstraint(2, 3));  // the two diagonals of the square cross
  cut::common::Cdt2 same;
  EXPECT_FALSE(same.insertAll({{0, 0}, {1, 0}, {0, 0}}));
}
