#include "engine/scene.h"

#include <gtest/gtest.h>

#include "engine/error.h"
#include "engine/phantom.h"
#include "test_shapes.h"

namespace {

using namespace engine;

NewFragment boxFragment(const std::string& name, double size) {
  return NewFragment{name, "test", FragmentGeometry::make(test::box(Vec3(0.0), Vec3(size))), Pose{}, std::nullopt};
}

TEST(Scene, EveryOperationIsOneStepAndUndoRestoresEachEarlierStateExactly) {
  SnapshotChannel channel;
  Scene scene(&channel);
  std::vector<std::shared_ptr<const SceneSnapshot>> states{scene.snapshot()};
  const FragmentId a = scene.add(boxFragment("a", 1.0), "load a");
  states.push_back(scene.snapshot());
  const FragmentId b = scene.add(boxFragment("b", 2.0), "load b");
  states.push_back(scene.snapshot());
  scene.setPose(a, Pose::rotationAbout({0.5, 0.5, 0.5}, {0.0, 0.0, 1.0}, 30.0), "move a");
  states.push_back(scene.snapshot());
  scene.setColour(b, {1.0f, 0.0f, 0.0f}, "recolour b");
  states.push_back(scene.snapshot());
  scene.setVisible(a, false, "hide a");
  states.push_back(scene.snapshot());
  const std::vector<FragmentId> pieces = scene.replace(b, {boxFragment("b.1", 1.0), boxFragment("b.2", 0.5)}, "cut b");
  states.push_back(scene.snapshot());
  scene.remove(pieces[1], "delete b.2");
  states.push_back(scene.snapshot());
  scene.addAnnotation({"contour", {{0.0, 0.0, 0.0}, {1.0, 0.0, 0.0}}, false, {0.0f, 0.0f, 1.0f}}, "trace");
  states.push_back(scene.snapshot());

  EXPECT_EQ(scene.undoLabels().size(), 8u);
  EXPECT_EQ(scene.undoLabels()[5], "cut b");
  EXPECT_EQ(scene.current().fragments.size(), 2u);  // a and b.1
  EXPECT_EQ(channel.acquire(), scene.snapshot());   // every step was published
  // The cut's pieces take the cut fragment's place in the list.
  EXPECT_EQ(states[6]->fragments[1].name, "b.1");
  EXPECT_EQ(states[6]->fragments[2].name, "b.2");

  for (size_t i = states.size() - 1; i > 0; --i) {
    scene.undo();
    EXPECT_TRUE(scene.current().sameContent(*states[i - 1])) << "after undoing step " << i;
    EXPECT_GT(scene.current().version, states.back()->version);  // a new publication, not an old one
  }
  EXPECT_FALSE(scene.canUndo());
  scene.undo();  // nothing left: a no-op
  EXPECT_TRUE(scene.current().fragments.empty());
  for (size_t i = 1; i < states.size(); ++i) {
    scene.redo();
    EXPECT_TRUE(scene.current().sameContent(*states[i])) << "after redoing step " << i;
  }
  // A new step after an undo drops the redo branch.
  scene.undo();
  EXPECT_TRUE(scene.canRedo());
  scene.rename(a, "left maxilla", "rename");
  EXPECT_FALSE(scene.canRedo());
  EXPECT_EQ(scene.fragment(a).name, "left maxilla");
}

TEST(Scene, AFailedStepChangesNothing) {
  Scene scene;
  const FragmentId a = scene.add(boxFragment("a", 1.0), "load a");
  scene.add(boxFragment("b", 1.0), "load b");
  const auto before = scene.snapshot();
  const size_t steps = scene.undoLabels().size();
  EXPECT_THROW(scene.setPose(999, Pose{}, "move"), GeometryError);
  EXPECT_THROW(scene.remove(999, "delete"), GeometryError);
  EXPECT_THROW(scene.replace(a, {}, "cut"), GeometryError);
  EXPECT_THROW(scene.replace(999, {boxFragment("x", 1.0)}, "cut"), GeometryError);
  EXPECT_THROW(scene.rename(a, "b", "rename"), GeometryError);  // names stay unique
  EXPECT_THROW(scene.idOf("nothing"), GeometryError);
  EXPECT_THROW(scene.apply("edit", [](SceneSnapshot& d) {
    d.fragments.clear();
    throw GeometryError("refused");
  }), GeometryError);
  EXPECT_EQ(scene.snapshot(), before);  // the very same snapshot: nothing was published
  EXPECT_EQ(scene.undoLabels().size(), steps);
  // Ids are not used up by a failed step.
  const FragmentId c = scene.add(boxFragment("c", 1.0), "load c");
  EXPECT_EQ(c, 3u);
}

TEST(Scene, SelectionFollowsACutAndClearsOnDelete) {
  Scene scene;
  const FragmentId skull = scene.add({"phantom", "phantom", FragmentGeometry::make(skullPhantom()), Pose{}, {}}, "load");
  EXPECT_GT(scene.fragment(skull).geometry->volume(), 0.0);
  scene.select(skull);
  const auto ids = scene.replace(skull, {boxFragment("p1", 1.0), boxFragment("p2", 1.0)}, "cut");
  EXPECT_EQ(scene.selected(), ids[0]);
  // Fragments made by one step get distinct colours.
  EXPECT_NE(scene.fragment(ids[0]).colour, scene.fragment(ids[1]).colour);
  scene.remove(ids[0], "delete");
  EXPECT_EQ(scene.selected(), 0u);
}

}  // namespace
