// Landmarks in the glTF scene: named child nodes of their fragment's node with extras {fragment, kind},
// read back by tinygltf itself (a second reader), and by readSceneGltf into the fragments they lie on.
#include <gtest/gtest.h>

#define TINYGLTF_NO_INCLUDE_JSON
#define TINYGLTF_NO_INCLUDE_STB_IMAGE
#define TINYGLTF_NO_INCLUDE_STB_IMAGE_WRITE
#include <nlohmann/json.hpp>  // first: tiny_gltf.h needs it
#include <stb/stb_image.h>
#include <stb/stb_image_write.h>
#include <tiny_gltf.h>

#include "engine/phantom.h"
#include "engine/planning.h"
#include "engine/scene.h"
#include "engine/scene_io.h"
#include "test_shapes.h"
#include "test_support.h"

namespace {

using namespace engine;

TEST(SceneGltfLandmarks, AreNamedChildNodesWithFragmentAndKindAndComeBackOnTheirFragments) {
  Scene scene;
  const FragmentId skull = scene.add({"skull", "phantom", FragmentGeometry::make(skullPhantom()), {}, {}}, "load");
  const FragmentId box = scene.add({"plate", "test", FragmentGeometry::make(test::box(Vec3(200.0), Vec3(210.0))), {}, {}}, "load");
  const Pose pose = Pose::rotationAbout({1.0, 2.0, 3.0}, {0.0, 0.0, 1.0}, 30.0) * Pose::translationBy({4.0, 5.0, 6.0});
  scene.setPose(skull, pose, "move");
  scene.placeLandmark("Pog", pose.apply({0.0, 80.0, -40.0}), skull, "Pog");
  scene.placeLandmark("Go L", pose.apply({50.0, 20.0, -40.0}), skull, "Go L");
  scene.placeLandmark("screw", {205.0, 205.0, 215.0}, box, "screw");
  const std::string path = test::scratchDir("scene_gltf_landmarks") + "/scene.glb";
  writeSceneGltf(path, scene.current());

  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, path)) << err;
  struct Expected {
    const char* name;
    const char* fragment;
    const char* kind;
  };
  for (const Expected& e : {Expected{"Pog", "skull", "cephalometric"}, Expected{"Go L", "skull", "cephalometric"},
                            Expected{"screw", "plate", "custom"}}) {
    SCOPED_TRACE(e.name);
    const Landmark& l = *scene.current().findLandmark(e.name);
    int found = -1;
    for (size_t i = 0; i < model.nodes.size(); ++i)
      if (model.nodes[i].name == e.name) found = int(i);
    ASSERT_GE(found, 0);
    const tinygltf::Node& node = model.nodes[size_t(found)];
    EXPECT_LT(node.mesh, 0);
    ASSERT_EQ(node.translation.size(), 3u);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(node.translation[size_t(k)], l.local[k]);  // the local point, exactly
    ASSERT_TRUE(node.extras.IsObject());
    EXPECT_EQ(node.extras.Get("fragment").Get<std::string>(), e.fragment);
    EXPECT_EQ(node.extras.Get("kind").Get<std::string>(), e.kind);
    // A child of its fragment's node, so every viewer places it through the fragment's pose.
    int parent = -1;
    for (size_t i = 0; i < model.nodes.size(); ++i)
      for (int c : model.nodes[i].children)
        if (c == found) parent = int(i);
    ASSERT_GE(parent, 0);
    EXPECT_EQ(model.nodes[size_t(parent)].name, e.fragment);
  }

  // Read back by skullcut: each landmark on its fragment, at the same local point.
  const LoadedScene back = readSceneGltf(path);
  ASSERT_EQ(back.fragments.size(), 2u);
  ASSERT_EQ(back.fragments[0].landmarks.size(), 2u);
  ASSERT_EQ(back.fragments[1].landmarks.size(), 1u);
  EXPECT_EQ(back.fragments[1].landmarks[0].name, "screw");
  Scene again;
  again.replace(0, back.fragments, "load scene");
  for (const Landmark& l : scene.current().landmarks) {
    const Landmark* m = again.current().findLandmark(l.name);
    ASSERT_NE(m, nullptr) << l.name;
    EXPECT_EQ(m->local, l.local);
    EXPECT_LE(glm::length(*landmarkWorld(again.current(), *m) - *landmarkWorld(scene.current(), l)), 1e-9);
  }
}

}  // namespace
