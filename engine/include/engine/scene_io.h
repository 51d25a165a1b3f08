#pragma once
// The scene as a glTF 2.0 review file: one node per fragment with its pose (rotation, translation),
// name and a material in its colour; meshes with normals (split at creases, so caps stay flat);
// the plan and each cut's report in asset.extras. Read back, a file skullcut wrote gives the same
// fragments with the same poses, names, colours and visibility (positions as float, as glTF stores them).
// Landmarks are child nodes of their fragment's node (translation: the point in the fragment's frame;
// extras: {"fragment": name, "kind": "cephalometric" or "custom"}), so any glTF viewer shows them; they
// are read back into their fragments' NewFragment::landmarks.

#include <string>
#include <vector>

#include "engine/scene.h"

namespace engine {

// extrasJson: a JSON object stored as asset.extras (e.g. {"skullcut": {"plan": ..., "reports": [...]}}).
// Hidden fragments are written too, marked {"visible": false} in their node's extras.
std::string sceneToGltf(const SceneSnapshot& scene, bool binary, const std::string& extrasJson = "");
void writeSceneGltf(const std::string& path, const SceneSnapshot& scene, const std::string& extrasJson = "");

struct LoadedScene {
  std::vector<NewFragment> fragments;
  std::string extrasJson;     // asset.extras, "" when none
};
// A glTF file: one fragment per node with a mesh. Throws IoError for a missing or malformed file.
LoadedScene readSceneGltf(const std::string& path);
// A scene from any input: a .gltf/.glb scene, or one fragment from a mesh file or named input
// (skull, phantom), named after the file.
LoadedScene loadSceneInput(const std::string& nameOrPath);

}  // namespace engine
