// Tests of engine/src/slice_stack.cpp: a sphere phantom scanned with a 20-degree gantry tilt meshes to a
// sphere; the plan of a stack orders, checks and names its gaps.

#include "engine/slice_stack.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <string>
#include <vector>

#include "engine/aabb_tree.h"
#include "engine/dicom_volume.h"
#include "engine/dicom_write.h"
#include "engine/error.h"
#include "engine/isosurface.h"
#include "test_support.h"

namespace {

constexpr double kRadius = 14.0;  // mm
constexpr double kEdge = 1.5;     // half width of the phantom's linear edge, mm
const engine::Vec3 kCentre(3.0, -2.0, 40.0);

// HU of the phantom at p: 1000 inside, -1000 outside, linear across 2 kEdge, 0 on the sphere.
float phantomHu(const engine::Vec3& p) {
  const double d = glm::length(p - kCentre) - kRadius;
  return float(std::round(-1000.0 * std::clamp(d / kEdge, -1.0, 1.0)));
}

// Hausdorff distance between a mesh and the true sphere: the farthest vertex from the sphere, and the
// farthest of 2000 points spread over the sphere from the mesh.
double hausdorffToSphere(const engine::TriMesh& mesh) {
  double worst = 0.0;
  for (const engine::Vec3& p : mesh.positions) worst = std::max(worst, std::abs(glm::length(p - kCentre) - kRadius));
  const engine::AabbTree tree(mesh);
  const int n = 2000;
  for (int i = 0; i < n; ++i) {  // a Fibonacci spiral: even cover of the sphere
    const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - z * z), phi = i * M_PI * (3.0 - std::sqrt(5.0));
    const engine::Vec3 p = kCentre + kRadius * engine::Vec3(r * std::cos(phi), r * std::sin(phi), z);
    worst = std::max(worst, tree.closestPoint(p)->distance);
  }
  return worst;
}

}  // namespace

// A gantry tilted by 20 degrees: each image plane is tilted about the x axis, and the table moves along z,
// so slice k's first pixel is at origin + k * 1 mm along z, not along the planes' normal. The reader must
// resample the sheared slices in patient space; dropping the tilt (the old reader) would shear the sphere by
// tan(20 deg) * 28 mm = 10 mm across its height.
TEST(SliceStack, TwentyDegreeGantryTiltMeshesToASphere) {
  const double tilt = 20.0 * M_PI / 180.0;
  const engine::Vec3 row(1, 0, 0), column(0, std::cos(tilt), std::sin(tilt));
  engine::Volume slices;
  slices.nx = 48;
  slices.ny = 48;
  slices.nz = 44;
  slices.spacing = {0.9, 0.9, 1.0};
  engine::DicomWriteOptions o;
  o.rowCosine = row;
  o.columnCosine = column;
  o.description = "Head tilted 20";
  const engine::Vec3 first = kCentre - engine::Vec3(21.6, 21.6 * std::cos(tilt), 21.6 * std::sin(tilt) + 22.0);
  for (int k = 0; k < slices.nz; ++k) o.slicePositions.push_back(first + engine::Vec3(0, 0, 1.0 * k));
  for (int k = 0; k < slices.nz; ++k) {
    for (int j = 0; j < slices.ny; ++j) {
      for (int i = 0; i < slices.nx; ++i) {
        const engine::Vec3 p = o.slicePositions[size_t(k)] + i * 0.9 * row + j * 0.9 * column;
        slices.values.push_back(phantomHu(p));
      }
    }
  }
  const std::string dir = test::scratchDir("slice_stack_tilt");
  engine::writeDicomSeries(slices, dir, o);

  const engine::DicomVolume v = engine::readDicomVolume(dir);
  ASSERT_EQ(v.warnings.size(), 1u);
  std::printf("%s\n", v.warnings[0].c_str());
  EXPECT_NE(v.warnings[0].find("20 degree gantry tilt"), std::string::npos);
  EXPECT_NEAR(v.series.tiltDeg, 20.0, 1e-3);
  // World-aligned: x keeps 0.9 mm, y takes the rows' 0.9 mm, z the planes' distance 1 mm * cos(20 deg).
  EXPECT_NEAR(v.volume.spacing.x, 0.9, 1e-9);
  EXPECT_NEAR(v.volume.spacing.y, 0.9, 1e-9);
  EXPECT_NEAR(v.volume.spacing.z, std::cos(tilt), 1e-6);
  const engine::TriMesh mesh = engine::extractIsosurface(v.volume, {0.0, 2});
  const double h = hausdorffToSphere(mesh);
  const double halfVoxel = 0.5 * std::min({v.volume.spacing.x, v.volume.spacing.y, v.volume.spacing.z});
  std::printf("tilted sphere: %zu triangles, Hausdorff to the true sphere %.3f mm (half a voxel %.3f mm)\n",
              mesh.nTriangles(), h, halfVoxel);
  EXPECT_LT(h, halfVoxel);

  // The tilt dropped, as the reader did before: slices stacked 1 mm apart along their own normal.
  engine::Volume dropped = slices;
  dropped.origin = first;
  const double sheared = hausdorffToSphere(engine::extractIsosurface(dropped, {0.0, 2}));
  std::printf("the same slices with the tilt dropped: Hausdorff %.2f mm\n", sheared);
  EXPECT_GT(sheared, 3.0);

  // Tilted and missing the slice through the sphere's centre: interpolated, then resampled; still a sphere.
  const std::string gappy = test::scratchDir("slice_stack_tilt_gap");
  engine::Volume without = slices;
  without.nz = slices.nz - 1;
  const size_t perSlice = size_t(slices.nx) * size_t(slices.ny);
  without.values.erase(without.values.begin() + ptrdiff_t(22 * perSlice),
                       without.values.begin() + ptrdiff_t(23 * perSlice));
  engine::DicomWriteOptions g = o;
  g.slicePositions.erase(g.slicePositions.begin() + 22);
  engine::writeDicomSeries(without, gappy, g);
  const engine::DicomVolume w = engine::readDicomVolume(gappy);
  ASSERT_EQ(w.warnings.size(), 2u);
  EXPECT_NE(w.warnings[0].find("1 missing slice(s) interpolated"), std::string::npos) << w.warnings[0];
  EXPECT_EQ(w.volume.nz, v.volume.nz);
  const double hGap = hausdorffToSphere(engine::extractIsosurface(w.volume, {0.0, 2}));
  std::printf("tilted sphere missing its middle slice: Hausdorff %.3f mm\n", hGap);
  EXPECT_LT(hGap, halfVoxel);
}

// A stack drifting sideways as it goes is sheared, and its step keeps the drift.
TEST(SliceStack, ADriftingStackIsShearedAndItsStepKeepsTheDrift) {
  engine::SliceGeometry g;
  g.columns = g.rows = 2;
  const double t = std::tan(20.0 * M_PI / 180.0);
  for (int k = 0; k < 10; ++k) {
    g.positions.push_back({0.0, t * k, double(k)});
    g.names.push_back(std::string("s").append(std::to_string(k)));
  }
  const engine::SlicePlan plan = engine::planSlices("tilt", g);
  EXPECT_TRUE(plan.sheared);
  EXPECT_NEAR(plan.tiltDeg, 20.0, 1e-9);
  EXPECT_NEAR(plan.step.y, t, 1e-12);  // the step keeps the sideways drift
  EXPECT_TRUE(plan.warnings.empty());
}

TEST(SliceStack, PlanOrdersSlicesAndNamesGaps) {
  engine::SliceGeometry g;
  g.columns = g.rows = 4;
  for (double z : {5.0, 1.0, 3.0, 2.0, 0.0}) {  // shuffled, with 4.0 missing
    g.positions.push_back({0.0, 0.0, z});
    g.names.push_back(std::string("z").append(std::to_string(int(z))));
  }
  const engine::SlicePlan plan = engine::planSlices("gaps", g);
  EXPECT_EQ(plan.order, (std::vector<size_t>{4, 1, 3, 2, 0}));
  ASSERT_EQ(plan.lower.size(), 6u);
  EXPECT_DOUBLE_EQ(plan.weight[4], 0.5);  // z = 4 halfway between z3 and z5
  ASSERT_EQ(plan.warnings.size(), 1u);
  EXPECT_NE(plan.warnings[0].find("between slices z3 and z5"), std::string::npos) << plan.warnings[0];
  EXPECT_FALSE(plan.sheared);

  g.positions[0].z = 6.5;  // a 3.5 mm gap over a 1 mm spacing
  try {
    engine::planSlices("gaps", g);
    ADD_FAILURE() << "a gap of 3.5 spacings was interpolated";
  } catch (const engine::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("a gap of 3.5 mm between slices z3 and z5"), std::string::npos) << e.what();
  }
  g.positions[0].z = 3.0;  // two slices at z = 3
  EXPECT_THROW(engine::planSlices("gaps", g), engine::IoError);
  g.positions[0] = {0.4, 0.0, 5.0};  // off the line through the others by 0.4 mm, 0.4 pixel
  try {
    engine::planSlices("gaps", g);
    ADD_FAILURE() << "a slice off the line was accepted";
  } catch (const engine::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("off the line"), std::string::npos) << e.what();
  }
}
