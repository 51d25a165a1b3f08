#pragma once
// Shared by the mesh_io_*.cpp readers and writers; not part of the public API (see engine/mesh_io.h).

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "engine/error.h"
#include "engine/mesh.h"

namespace engine::io {

// === Per-format entry points (bytes in, mesh out; name only for messages)

TriMesh readStl(std::string_view bytes, const std::string& name);
TriMesh readObj(std::string_view bytes, const std::string& name);
TriMesh readPly(std::string_view bytes, const std::string& name);
TriMesh readOff(std::string_view bytes, const std::string& name);
// expectBinary: refuse anything without the GLB magic (a .glb); a .gltf may still hold GLB bytes.
// baseDir: folder for external buffers when allowFiles; without, any file-system access is refused (memory reads).
TriMesh readGltf(std::string_view bytes, const std::string& name, bool expectBinary, const std::string& baseDir,
                 bool allowFiles);

std::string writeStl(const TriMesh& mesh, bool ascii, const std::string& name);
std::string writeObj(const TriMesh& mesh);
std::string writePly(const TriMesh& mesh, bool ascii);
std::string writeOff(const TriMesh& mesh);
std::string writeGltf(const TriMesh& mesh, bool binary, const std::string& name);

// A named point in a part's frame (a landmark): a child node of the part's node, without a mesh.
struct GltfMarker {
  std::string name;
  double position[3] = {0.0, 0.0, 0.0};  // mm, in the part's (node's) frame
  std::string extrasJson;                 // "" for none
};

// One node of a glTF scene as skullcut writes and reads them: a mesh in the node's frame, the node's
// rigid transform, a material colour, extras as a JSON object text, and its markers as child nodes.
struct GltfPart {
  std::string name;
  TriMesh mesh;
  double rotation[4] = {0.0, 0.0, 0.0, 1.0};  // quaternion x, y, z, w (glTF order)
  double translation[3] = {0.0, 0.0, 0.0};
  bool hasColour = false;
  float colour[4] = {1.0f, 1.0f, 1.0f, 1.0f};  // linear RGBA (baseColorFactor)
  std::string extrasJson;                       // "" for none
  std::vector<GltfMarker> markers;              // read back only when the node's transform is rigid
};
// Meshes get POSITION (with min/max), NORMAL (split where faces meet at more than creaseDeg) and
// indices; nodes get names, rotation and translation; assetExtrasJson goes to asset.extras.
std::string writeGltfParts(const std::vector<GltfPart>& parts, bool binary, const std::string& name,
                           const std::string& assetExtrasJson, double creaseDeg);
// The parts of the default scene: one per node with a mesh. A node whose world transform is rigid keeps
// it as rotation and translation; any other (scaled, sheared) has it applied to the mesh.
std::vector<GltfPart> readGltfParts(std::string_view bytes, const std::string& name, const std::string& baseDir,
                                    std::string* assetExtrasJson);
// The same, from a file (mapped; external buffers beside it are allowed).
std::vector<GltfPart> readGltfPartsFromFile(const std::string& path, std::string* assetExtrasJson);

// === Errors

// An IoError for `name`, problem given as a one-line message.
[[noreturn]] inline void fail(const std::string& name, const std::string& problem) { throw IoError(name, problem); }

// Throws IoError if any coordinate is not finite (the readers' last check, so validate() cannot fail).
void requireFinite(const TriMesh& mesh, const std::string& name);

// A short, printable excerpt of a token for messages (non-printable bytes as '?', at most 24 characters).
std::string excerpt(std::string_view token);

// === Text parsing

inline bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

// std::from_chars for a whole token; accepts a leading '+'. Returns false unless the entire token is a number.
inline bool parseDouble(std::string_view token, double& out) {
  if (!token.empty() && token[0] == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), out);
  return ec == std::errc() && ptr == token.data() + token.size();
}

inline bool parseInt(std::string_view token, int64_t& out) {
  if (!token.empty() && token[0] == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), out);
  return ec == std::errc() && ptr == token.data() + token.size();
}

// A forward-only tokenizer over text that tracks the line number for messages.
class TextCursor {
 public:
  TextCursor(std::string_view text, const std::string& name) : text_(text), name_(name) {}

  bool atEnd() const { return pos_ >= text_.size(); }
  size_t line() const { return line_; }
  size_t remaining() const { return text_.size() - pos_; }

  // Skips blanks (and '#' comments to end of line when `comments`), across lines.
  void skipSpace(bool comments = false) {
    while (pos_ < text_.size()) {
      char c = text_[pos_];
      if (c == '\n') {
        ++line_;
        ++pos_;
      } else if (isSpace(c)) {
        ++pos_;
      } else if (comments && c == '#') {
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      } else {
        break;
      }
    }
  }

  // Skips blanks within the current line only.
  void skipLineSpace() {
    while (pos_ < text_.size() && text_[pos_] != '\n' && isSpace(text_[pos_])) ++pos_;
  }

  // The next whitespace-delimited token (empty at the end).
  std::string_view token(bool comments = false) {
    skipSpace(comments);
    size_t start = pos_;
    while (pos_ < text_.size() && !isSpace(text_[pos_]) && !(comments && text_[pos_] == '#')) ++pos_;
    return text_.substr(start, pos_ - start);
  }

  // The next token on the current line (empty at the end of the line).
  std::string_view lineToken() {
    skipLineSpace();
    size_t start = pos_;
    while (pos_ < text_.size() && !isSpace(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }

  // Moves past the end of the current line.
  void skipLine() {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    if (pos_ < text_.size()) {
      ++pos_;
      ++line_;
    }
  }

  double number(bool comments = false, const char* what = "a number") {
    std::string_view t = token(comments);
    double v = 0.0;
    if (!parseDouble(t, v)) failHere(std::string("expected ") + what + ", found " + describe(t));
    return v;
  }

  int64_t integer(bool comments = false, const char* what = "an integer") {
    std::string_view t = token(comments);
    int64_t v = 0;
    if (!parseInt(t, v)) failHere(std::string("expected ") + what + ", found " + describe(t));
    return v;
  }

  [[noreturn]] void failHere(const std::string& problem) const {
    fail(name_, "line " + std::to_string(line_) + ": " + problem);
  }

  static std::string describe(std::string_view t) {
    if (t.empty()) return "end of file";
    std::string s(1, '\'');  // appended, not "'" + ...: GCC 12 warns falsely (-Wrestrict) on that form
    s += excerpt(t);
    s += '\'';
    return s;
  }

  size_t pos() const { return pos_; }

 private:
  std::string_view text_;
  const std::string& name_;
  size_t pos_ = 0;
  size_t line_ = 1;
};

// === Text output

// Appends the shortest decimal form that reads back to the same double.
inline void appendDouble(std::string& out, double v) {
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  out.append(buf, ptr);
}

inline void appendUint(std::string& out, uint64_t v) {
  char buf[24];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  out.append(buf, ptr);
}

// === Binary helpers (files are little endian unless `big`)

// ASCII lines "PREFIXx y z" for every vertex and "PREFIXa b c" (indices + base) for every triangle,
// as OBJ, OFF and ASCII PLY write them.
inline void appendVertexLines(std::string& out, const TriMesh& mesh, const char* prefix) {
  for (const Vec3& p : mesh.positions) {
    out += prefix;
    appendDouble(out, p.x);
    out += ' ';
    appendDouble(out, p.y);
    out += ' ';
    appendDouble(out, p.z);
    out += '\n';
  }
}
inline void appendTriangleLines(std::string& out, const TriMesh& mesh, const char* prefix, uint64_t base) {
  for (const Tri& t : mesh.triangles) {
    out += prefix;
    appendUint(out, t[0] + base);
    out += ' ';
    appendUint(out, t[1] + base);
    out += ' ';
    appendUint(out, t[2] + base);
    out += '\n';
  }
}

template <class T>
inline T loadScalar(const char* p, bool big = false) {
  static_assert(std::is_trivially_copyable_v<T>);
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (big != (std::endian::native == std::endian::big)) {
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  }
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

template <class T>
inline void appendScalar(std::string& out, T v) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) {
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  }
  out.append(reinterpret_cast<const char*>(b), sizeof(T));
}

// Throws IoError unless every coordinate fits a float (binary STL, glTF).
void requireFloatRange(const TriMesh& mesh, const std::string& name);

// Throws IoError (not GeometryError) for an index out of range or a non-finite coordinate: what writers check first.
void requireWritable(const TriMesh& mesh, const std::string& name);

// Unit normal of a triangle, or zero when degenerate.
Vec3 triangleNormal(const Vec3& a, const Vec3& b, const Vec3& c);

// === Exact welding (STL): identical coordinates -> one vertex

// Returns the welded mesh; vertices are numbered in order of first appearance. -0 and +0 weld together; callers have
// already refused non-finite values.
// records: nTriangles binary STL records of 50 bytes (normal, 3 corners as little-endian float, attribute).
TriMesh weldStlRecords(const char* records, size_t nTriangles);
// corners: 3 coordinates per corner, 3 corners per triangle, in file order.
TriMesh weldDoubleCorners(const std::vector<double>& corners);

}  // namespace engine::io
