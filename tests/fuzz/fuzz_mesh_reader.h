#pragma once
// The body shared by every loader's fuzz target: bytes -> readMeshFromMemory. An IoError or GeometryError is a clean
// refusal; any other exception, a crash, a sanitizer report, a hang or a huge allocation is a finding. A mesh that
// was accepted must validate, and must survive being written in the same format and read back.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "engine/error.h"
#include "engine/mesh_io.h"

namespace skullcut_fuzz {

inline int readMeshBytes(const uint8_t* data, size_t size, engine::MeshFormat format) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  engine::TriMesh mesh;
  try {
    mesh = engine::readMeshFromMemory(bytes, format, "fuzz-input");
  } catch (const engine::IoError&) {
    return 0;
  } catch (const engine::GeometryError&) {
    return 0;
  }
  mesh.validate();  // throws (a finding) if the reader let an invalid mesh through
  try {
    const engine::TriMesh again = engine::readMeshFromMemory(engine::writeMeshToMemory(mesh, format), format);
    if (again.nTriangles() != mesh.nTriangles()) std::abort();  // the writer lost or invented triangles
  } catch (const engine::IoError&) {
    // Coordinates beyond float range cannot be written as STL or glTF: a clean refusal.
  }
  return 0;
}

}  // namespace skullcut_fuzz
