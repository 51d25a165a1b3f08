// CGAL as the referee: our info (volume, borders, components, closedness) against CGAL's own
// measures on real libcgal-demo meshes, and CGAL's self-intersection test on our isosurfaces.
// The only translation unit of engine_cgal_tests that includes CGAL's mesh headers.
#include <gtest/gtest.h>

#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>

#include "engine/default_data.h"
#include "engine/isosurface.h"
#include "engine/mesh_io.h"
#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"
#include "engine/phantom.h"
#include "engine/volume_io.h"
#include "cgal_support.h"
#include "test_support.h"

using SurfaceMesh = test::CgalMesh;
namespace PMP = CGAL::Polygon_mesh_processing;
using namespace engine;
using test::toCgal;

namespace {

size_t cgalBorderEdges(const SurfaceMesh& sm) {
  size_t n = 0;
  for (auto e : sm.edges()) n += sm.is_border(e);
  return n;
}

size_t cgalComponents(SurfaceMesh sm) {
  auto fcc = sm.add_property_map<SurfaceMesh::Face_index, std::size_t>("f:cc").first;
  return PMP::connected_components(sm, fcc);
}

}  // namespace

TEST(MeshMeasuresCgal, ClosedRealMeshesAgreeWithCgal) {
  size_t n = 0;
  for (const std::string& path : test::closedMeshPaths()) {
    SCOPED_TRACE(test::meshName(path));
    const TriMesh m = readMesh(path);
    const SurfaceMesh sm = toCgal(m);
    const MeshInfo info = meshInfo(m);
    std::printf("%-22s %7zu triangles  volume %.9g\n", test::meshName(path).c_str(), info.triangles, info.volume);
    EXPECT_TRUE(CGAL::is_closed(sm));
    EXPECT_EQ(info.closed, CGAL::is_closed(sm));
    EXPECT_TRUE(PMP::is_outward_oriented(sm));
    EXPECT_NEAR(info.volume, PMP::volume(sm), 1e-9 * std::abs(info.volume));
    EXPECT_NEAR(info.area, PMP::area(sm), 1e-9 * info.area);
    EXPECT_EQ(info.boundaryEdges, cgalBorderEdges(sm));
    EXPECT_EQ(info.components, cgalComponents(sm));
    ++n;
  }
  EXPECT_GE(n, 20u);
}

TEST(MeshMeasuresCgal, OpenRealMeshesAgreeWithCgal) {
  for (const std::string& path : test::openMeshPaths()) {
    SCOPED_TRACE(test::meshName(path));
    const TriMesh m = readMesh(path);
    const SurfaceMesh sm = toCgal(m);
    const MeshInfo info = meshInfo(m);
    EXPECT_FALSE(info.closed);
    EXPECT_FALSE(CGAL::is_closed(sm));
    EXPECT_EQ(info.boundaryEdges, cgalBorderEdges(sm));
    EXPECT_EQ(info.components, cgalComponents(sm));
    EXPECT_NEAR(info.area, PMP::area(sm), 1e-9 * info.area);
  }
}

TEST(MeshMeasuresCgal, RepairedOrientationIsOutwardForCgal) {
  for (const std::string& path : test::inconsistentlyOrientedMeshPaths()) {
    SCOPED_TRACE(test::meshName(path));
    TriMesh m = readMesh(path);
    ASSERT_TRUE(orientOutward(m).orientable);
    const SurfaceMesh sm = toCgal(m);
    EXPECT_TRUE(CGAL::is_closed(sm));
    EXPECT_TRUE(PMP::is_outward_oriented(sm));
    EXPECT_NEAR(signedVolume(m), PMP::volume(sm), 1e-9 * std::abs(PMP::volume(sm)));
  }
}

TEST(MeshMeasuresCgal, IsosurfacesHaveNoSelfIntersection) {
  const Volume ct = readVolume(test::skullCtPath());
  struct Case {
    const char* name;
    TriMesh mesh;
  };
  std::vector<Case> cases;
  cases.push_back({"skull_2.9.inr at iso 2.9", extractIsosurface(ct, {kDefaultSkullIso, 2})});
  cases.push_back({"default skull (x2 upsampled)", defaultSkullMesh()});
  cases.push_back({"phantom at 2 mm", skullPhantom({2.0})});
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const SurfaceMesh sm = toCgal(c.mesh);
    EXPECT_TRUE(CGAL::is_closed(sm));
    EXPECT_TRUE(PMP::is_outward_oriented(sm));
    std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs;
    PMP::self_intersections(sm, std::back_inserter(pairs));
    EXPECT_EQ(pairs.size(), 0u) << c.name;
    EXPECT_FALSE(PMP::does_self_intersect(sm));
  }
}
