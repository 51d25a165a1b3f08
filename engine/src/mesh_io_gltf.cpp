// glTF 2.0 through tinygltf: .gltf (JSON, buffer embedded as a base64 data URI) and .glb (binary container).
// Reading takes every triangle primitive (modes TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN) of the meshes reached from
// the default scene (or scene 0), with node transforms applied; a file without scenes gives every primitive of every
// mesh untransformed. Every accessor, buffer view and index is bounds-checked here: tinygltf does not.
// The one translation unit holding the tinygltf and stb implementations.

#define TINYGLTF_IMPLEMENTATION
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <tiny_gltf.h>

#include <nlohmann/json.hpp>

#include <sys/stat.h>

#include <cmath>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat4x4.hpp>

#include "mesh_io_internal.h"

namespace engine::io {

namespace {

constexpr size_t kMaxJsonDepth = 128;   // real glTF nests a handful of levels; this keeps recursion bounded
constexpr size_t kMaxNodeDepth = 1024;  // deeper hierarchies are refused rather than walked

// tinygltf's messages span lines; ours are one line.
std::string oneLine(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ';';
  if (s.size() > 300) s = s.substr(0, 300) + "...";
  return s;
}

// Refuses JSON nested deeper than kMaxJsonDepth (brackets outside strings), before any parser recurses on it.
void requireShallowJson(std::string_view json, const std::string& name) {
  size_t depth = 0;
  bool inString = false;
  for (size_t i = 0; i < json.size(); ++i) {
    const char c = json[i];
    if (inString) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        inString = false;
    } else if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) fail(name, "glTF JSON nested deeper than " + std::to_string(kMaxJsonDepth));
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

// === File-system callbacks: none at all for in-memory reads; regular files only otherwise.

bool noFileExists(const std::string&, void*) { return false; }
std::string sameFilePath(const std::string& path, void*) { return path; }
bool noReadWholeFile(std::vector<unsigned char>*, std::string* err, const std::string& path, void*) {
  if (err) *err += "external file '" + path + "' not allowed when reading from memory\n";
  return false;
}
bool noWriteWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing files is not allowed here\n";
  return false;
}
bool regularFileExists(const std::string& path, void*) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}
bool readRegularFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  if (!regularFileExists(path, user)) {
    if (err) *err += "'" + path + "' is not a regular file\n";
    return false;
  }
  return tinygltf::ReadWholeFile(out, err, path, user);
}

// Images are never decoded: skullcut only needs geometry.
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

// === Bounds-checked accessor views

struct View {
  const unsigned char* data = nullptr;
  size_t stride = 0;
  size_t count = 0;
  int componentType = 0;
};

size_t componentSize(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: return 8;
  }
  return 0;
}

View viewOf(const tinygltf::Model& model, int index, int wantType, const std::string& name, const char* what) {
  const std::string where = std::string("glTF ") + what + " accessor " + std::to_string(index);
  if (index < 0 || size_t(index) >= model.accessors.size()) fail(name, where + " does not exist");
  const tinygltf::Accessor& a = model.accessors[size_t(index)];
  if (a.sparse.isSparse) fail(name, where + " is sparse (not supported)");
  if (a.type != wantType) fail(name, where + " has the wrong type");
  const size_t elem = componentSize(a.componentType) * size_t(wantType == TINYGLTF_TYPE_VEC3 ? 3 : 1);
  if (elem == 0) fail(name, where + " has an unknown component type");
  View v;
  v.componentType = a.componentType;
  v.count = a.count;
  if (a.count == 0) return v;
  if (a.bufferView < 0 || size_t(a.bufferView) >= model.bufferViews.size())
    fail(name, where + " has no valid buffer view");
  const tinygltf::BufferView& bv = model.bufferViews[size_t(a.bufferView)];
  if (bv.buffer < 0 || size_t(bv.buffer) >= model.buffers.size()) fail(name, where + ": buffer view has no buffer");
  const size_t bufSize = model.buffers[size_t(bv.buffer)].data.size();
  if (bv.byteOffset > bufSize || bv.byteLength > bufSize - bv.byteOffset)
    fail(name, where + ": buffer view reaches beyond its buffer");
  v.stride = bv.byteStride ? bv.byteStride : elem;
  if (v.stride < elem || v.stride > 255) fail(name, where + ": invalid byte stride " + std::to_string(v.stride));
  if (a.byteOffset > bv.byteLength || elem > bv.byteLength - a.byteOffset)
    fail(name, where + " starts beyond its buffer view");
  const size_t avail = bv.byteLength - a.byteOffset - elem;
  if (a.count - 1 > avail / v.stride)
    fail(name, where + ": " + std::to_string(a.count) + " elements do not fit its buffer view");
  v.data = model.buffers[size_t(bv.buffer)].data.data() + bv.byteOffset + a.byteOffset;
  return v;
}

glm::dmat4 localMatrix(const tinygltf::Node& node, const std::string& name) {
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16) fail(name, "glTF node matrix does not have 16 numbers");
    return glm::make_mat4(node.matrix.data());  // column-major, as glTF stores it
  }
  glm::dmat4 m(1.0);
  if (!node.translation.empty()) {
    if (node.translation.size() != 3) fail(name, "glTF node translation does not have 3 numbers");
    m = glm::translate(m, glm::dvec3(node.translation[0], node.translation[1], node.translation[2]));
  }
  if (!node.rotation.empty()) {
    if (node.rotation.size() != 4) fail(name, "glTF node rotation does not have 4 numbers");
    glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);  // stored x, y, z, w
    const double len = glm::length(q);
    if (!(len > 0.0) || !std::isfinite(len)) fail(name, "glTF node rotation is not a valid quaternion");
    m = m * glm::mat4_cast(q / len);
  }
  if (!node.scale.empty()) {
    if (node.scale.size() != 3) fail(name, "glTF node scale does not have 3 numbers");
    m = glm::scale(m, glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
  }
  return m;
}

class Collector {
 public:
  Collector(const tinygltf::Model& model, const std::string& name, size_t budget)
      : model_(model), name_(name), budget_(budget) {}

  void addMesh(int meshIndex, const glm::dmat4& m) {
    if (meshIndex < 0 || size_t(meshIndex) >= model_.meshes.size())
      fail(name_, "glTF node refers to mesh " + std::to_string(meshIndex) + ", which does not exist");
    const bool flip = glm::determinant(glm::dmat3(m)) < 0.0;
    for (const tinygltf::Primitive& prim : model_.meshes[size_t(meshIndex)].primitives) addPrimitive(prim, m, flip);
  }

  TriMesh take() { return std::move(mesh_); }

 private:
  void addPrimitive(const tinygltf::Primitive& prim, const glm::dmat4& m, bool flip) {
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN)
      return;  // points and lines carry no surface
    auto it = prim.attributes.find("POSITION");
    if (it == prim.attributes.end()) fail(name_, "glTF triangle primitive without POSITION");
    const View pos = viewOf(model_, it->second, TINYGLTF_TYPE_VEC3, name_, "POSITION");
    if (pos.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) fail(name_, "glTF POSITION accessor is not float");
    const size_t base = mesh_.positions.size();
    if (pos.count > budget_ - std::min(budget_, base))
      fail(name_, "glTF scene expands to more than " + std::to_string(budget_) + " vertices");
    for (size_t i = 0; i < pos.count; ++i) {
      float xyz[3];
      std::memcpy(xyz, pos.data + i * pos.stride, sizeof(xyz));
      const glm::dvec4 p = m * glm::dvec4(xyz[0], xyz[1], xyz[2], 1.0);
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        fail(name_, "glTF vertex " + std::to_string(base + i) + " has a non-finite coordinate");
      mesh_.positions.emplace_back(p.x, p.y, p.z);
    }

    std::vector<uint32_t> idx;
    if (prim.indices >= 0) {
      const View iv = viewOf(model_, prim.indices, TINYGLTF_TYPE_SCALAR, name_, "index");
      const size_t cs = componentSize(iv.componentType);
      if (iv.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
          iv.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
          iv.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        fail(name_, "glTF index accessor is not of an unsigned integer type");
      idx.resize(iv.count);
      for (size_t i = 0; i < iv.count; ++i) {
        const unsigned char* p = iv.data + i * iv.stride;
        uint32_t v = 0;
        if (cs == 1)
          v = p[0];
        else if (cs == 2)
          v = loadScalar<uint16_t>(reinterpret_cast<const char*>(p));
        else
          v = loadScalar<uint32_t>(reinterpret_cast<const char*>(p));
        if (v >= pos.count)
          fail(name_, "glTF index " + std::to_string(v) + " out of range (" + std::to_string(pos.count) + " vertices)");
        idx[i] = v;
      }
    } else {
      idx.resize(pos.count);
      for (size_t i = 0; i < pos.count; ++i) idx[i] = uint32_t(i);
    }

    auto emit = [&](uint32_t a, uint32_t b, uint32_t c) {
      if (mesh_.triangles.size() >= budget_)
        fail(name_, "glTF scene expands to more than " + std::to_string(budget_) + " triangles");
      Tri t{uint32_t(base + a), uint32_t(base + b), uint32_t(base + c)};
      if (flip) std::swap(t[1], t[2]);
      mesh_.triangles.push_back(t);
    };
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      if (idx.size() % 3 != 0) fail(name_, "glTF triangle primitive with " + std::to_string(idx.size()) + " indices");
      for (size_t i = 0; i + 2 < idx.size(); i += 3) emit(idx[i], idx[i + 1], idx[i + 2]);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (size_t i = 0; i + 2 < idx.size(); ++i) {
        if (idx[i] == idx[i + 1] || idx[i + 1] == idx[i + 2] || idx[i] == idx[i + 2]) continue;  // strip joints
        if (i % 2 == 0)
          emit(idx[i], idx[i + 1], idx[i + 2]);
        else
          emit(idx[i + 1], idx[i], idx[i + 2]);
      }
    } else {
      for (size_t i = 1; i + 1 < idx.size(); ++i) emit(idx[0], idx[i], idx[i + 1]);
    }
  }

  const tinygltf::Model& model_;
  const std::string& name_;
  size_t budget_;
  TriMesh mesh_;
};

// The checked container and tinygltf's parse of it.
tinygltf::Model parseModel(std::string_view bytes, const std::string& name, bool expectBinary,
                           const std::string& baseDir, bool allowFiles) {
  if (bytes.size() >= std::numeric_limits<uint32_t>::max()) fail(name, "glTF files of 4 GiB or more are not supported");
  const bool binary = bytes.substr(0, 4) == "glTF";
  if (expectBinary && !binary) fail(name, "not a GLB file (no 'glTF' magic)");
  std::string_view json = bytes;
  size_t glbLength = bytes.size();
  if (binary) {
    // The container layout, checked completely here (tinygltf trusts the BIN chunk's declared length).
    if (bytes.size() < 20) fail(name, "GLB shorter than its 20-byte header");
    const uint32_t version = loadScalar<uint32_t>(bytes.data() + 4);
    const uint64_t length = loadScalar<uint32_t>(bytes.data() + 8);
    const uint64_t jsonLength = loadScalar<uint32_t>(bytes.data() + 12);
    if (version != 2) fail(name, "GLB version " + std::to_string(version) + " (only 2 is supported)");
    if (length > bytes.size())
      fail(name, "GLB declares " + std::to_string(length) + " bytes but the file has " + std::to_string(bytes.size()));
    if (loadScalar<uint32_t>(bytes.data() + 16) != 0x4E4F534Au) fail(name, "GLB first chunk is not JSON");
    if (20 + jsonLength > length) fail(name, "GLB JSON chunk reaches beyond the declared length");
    const uint64_t binStart = 20 + jsonLength;
    if (binStart < length) {
      if (binStart + 8 > length) fail(name, "GLB BIN chunk header truncated");
      const uint64_t binLength = loadScalar<uint32_t>(bytes.data() + binStart);
      if (binStart + 8 + binLength > length) fail(name, "GLB BIN chunk reaches beyond the declared length");
      if (loadScalar<uint32_t>(bytes.data() + binStart + 4) != 0x004E4942u) fail(name, "GLB second chunk is not BIN");
    }
    json = bytes.substr(20, size_t(jsonLength));
    glbLength = size_t(length);
  }
  requireShallowJson(json, name);

  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(skipImage, nullptr);
  tinygltf::FsCallbacks fs{};
  if (allowFiles) {
    fs = tinygltf::FsCallbacks{regularFileExists, sameFilePath, readRegularFile, noWriteWholeFile, nullptr};
  } else {
    fs = tinygltf::FsCallbacks{noFileExists, sameFilePath, noReadWholeFile, noWriteWholeFile, nullptr};
  }
  loader.SetFsCallbacks(fs);
  tinygltf::Model model;
  std::string err;
  std::string warn;
  bool ok = false;
  try {
    if (binary) {
      ok = loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                       unsigned(glbLength), allowFiles ? baseDir : "");
    } else {
      ok = loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), unsigned(bytes.size()),
                                      allowFiles ? baseDir : "");
    }
  } catch (const std::exception& e) {
    fail(name, std::string("malformed glTF: ") + oneLine(e.what()));
  }
  if (!ok) fail(name, "malformed glTF: " + oneLine(err.empty() ? "unknown error" : err));
  return model;
}

// Calls visit(node, worldMatrix) for every node of the default scene (or scene 0), parents first, after
// checking that the hierarchy is a forest of bounded depth. Returns false when the file has no scene.
template <class Visit>
bool walkScene(const tinygltf::Model& model, const std::string& name, const Visit& visit) {
  int sceneIndex = model.defaultScene;
  if (sceneIndex < 0 && !model.scenes.empty()) sceneIndex = 0;
  if (sceneIndex >= 0) {
    if (size_t(sceneIndex) >= model.scenes.size()) fail(name, "glTF default scene does not exist");
    std::vector<char> visited(model.nodes.size(), 0);
    struct Item {
      int node;
      glm::dmat4 parent;
      size_t depth;
    };
    std::vector<Item> stack;
    // Pushed in reverse so nodes are visited in the file's order (fragments keep their order).
    const std::vector<int>& roots = model.scenes[size_t(sceneIndex)].nodes;
    for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, glm::dmat4(1.0), 0});
    while (!stack.empty()) {
      const Item item = stack.back();
      stack.pop_back();
      if (item.node < 0 || size_t(item.node) >= model.nodes.size())
        fail(name, "glTF scene refers to node " + std::to_string(item.node) + ", which does not exist");
      if (visited[size_t(item.node)])
        fail(name, "glTF node " + std::to_string(item.node) + " has two parents or is in a cycle");
      if (item.depth > kMaxNodeDepth) fail(name, "glTF node hierarchy deeper than " + std::to_string(kMaxNodeDepth));
      visited[size_t(item.node)] = 1;
      const tinygltf::Node& node = model.nodes[size_t(item.node)];
      const glm::dmat4 world = item.parent * localMatrix(node, name);
      visit(node, world);
      for (auto it = node.children.rbegin(); it != node.children.rend(); ++it)
        stack.push_back({*it, world, item.depth + 1});
    }
    return true;
  }
  return false;
}

}  // namespace

TriMesh readGltf(std::string_view bytes, const std::string& name, bool expectBinary, const std::string& baseDir,
                 bool allowFiles) {
  const tinygltf::Model model = parseModel(bytes, name, expectBinary, baseDir, allowFiles);
  // Instancing may repeat a mesh; bound what a file of this size may expand to.
  const size_t budget = std::min<size_t>(std::numeric_limits<uint32_t>::max(), 16 * bytes.size() + (size_t(1) << 20));
  Collector collect(model, name, budget);
  const bool hasScene = walkScene(model, name, [&](const tinygltf::Node& node, const glm::dmat4& world) {
    if (node.mesh >= 0) collect.addMesh(node.mesh, world);
  });
  if (!hasScene)
    for (size_t i = 0; i < model.meshes.size(); ++i) collect.addMesh(int(i), glm::dmat4(1.0));
  return collect.take();
}

namespace {

nlohmann::json parseExtras(const std::string& json, const std::string& name) {
  if (json.empty()) return nullptr;
  try {
    return nlohmann::json::parse(json);
  } catch (const nlohmann::json::exception& e) {
    fail(name, std::string("extras are not JSON: ") + e.what());
  }
}

// The JSON text of a .gltf or of a GLB's first chunk (the container already checked by parseModel).
std::string_view jsonTextOf(std::string_view bytes) {
  if (bytes.substr(0, 4) != "glTF") return bytes;
  return bytes.substr(20, loadScalar<uint32_t>(bytes.data() + 12));
}

// Extras are set on the serialised JSON, not through tinygltf::Value, which drops empty arrays and nulls.
std::string withExtras(const std::string& file, bool binary, const nlohmann::json& assetExtras,
                       const std::vector<nlohmann::json>& nodeExtras, const std::string& name) {
  nlohmann::json doc = nlohmann::json::parse(jsonTextOf(file));
  if (!assetExtras.is_null()) doc["asset"]["extras"] = assetExtras;
  for (size_t i = 0; i < nodeExtras.size(); ++i)
    if (!nodeExtras[i].is_null()) doc["nodes"][i]["extras"] = nodeExtras[i];
  std::string json = binary ? doc.dump() : doc.dump(2);
  if (!binary) return json + "\n";
  while (json.size() % 4 != 0) json.push_back(' ');
  const uint32_t oldJson = loadScalar<uint32_t>(file.data() + 12);
  const std::string_view rest = std::string_view(file).substr(20 + oldJson);  // the BIN chunk, if any
  const uint64_t total = 12 + 8 + json.size() + rest.size();
  if (total >= std::numeric_limits<uint32_t>::max()) fail(name, "GLB of 4 GiB or more");
  std::string out;
  out.reserve(size_t(total));
  out += "glTF";
  appendScalar<uint32_t>(out, 2);
  appendScalar<uint32_t>(out, uint32_t(total));
  appendScalar<uint32_t>(out, uint32_t(json.size()));
  appendScalar<uint32_t>(out, 0x4E4F534Au);
  out += json;
  out += rest;
  return out;
}

// Vertices split where faces meet at more than creaseDeg, each corner with the area-weighted normal of
// the faces around its vertex within the crease angle of its own face (flat caps stay flat).
struct Shaded {
  std::vector<glm::vec3> positions, normals;
  std::vector<uint32_t> indices;
};

Shaded shade(const TriMesh& mesh, double creaseDeg) {
  const size_t nt = mesh.nTriangles();
  std::vector<Vec3> faceNormal(nt);  // length is twice the area
  for (size_t t = 0; t < nt; ++t) {
    const Tri& f = mesh.triangles[t];
    const Vec3 n = glm::cross(mesh.positions[f[1]] - mesh.positions[f[0]], mesh.positions[f[2]] - mesh.positions[f[0]]);
    faceNormal[t] = (std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z)) ? n : Vec3(0.0);
  }
  // Triangles around each vertex (CSR).
  std::vector<uint32_t> start(mesh.nVertices() + 1, 0), around(nt * 3);
  for (const Tri& f : mesh.triangles)
    for (uint32_t v : f) ++start[v + 1];
  for (size_t v = 0; v < mesh.nVertices(); ++v) start[v + 1] += start[v];
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (size_t t = 0; t < nt; ++t)
    for (uint32_t v : mesh.triangles[t]) around[fill[v]++] = uint32_t(t);

  const double cosCrease = std::cos(creaseDeg * 3.14159265358979323846 / 180.0);
  Shaded out;
  out.indices.resize(nt * 3);
  // Corners of one vertex with the same normal share one output vertex.
  std::vector<std::pair<uint32_t, glm::vec3>> made;  // (output index, normal) for the current vertex
  std::vector<uint32_t> cornerOut(nt * 3);
  for (size_t v = 0; v < mesh.nVertices(); ++v) {
    made.clear();
    for (uint32_t k = start[v]; k < start[v + 1]; ++k) {
      const uint32_t t = around[k];
      const Vec3 own = faceNormal[t];
      const double ownLen = glm::length(own);
      Vec3 sum(0.0);
      for (uint32_t j = start[v]; j < start[v + 1]; ++j) {
        const Vec3 other = faceNormal[around[j]];
        const double len = glm::length(other);
        if (creaseDeg >= 180.0 || ownLen == 0.0 || len == 0.0 || glm::dot(own, other) >= cosCrease * ownLen * len)
          sum += other;
      }
      const double len = glm::length(sum);
      const glm::vec3 n = (len > 0.0 && std::isfinite(len)) ? glm::vec3(sum / len) : glm::vec3(0.0f, 0.0f, 1.0f);
      uint32_t index = UINT32_MAX;
      for (const auto& [i, m] : made)
        if (glm::dot(m, n) > 0.99999f) index = i;
      if (index == UINT32_MAX) {
        index = uint32_t(out.positions.size());
        out.positions.push_back(glm::vec3(mesh.positions[v]));
        out.normals.push_back(n);
        made.push_back({index, n});
      }
      const Tri& f = mesh.triangles[t];
      for (int c = 0; c < 3; ++c)
        if (f[size_t(c)] == v) out.indices[t * 3 + size_t(c)] = index;
    }
  }
  return out;
}

}  // namespace

std::string writeGltfParts(const std::vector<GltfPart>& parts, bool binary, const std::string& name,
                           const std::string& assetExtrasJson, double creaseDeg) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "skullcut";
  const nlohmann::json assetExtras = parseExtras(assetExtrasJson, name);
  std::vector<nlohmann::json> nodeExtras;
  std::string data;
  auto addView = [&](size_t offset, size_t length, int target) {
    tinygltf::BufferView bv;
    bv.buffer = 0;
    bv.byteOffset = offset;
    bv.byteLength = length;
    bv.target = target;
    model.bufferViews.push_back(bv);
    return int(model.bufferViews.size() - 1);
  };
  auto addAccessor = [&](int view, int componentType, int type, size_t count) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.byteOffset = 0;
    a.componentType = componentType;
    a.type = type;
    a.count = count;
    model.accessors.push_back(a);
    return int(model.accessors.size() - 1);
  };
  std::vector<int> sceneNodes;
  for (const GltfPart& part : parts) {
    if (part.mesh.triangles.empty()) continue;  // glTF has no empty meshes
    requireFloatRange(part.mesh, name);
    const Shaded s = shade(part.mesh, creaseDeg);
    const size_t nv = s.positions.size();
    std::vector<double> lo(3, std::numeric_limits<double>::max()), hi(3, std::numeric_limits<double>::lowest());
    const size_t posOffset = data.size();
    for (const glm::vec3& p : s.positions)
      for (int k = 0; k < 3; ++k) {
        appendScalar<float>(data, p[k]);
        lo[size_t(k)] = std::min(lo[size_t(k)], double(p[k]));
        hi[size_t(k)] = std::max(hi[size_t(k)], double(p[k]));
      }
    const size_t nrmOffset = data.size();
    for (const glm::vec3& n : s.normals)
      for (int k = 0; k < 3; ++k) appendScalar<float>(data, n[k]);
    const size_t idxOffset = data.size();
    for (uint32_t i : s.indices) appendScalar<uint32_t>(data, i);
    const int posAcc = addAccessor(addView(posOffset, nv * 12, TINYGLTF_TARGET_ARRAY_BUFFER),
                                   TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv);
    model.accessors[size_t(posAcc)].minValues = lo;
    model.accessors[size_t(posAcc)].maxValues = hi;
    const int nrmAcc = addAccessor(addView(nrmOffset, nv * 12, TINYGLTF_TARGET_ARRAY_BUFFER),
                                   TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv);
    const int idxAcc = addAccessor(addView(idxOffset, s.indices.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                                   TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, s.indices.size());
    tinygltf::Primitive prim;
    prim.attributes["POSITION"] = posAcc;
    prim.attributes["NORMAL"] = nrmAcc;
    prim.indices = idxAcc;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    if (part.hasColour) {
      tinygltf::Material material;
      material.name = part.name.empty() ? "bone" : part.name;
      material.pbrMetallicRoughness.baseColorFactor = {part.colour[0], part.colour[1], part.colour[2], part.colour[3]};
      material.pbrMetallicRoughness.metallicFactor = 0.0;
      material.pbrMetallicRoughness.roughnessFactor = 0.7;
      material.doubleSided = false;
      model.materials.push_back(std::move(material));
      prim.material = int(model.materials.size() - 1);
    }
    tinygltf::Mesh gm;
    gm.name = part.name.empty() ? "skullcut" : part.name;
    gm.primitives.push_back(std::move(prim));
    model.meshes.push_back(std::move(gm));
    tinygltf::Node node;
    node.name = part.name;
    node.mesh = int(model.meshes.size() - 1);
    const bool identityRotation = part.rotation[0] == 0.0 && part.rotation[1] == 0.0 && part.rotation[2] == 0.0 &&
                                  part.rotation[3] == 1.0;
    if (!identityRotation) node.rotation = {part.rotation[0], part.rotation[1], part.rotation[2], part.rotation[3]};
    if (part.translation[0] != 0.0 || part.translation[1] != 0.0 || part.translation[2] != 0.0)
      node.translation = {part.translation[0], part.translation[1], part.translation[2]};
    nodeExtras.push_back(parseExtras(part.extrasJson, name));
    const int index = int(model.nodes.size());
    for (size_t m = 0; m < part.markers.size(); ++m) node.children.push_back(index + 1 + int(m));
    model.nodes.push_back(std::move(node));
    sceneNodes.push_back(index);
    for (const GltfMarker& marker : part.markers) {
      tinygltf::Node child;
      child.name = marker.name;
      child.translation = {marker.position[0], marker.position[1], marker.position[2]};
      nodeExtras.push_back(parseExtras(marker.extrasJson, name));
      model.nodes.push_back(std::move(child));
    }
  }
  if (!sceneNodes.empty()) {  // a file without meshes has no scene (tinygltf cannot write an empty one)
    tinygltf::Buffer buffer;
    buffer.data.assign(data.begin(), data.end());
    model.buffers.push_back(std::move(buffer));
    tinygltf::Scene scene;
    scene.nodes = sceneNodes;
    model.scenes.push_back(std::move(scene));
    model.defaultScene = 0;
  }
  tinygltf::TinyGLTF writer;
  std::ostringstream os;
  if (!writer.WriteGltfSceneToStream(&model, os, /*prettyPrint=*/!binary, /*writeBinary=*/binary))
    fail(name, "tinygltf could not serialise the scene");
  return withExtras(std::move(os).str(), binary, assetExtras, nodeExtras, name);
}

std::string writeGltf(const TriMesh& mesh, bool binary, const std::string& name) {
  GltfPart part;
  part.mesh = mesh;
  return writeGltfParts({part}, binary, name, "", 180.0);
}

namespace {

// The children of a part's node that hold no mesh but a plain translation: its markers.
void readMarkers(const tinygltf::Model& model, const nlohmann::json* nodes, const tinygltf::Node& node, GltfPart& part) {
  for (int c : node.children) {
    if (c < 0 || size_t(c) >= model.nodes.size()) continue;  // walkScene has refused these already
    const tinygltf::Node& child = model.nodes[size_t(c)];
    if (child.mesh >= 0 || !child.children.empty() || child.translation.size() != 3 || !child.matrix.empty() ||
        !child.rotation.empty() || !child.scale.empty())
      continue;
    GltfMarker marker;
    marker.name = child.name;
    for (int k = 0; k < 3; ++k) marker.position[k] = child.translation[size_t(k)];
    if (nodes && size_t(c) < nodes->size() && (*nodes)[size_t(c)].is_object() && (*nodes)[size_t(c)].contains("extras"))
      marker.extrasJson = (*nodes)[size_t(c)]["extras"].dump();
    part.markers.push_back(std::move(marker));
  }
}

}  // namespace

std::vector<GltfPart> readGltfParts(std::string_view bytes, const std::string& name, const std::string& baseDir,
                                    std::string* assetExtrasJson) {
  const tinygltf::Model model = parseModel(bytes, name, false, baseDir, true);
  // Extras from the JSON text itself (tinygltf::Value loses empty arrays and nulls).
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(jsonTextOf(bytes));
  } catch (const nlohmann::json::exception& e) {
    fail(name, std::string("malformed glTF JSON: ") + e.what());
  }
  if (assetExtrasJson) {
    const auto asset = doc.find("asset");
    *assetExtrasJson = asset != doc.end() && asset->is_object() && asset->contains("extras") ? (*asset)["extras"].dump() : "";
  }
  const nlohmann::json* nodes = doc.contains("nodes") && doc["nodes"].is_array() ? &doc["nodes"] : nullptr;
  const size_t budget = std::min<size_t>(std::numeric_limits<uint32_t>::max(), 16 * bytes.size() + (size_t(1) << 20));
  std::vector<GltfPart> parts;
  size_t vertices = 0;
  walkScene(model, name, [&](const tinygltf::Node& node, const glm::dmat4& world) {
    if (node.mesh < 0) return;
    GltfPart part;
    part.name = node.name;
    // A rigid world transform (orthonormal, no reflection) stays a pose; anything else is baked in.
    const glm::dmat3 r(world);
    const glm::dmat3 shouldBeIdentity = glm::transpose(r) * r;
    double off = 0.0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) off = std::max(off, std::abs(shouldBeIdentity[i][j] - (i == j ? 1.0 : 0.0)));
    const bool rigid = off < 1e-9 && glm::determinant(r) > 0.0;
    Collector collect(model, name, budget - std::min(budget, vertices));
    collect.addMesh(node.mesh, rigid ? glm::dmat4(1.0) : world);
    part.mesh = collect.take();
    vertices += part.mesh.nVertices();
    if (rigid) {
      const glm::dquat q = glm::quat_cast(r);
      part.rotation[0] = q.x, part.rotation[1] = q.y, part.rotation[2] = q.z, part.rotation[3] = q.w;
      // A root node keeps its exact quaternion (quat_cast may round it in the last bits).
      if (node.rotation.size() == 4 && node.matrix.empty()) {
        const glm::dquat own(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
        if (std::abs(std::abs(glm::dot(own, q)) - 1.0) < 1e-12)
          for (int k = 0; k < 4; ++k) part.rotation[k] = node.rotation[size_t(k)];
      }
      for (int k = 0; k < 3; ++k) part.translation[k] = world[3][k];
      readMarkers(model, nodes, node, part);
    }
    const auto& prims = model.meshes[size_t(node.mesh)].primitives;
    if (!prims.empty() && prims[0].material >= 0 && size_t(prims[0].material) < model.materials.size()) {
      const auto& factor = model.materials[size_t(prims[0].material)].pbrMetallicRoughness.baseColorFactor;
      if (factor.size() == 4) {
        part.hasColour = true;
        for (int k = 0; k < 4; ++k) part.colour[k] = float(factor[size_t(k)]);
      }
    }
    const size_t nodeIndex = size_t(&node - model.nodes.data());
    if (nodes && nodeIndex < nodes->size() && (*nodes)[nodeIndex].is_object() && (*nodes)[nodeIndex].contains("extras"))
      part.extrasJson = (*nodes)[nodeIndex]["extras"].dump();
    parts.push_back(std::move(part));
  });
  return parts;
}

}  // namespace engine::io
