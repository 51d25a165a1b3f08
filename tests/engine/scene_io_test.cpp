#include "engine/scene_io.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/error.h"
#include "engine/mesh_io.h"
#include "engine/mesh_measures.h"
#include "engine/phantom.h"
#include "test_shapes.h"
#include "test_support.h"

namespace {

using namespace engine;

TEST(SceneGltf, FragmentsComeBackWithTheirPosesNamesColoursAndVisibility) {
  Scene scene;
  const FragmentId a = scene.add({"phantom", "phantom", FragmentGeometry::make(skullPhantom()), {}, {}}, "load");
  const FragmentId b = scene.add({"box", "test", FragmentGeometry::make(test::box(Vec3(0.0), Vec3(3.0))), {}, {}}, "load");
  // Poses with awkward numbers: they must come back exactly, not just closely.
  scene.setPose(a, Pose::rotationAbout({1.0 / 3.0, 2.0, 7.0}, {0.3, -0.2, 1.0}, 23.456789) * Pose::translationBy({0.1, 0.2, 0.3}), "move");
  scene.setPose(b, Pose::translationBy({-12.5, 1e-7, 3.0}), "move");
  scene.setColour(b, {0.25f, 0.5f, 0.75f}, "colour");
  scene.setVisible(b, false, "hide");
  const std::string path = test::scratchDir("scene_gltf") + "/scene.glb";
  writeSceneGltf(path, scene.current(), R"({"skullcut": {"plan": {"steps": []}, "note": "é"}})");

  const LoadedScene back = readSceneGltf(path);
  ASSERT_EQ(back.fragments.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const FragmentState& was = scene.current().fragments[i];
    const NewFragment& now = back.fragments[i];
    SCOPED_TRACE(was.name);
    EXPECT_EQ(now.name, was.name);
    EXPECT_EQ(now.origin, was.origin);
    EXPECT_EQ(now.pose.translation, was.pose.translation);
    const double dot = glm::dot(now.pose.rotation, glm::normalize(was.pose.rotation));
    EXPECT_NEAR(std::abs(dot), 1.0, 1e-15);
    ASSERT_TRUE(now.colour.has_value());
    EXPECT_EQ(*now.colour, was.colour);
    EXPECT_EQ(now.visible, was.visible);
    // Positions as float: the volume agrees to float precision; triangles are all there.
    EXPECT_EQ(now.geometry->mesh().nTriangles(), was.geometry->mesh().nTriangles());
    EXPECT_NEAR(now.geometry->volume(), was.geometry->volume(), 1e-5 * was.geometry->volume());
  }
  const nlohmann::json extras = nlohmann::json::parse(back.extrasJson);
  EXPECT_EQ(extras.at("skullcut").at("note"), "é") << back.extrasJson;
  EXPECT_TRUE(extras.at("skullcut").at("plan").at("steps").is_array()) << back.extrasJson;
}

TEST(SceneGltf, CreasesSplitNormalsSoABoxKeepsFlatFaces) {
  SceneSnapshot s;
  FragmentState f;
  f.id = 1;
  f.name = "box";
  f.geometry = FragmentGeometry::make(test::box(Vec3(0.0), Vec3(1.0)));
  s.fragments.push_back(f);
  const std::string path = test::scratchDir("scene_gltf_box") + "/box.gltf";
  writeSceneGltf(path, s);
  // Read as a plain mesh: every corner of the box splits into its three faces' vertices (8 x 3).
  const TriMesh m = readMesh(path);
  EXPECT_EQ(m.nVertices(), 24u);
  EXPECT_EQ(m.nTriangles(), 12u);
}

TEST(SceneGltf, RefusesWhatIsNotAScene) {
  const std::string dir = test::scratchDir("scene_gltf_bad");
  EXPECT_THROW(readSceneGltf(dir + "/missing.glb"), IoError);
  EXPECT_THROW(writeSceneGltf(dir + "/scene.stl", SceneSnapshot{}), IoError);
  writeSceneGltf(dir + "/empty.glb", SceneSnapshot{});
  EXPECT_THROW(readSceneGltf(dir + "/empty.glb"), IoError);
  EXPECT_THROW(writeSceneGltf(dir + "/x.glb", SceneSnapshot{}, "{not json"), IoError);
}

TEST(SceneGltf, AnyMeshFileIsASceneOfOneFragment) {
  const LoadedScene s = loadSceneInput(test::cgalDataDir() + "/meshes/elephant.off");
  ASSERT_EQ(s.fragments.size(), 1u);
  EXPECT_EQ(s.fragments[0].name, "elephant");
  EXPECT_GT(s.fragments[0].geometry->mesh().nTriangles(), 1000u);
}

}  // namespace
