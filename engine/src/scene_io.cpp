#include "engine/scene_io.h"

#include <algorithm>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "engine/default_data.h"
#include "engine/error.h"
#include "engine/file_write.h"
#include "engine/mesh_io.h"
#include "engine/planning.h"
#include "mesh_io_internal.h"

namespace engine {

namespace {
constexpr double kCreaseDeg = 50.0;  // a cut's cap meets the bone at about 90 degrees; bone is smoother
}

std::string sceneToGltf(const SceneSnapshot& scene, bool binary, const std::string& extrasJson) {
  std::vector<io::GltfPart> parts;
  for (const FragmentState& f : scene.fragments) {
    io::GltfPart part;
    part.name = f.name;
    part.mesh = f.geometry->mesh();
    const glm::dquat q = glm::normalize(f.pose.rotation);
    part.rotation[0] = q.x, part.rotation[1] = q.y, part.rotation[2] = q.z, part.rotation[3] = q.w;
    for (int k = 0; k < 3; ++k) part.translation[k] = f.pose.translation[k];
    part.hasColour = true;
    for (int k = 0; k < 3; ++k) part.colour[k] = std::clamp(f.colour[k], 0.0f, 1.0f);
    part.colour[3] = 1.0f;
    nlohmann::json extras = {{"origin", f.origin}};
    if (!f.visible) extras["visible"] = false;
    part.extrasJson = extras.dump();
    for (const Landmark& l : scene.landmarks) {
      if (l.fragment != f.id) continue;
      io::GltfMarker marker;
      marker.name = l.name;
      for (int k = 0; k < 3; ++k) marker.position[k] = l.local[k];
      marker.extrasJson = nlohmann::json{{"fragment", f.name}, {"kind", landmarkKind(l.name)}}.dump();
      part.markers.push_back(std::move(marker));
    }
    parts.push_back(std::move(part));
  }
  return io::writeGltfParts(parts, binary, "scene", extrasJson, kCreaseDeg);
}

void writeSceneGltf(const std::string& path, const SceneSnapshot& scene, const std::string& extrasJson) {
  const MeshFormat format = meshFormatFromPath(path);
  if (format != MeshFormat::Gltf && format != MeshFormat::Glb) throw IoError(path, "a scene is written as .glb or .gltf");
  writeFileAtomically(path, sceneToGltf(scene, format == MeshFormat::Glb, extrasJson));
}

LoadedScene readSceneGltf(const std::string& path) {
  LoadedScene out;
  for (io::GltfPart& part : io::readGltfPartsFromFile(path, &out.extrasJson)) {
    NewFragment f;
    f.name = part.name.empty() ? "fragment " + std::to_string(out.fragments.size() + 1) : part.name;
    f.pose.rotation = glm::normalize(glm::dquat(part.rotation[3], part.rotation[0], part.rotation[1], part.rotation[2]));
    // Keep the file's exact numbers when they are already a unit quaternion.
    const glm::dquat exact(part.rotation[3], part.rotation[0], part.rotation[1], part.rotation[2]);
    if (std::abs(glm::dot(exact, exact) - 1.0) < 1e-15) f.pose.rotation = exact;
    f.pose.translation = Vec3(part.translation[0], part.translation[1], part.translation[2]);
    if (part.hasColour) f.colour = glm::vec3(part.colour[0], part.colour[1], part.colour[2]);
    f.origin = path;
    if (!part.extrasJson.empty()) {
      const nlohmann::json extras = nlohmann::json::parse(part.extrasJson, nullptr, false);
      if (extras.is_object()) {
        if (extras.contains("visible") && extras["visible"].is_boolean()) f.visible = extras["visible"].get<bool>();
        if (extras.contains("origin") && extras["origin"].is_string()) f.origin = extras["origin"].get<std::string>();
      }
    }
    f.geometry = FragmentGeometry::make(std::move(part.mesh));
    for (const io::GltfMarker& m : part.markers) {
      const nlohmann::json extras = nlohmann::json::parse(m.extrasJson.empty() ? "null" : m.extrasJson, nullptr, false);
      if (!extras.is_object() || !extras.contains("kind")) continue;  // a child node that is not a landmark
      f.landmarks.push_back({m.name, 0, Vec3(m.position[0], m.position[1], m.position[2])});
    }
    out.fragments.push_back(std::move(f));
  }
  if (out.fragments.empty()) throw IoError(path, "glTF scene without a mesh");
  return out;
}

LoadedScene loadSceneInput(const std::string& nameOrPath) {
  const bool isFile = std::filesystem::exists(nameOrPath);
  if (isFile) {
    const MeshFormat format = meshFormatFromPath(nameOrPath);
    if (format == MeshFormat::Gltf || format == MeshFormat::Glb) return readSceneGltf(nameOrPath);
  }
  LoadedScene out;
  NewFragment f;
  f.name = isFile ? std::filesystem::path(nameOrPath).stem().string() : nameOrPath;
  f.origin = nameOrPath;
  f.geometry = FragmentGeometry::make(loadMeshInput(nameOrPath));
  out.fragments.push_back(std::move(f));
  return out;
}

}  // namespace engine
