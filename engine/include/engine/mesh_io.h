#pragma once
// Mesh file formats: STL (binary and ASCII), OBJ, PLY (ASCII, binary little and big endian), OFF, glTF 2.0 (.gltf
// with an embedded buffer, and .glb).
//
// Reading
//   - refuses malformed input with IoError("name: problem", one line): truncated files, counts the file's length
//     cannot hold, negative counts, indices out of range, NaN or infinite coordinates, unknown headers. Declared
//     counts are checked against the byte length before anything is reserved.
//   - polygons (OBJ, PLY, OFF) are fan-triangulated; STL's per-triangle corners are welded exactly (identical
//     coordinates, -0 == +0, become one vertex). Vertices that no triangle uses are kept.
//   - the result always passes TriMesh::validate().
// Writing
//   - atomic: the bytes go to "PATH.tmp-XXXXXX" in the same folder, which is then renamed onto PATH; on failure
//     nothing is left half-written. Errors are IoError.
//   - ASCII formats (OBJ, OFF, PLY ascii, STL ascii) print the shortest decimal that reads back to the same double,
//     so they round-trip exactly; binary PLY stores doubles (exact); binary STL and glTF store floats (rounded).
// Units are whatever the file holds; skullcut treats them as millimetres.

#include <string>
#include <string_view>

#include "engine/mesh.h"

namespace engine {

// Stl = binary STL, Ply = binary little endian PLY. On reading, the STL and PLY variants are told apart by content,
// so Stl and StlAscii (Ply and PlyAscii) read the same; Gltf and Glb are told apart by the "glTF" magic.
enum class MeshFormat { Stl, StlAscii, Obj, Ply, PlyAscii, Off, Gltf, Glb };

// The format of a path by its extension, case-insensitive (.stl -> Stl, .ply -> Ply, .gltf, .glb, .obj, .off).
// Throws IoError(path, ...) for an unknown extension.
MeshFormat meshFormatFromPath(const std::string& path);

// "stl", "stl-ascii", "obj", "ply", "ply-ascii", "off", "gltf", "glb" (as --format spells them). Throws IoError.
MeshFormat parseMeshFormat(const std::string& name);

// The name parseMeshFormat() accepts, and the usual file extension with its dot (".stl" for both STL variants).
std::string meshFormatName(MeshFormat format);
std::string meshFormatExtension(MeshFormat format);

// Reads a mesh file; the format comes from the extension (see meshFormatFromPath). External glTF buffers are looked
// up beside the file. Throws IoError naming the path.
TriMesh readMesh(const std::string& path);

// Reads a mesh from bytes in memory; `name` is used in error messages. glTF buffers must be embedded (data URI or
// GLB chunk): nothing is read from the file system.
TriMesh readMeshFromMemory(std::string_view bytes, MeshFormat format, const std::string& name = "<memory>");

// Serialises a mesh to bytes (what writeMesh writes). Throws IoError(name, ...) when the mesh cannot be written
// (index out of range, non-finite coordinate, a coordinate beyond float range for a float format).
std::string writeMeshToMemory(const TriMesh& mesh, MeshFormat format, const std::string& name = "<memory>");

// Writes atomically (see above); the format comes from the extension. Throws IoError naming the path.
void writeMesh(const TriMesh& mesh, const std::string& path);
void writeMesh(const TriMesh& mesh, const std::string& path, MeshFormat format);

}  // namespace engine
