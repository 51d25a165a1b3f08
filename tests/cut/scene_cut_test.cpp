#include "cut/scene_cut.h"

#include <gtest/gtest.h>

#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"
#include "engine/phantom.h"
#include "test_shapes.h"

namespace {

using namespace engine;

bool closedManifold(const TriMesh& m) {
  const MeshAdjacency adj(m);
  return adj.nBoundaryEdges() == 0 && adj.nNonManifoldEdges() == 0 && adj.nInconsistentEdges() == 0;
}

TEST(SceneCut, APosedFragmentIsCutByAWorldPlaneInOneUndoableStep) {
  Scene scene;
  const TriMesh phantom = skullPhantom();
  const Aabb box = phantom.bounds();
  // Move the phantom away and turn it, so a wrong frame would miss it or cut elsewhere.
  const Pose pose =
      Pose::translationBy({200.0, -50.0, 10.0}) * Pose::rotationAbout(box.center(), {0.0, 1.0, 0.0}, 90.0);
  const FragmentId skull = scene.add({"skull", "phantom", FragmentGeometry::make(phantom), pose, {}}, "load");
  const auto before = scene.snapshot();
  // A horizontal world plane through the posed phantom's centre.
  const Vec3 centre = pose.apply(box.center());
  const cut::Plane world{centre + Vec3(0.0, 0.0, 5.0), {0.0, 0.0, 1.0}};
  const cut::SceneCutResult r = cut::cutFragmentByPlane(scene, skull, world, {0.05}, cut::PieceGrouping::BySide);
  ASSERT_EQ(r.fragments.size(), 2u);
  const FragmentState& above = scene.fragment(r.fragments[0]);
  const FragmentState& below = scene.fragment(r.fragments[1]);
  EXPECT_EQ(above.name, "skull.above");
  EXPECT_EQ(below.name, "skull.below");
  EXPECT_EQ(above.pose, pose);  // pieces stay where the fragment was
  EXPECT_TRUE(closedManifold(above.geometry->mesh()));
  EXPECT_TRUE(closedManifold(below.geometry->mesh()));
  const double v0 = signedVolume(phantom);
  EXPECT_NEAR(above.geometry->volume() + below.geometry->volume(), v0, 1e-9 * v0);
  // Every vertex of the above piece is above the world plane (within rho) once posed.
  for (const Vec3& p : above.geometry->mesh().positions)
    ASSERT_GE(glm::dot(above.pose.apply(p) - world.point, world.normal), -0.05 - 1e-9);
  scene.undo();
  EXPECT_TRUE(scene.current().sameContent(*before));
  scene.redo();
  EXPECT_EQ(scene.current().fragments.size(), 2u);
}

TEST(SceneCut, ARefusedCutLeavesTheSceneAsItWas) {
  Scene scene;
  const FragmentId id =
      scene.add({"box", "test", FragmentGeometry::make(test::box(Vec3(0.0), Vec3(10.0))), Pose{}, {}}, "load");
  const auto before = scene.snapshot();
  EXPECT_THROW(cut::cutFragmentByPlane(scene, id, {{0.0, 0.0, 50.0}, {0.0, 0.0, 1.0}}), cut::CutError);  // misses
  EXPECT_THROW(cut::cutFragmentByPlane(scene, 77, {{0.0, 0.0, 5.0}, {0.0, 0.0, 1.0}}), GeometryError);
  EXPECT_EQ(scene.snapshot(), before);
  EXPECT_EQ(scene.undoLabels().size(), 1u);
}

TEST(SceneCut, SeparatePiecesGetUniqueNamesAcrossRepeatedCuts) {
  Scene scene;
  // Two boxes in one mesh: a plane through both gives two pieces on each side.
  TriMesh two = test::box(Vec3(0.0), Vec3(1.0));
  const TriMesh other = test::box(Vec3(2.0, 0.0, 0.0), Vec3(3.0, 1.0, 1.0));
  for (const Tri& t : other.triangles) two.triangles.push_back({t[0] + 8, t[1] + 8, t[2] + 8});
  two.positions.insert(two.positions.end(), other.positions.begin(), other.positions.end());
  const FragmentId id = scene.add({"pair", "test", FragmentGeometry::make(two), Pose{}, {}}, "load");
  const auto r = cut::cutFragmentByPlane(scene, id, {{0.0, 0.0, 0.5}, {0.0, 0.0, 1.0}});
  ASSERT_EQ(r.fragments.size(), 4u);
  EXPECT_EQ(scene.fragment(r.fragments[0]).name, "pair.above.1");
  EXPECT_EQ(scene.fragment(r.fragments[3]).name, "pair.below.2");
  // Cutting pair.above.1 again makes pair.above.1.above and .below: no clash with the existing names.
  const auto again = cut::cutFragmentByPlane(scene, r.fragments[0], {{0.0, 0.0, 0.75}, {0.0, 0.0, 1.0}});
  ASSERT_EQ(again.fragments.size(), 2u);
  EXPECT_EQ(scene.fragment(again.fragments[0]).name, "pair.above.1.above");
  EXPECT_EQ(scene.current().fragments.size(), 5u);
  EXPECT_EQ(cut::uniqueFragmentName(scene.current(), "pair.below.1"), "pair.below.1.2");
}

// The scene's fragments keep one cut target each, with their geometry's tree, so a second cut of the
// same fragment does not rebuild adjacency and components; a target never outlives its geometry.
TEST(SceneCut, EachGeometryKeepsOneCutTargetWithItsTree) {
  std::shared_ptr<const FragmentGeometry> geometry = FragmentGeometry::make(test::box(Vec3(0.0), Vec3(2.0)));
  std::shared_ptr<const cut::CutTarget> first = cut::cutTargetFor(geometry);
  EXPECT_EQ(cut::cutTargetFor(geometry), first);
  EXPECT_EQ(first->tree(), &geometry->tree());
  EXPECT_EQ(&first->mesh(), &geometry->mesh());
  const std::shared_ptr<const FragmentGeometry> other = FragmentGeometry::make(test::box(Vec3(0.0), Vec3(3.0)));
  EXPECT_NE(cut::cutTargetFor(other), first);
  // A new geometry at the address of one that has gone gets a target of its own.
  std::weak_ptr<const cut::CutTarget> old = first;
  first.reset();
  geometry.reset();
  const std::shared_ptr<const FragmentGeometry> again = FragmentGeometry::make(test::box(Vec3(0.0), Vec3(4.0)));
  const std::shared_ptr<const cut::CutTarget> fresh = cut::cutTargetFor(again);
  EXPECT_EQ(&fresh->mesh(), &again->mesh());
  EXPECT_NEAR(fresh->volume(), 64.0, 1e-12);
  EXPECT_TRUE(old.expired());  // the gone geometry's target was dropped, not kept
}

}  // namespace
