// The contour cut's sampling stages (paper, section 3.3.4) called on their own, on hand-made fine
// contours: Douglas-Peucker keeps the anchors and what lies farther than upsilon; coincident nodes merge.
#include <gtest/gtest.h>

#include <vector>

#include "../../cut/src/contour/contour_state.h"

using cut::contour::FineContour;
using cut::contour::Gap;
using cut::contour::Node;
using cut::contour::NodeKind;
using engine::Vec3;

namespace {

Node inside(double x, double y) { return {NodeKind::Inside, 0, 0, Vec3(x, y, 0), 0, cut::contour::kNone}; }
Node crossing(double x, double y) { return {NodeKind::Edge, 1, 2, Vec3(x, y, 0), 0, cut::contour::kNone}; }

}  // namespace

TEST(ContourStages, DouglasPeuckerKeepsTheEndsAndWhatLiesFartherThanUpsilon) {
  // why: an open line along x with one point 0.3 off it (more than upsilon = 0.25) and one 0.1 off
  // (less): the ends and the far point stay, the near one and the points on the line go.
  const std::vector<Node> fine = {inside(0, 0), inside(1, 0),   inside(2, 0.3),
                                  inside(3, 0), inside(4, 0.1), inside(5, 0)};
  const std::vector<uint8_t> keep = cut::contour::douglasPeucker(fine, false, 0.25);
  EXPECT_EQ(keep, (std::vector<uint8_t>{1, 0, 1, 0, 0, 1}));
}

TEST(ContourStages, DouglasPeuckerAlwaysKeepsCrossings) {
  // why: crossings (intersection points) are anchors whatever their distance to the chord.
  const std::vector<Node> fine = {inside(0, 0), crossing(1, 0), inside(2, 0), crossing(3, 0), inside(4, 0)};
  EXPECT_EQ(cut::contour::douglasPeucker(fine, false, 0.25), (std::vector<uint8_t>{1, 1, 0, 1, 1}));
}

TEST(ContourStages, AClosedContourKeepsThreePointsOrIsRefused) {
  // why: a closed square of side 1 keeps at least three corners even with upsilon larger than it.
  const std::vector<Node> square = {inside(0, 0), inside(1, 0), inside(1, 1), inside(0, 1)};
  const std::vector<uint8_t> keep = cut::contour::douglasPeucker(square, true, 5.0);
  EXPECT_GE(std::count(keep.begin(), keep.end(), uint8_t(1)), 3);
  // Two points only: no third one to keep.
  EXPECT_THROW(cut::contour::douglasPeucker({inside(0, 0), inside(1, 0)}, true, 0.25), cut::CutError);
}

TEST(ContourStages, CoincidentNodesMergeIntoTheCrossing) {
  // why: a traced point lying on the edge it crosses (1e-6 from the crossing, below 1e-4 tau) is one node:
  // the crossing stays, and the gap between them goes.
  FineContour fine;
  fine.nodes = {inside(0, 0), crossing(1, 0), inside(1 + 1e-6, 0), inside(2, 0)};
  fine.gaps = {Gap{10, false}, Gap{11, false}, Gap{12, false}};
  cut::contour::mergeCoincidentNodes(fine, false, 0.25);
  ASSERT_EQ(fine.nodes.size(), 3u);
  EXPECT_EQ(fine.nodes[1].kind, NodeKind::Edge);
  ASSERT_EQ(fine.gaps.size(), 2u);
  EXPECT_EQ(fine.gaps[0].triangle, 10u);
  EXPECT_EQ(fine.gaps[1].triangle, 12u);
}

TEST(ContourStages, AClosedContourStartsAtACrossing) {
  FineContour fine;
  fine.nodes = {inside(0, 0), inside(1, 0), crossing(1, 1), inside(0, 1)};
  fine.gaps = {Gap{0, false}, Gap{1, false}, Gap{2, false}, Gap{3, false}};
  cut::contour::startAtCrossing(fine);
  EXPECT_EQ(fine.nodes[0].kind, NodeKind::Edge);
  EXPECT_EQ(fine.gaps[0].triangle, 2u);  // gaps follow their nodes
}
