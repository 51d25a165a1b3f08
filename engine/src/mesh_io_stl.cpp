// STL, binary and ASCII. Binary: 80-byte header, uint32 count, 50 bytes per triangle (normal, 3 corners as float,
// uint16 attribute). A file whose size is exactly 84 + 50 n is binary even when its header starts with "solid" (many
// exporters write that); otherwise a file starting with "solid" is ASCII.

#include <cmath>

#include "mesh_io_internal.h"

namespace engine::io {

namespace {

constexpr size_t kHeader = 84;
constexpr size_t kRecord = 50;

bool looksAscii(std::string_view bytes) {
  size_t i = 0;
  while (i < bytes.size() && isSpace(bytes[i])) ++i;
  return bytes.substr(i, 5) == "solid";
}

TriMesh readBinary(std::string_view bytes, const std::string& name) {
  if (bytes.size() < kHeader)
    fail(name, "binary STL shorter than its 84-byte header (" + std::to_string(bytes.size()) + " bytes)");
  const uint64_t n = loadScalar<uint32_t>(bytes.data() + 80);
  const uint64_t expected = kHeader + kRecord * n;
  if (expected != bytes.size())
    fail(name, "binary STL declares " + std::to_string(n) + " triangles, which need " + std::to_string(expected) +
                   " bytes, but the file has " + std::to_string(bytes.size()));
  if (3 * n > std::numeric_limits<uint32_t>::max()) fail(name, "too many triangles for 32-bit vertex indices");
  const char* records = bytes.data() + kHeader;
  for (uint64_t t = 0; t < n; ++t)
    for (int k = 0; k < 9; ++k)
      if (!std::isfinite(loadScalar<float>(records + kRecord * t + 12 + 4 * k)))
        fail(name, "triangle " + std::to_string(t) + " has a non-finite coordinate");
  return weldStlRecords(records, size_t(n));
}

TriMesh readAscii(std::string_view bytes, const std::string& name) {
  TextCursor in(bytes, name);
  std::vector<double> corners;
  // Each facet needs far more than 100 bytes of text; bound the reservation by the length.
  corners.reserve(std::min<size_t>(bytes.size() / 100 * 9, size_t(1) << 26));
  bool sawSolid = false;
  for (;;) {
    std::string_view t = in.token();
    if (t.empty()) {
      if (!sawSolid) fail(name, "ASCII STL without 'solid'");
      in.failHere("truncated ASCII STL: no 'endsolid'");
    }
    if (t != "solid") in.failHere("expected 'solid', found " + TextCursor::describe(t));
    sawSolid = true;
    in.skipLine();  // the solid's name
    for (;;) {
      t = in.token();
      if (t == "endsolid") {
        in.skipLine();
        break;
      }
      if (t != "facet") in.failHere("expected 'facet' or 'endsolid', found " + TextCursor::describe(t));
      if (in.token() != "normal") in.failHere("expected 'normal' after 'facet'");
      for (int k = 0; k < 3; ++k) in.number(false, "a normal coordinate");  // ignored; may be NaN in the wild
      if (in.token() != "outer" || in.token() != "loop") in.failHere("expected 'outer loop'");
      for (int c = 0; c < 3; ++c) {
        t = in.token();
        if (t != "vertex") in.failHere("expected 'vertex' (a facet has exactly 3), found " + TextCursor::describe(t));
        for (int k = 0; k < 3; ++k) {
          double v = in.number(false, "a vertex coordinate");
          if (!std::isfinite(v)) in.failHere("non-finite vertex coordinate");
          corners.push_back(v);
        }
      }
      t = in.token();
      if (t != "endloop")
        in.failHere("expected 'endloop' (a facet has exactly 3 vertices), found " + TextCursor::describe(t));
      if (in.token() != "endfacet") in.failHere("expected 'endfacet'");
    }
    in.skipSpace();
    if (in.atEnd()) break;
  }
  if (corners.size() / 3 > std::numeric_limits<uint32_t>::max()) fail(name, "too many triangles");
  return weldDoubleCorners(corners);
}

}  // namespace

TriMesh readStl(std::string_view bytes, const std::string& name) {
  if (bytes.size() >= kHeader) {
    const uint64_t n = loadScalar<uint32_t>(bytes.data() + 80);
    if (kHeader + kRecord * n == bytes.size()) return readBinary(bytes, name);
  }
  return looksAscii(bytes) ? readAscii(bytes, name) : readBinary(bytes, name);
}

std::string writeStl(const TriMesh& mesh, bool ascii, const std::string& name) {
  std::string out;
  if (ascii) {
    out.reserve(mesh.triangles.size() * 200 + 64);
    out += "solid skullcut\n";
    for (const Tri& t : mesh.triangles) {
      const Vec3& a = mesh.positions[t[0]];
      const Vec3& b = mesh.positions[t[1]];
      const Vec3& c = mesh.positions[t[2]];
      const Vec3 n = triangleNormal(a, b, c);
      out += "facet normal ";
      for (int k = 0; k < 3; ++k) {
        appendDouble(out, n[k]);
        out += k < 2 ? ' ' : '\n';
      }
      out += " outer loop\n";
      for (const Vec3* p : {&a, &b, &c}) {
        out += "  vertex ";
        for (int k = 0; k < 3; ++k) {
          appendDouble(out, (*p)[k]);
          out += k < 2 ? ' ' : '\n';
        }
      }
      out += " endloop\nendfacet\n";
    }
    out += "endsolid skullcut\n";
    return out;
  }
  requireFloatRange(mesh, name);
  if (mesh.triangles.size() > std::numeric_limits<uint32_t>::max()) fail(name, "too many triangles for binary STL");
  out.reserve(kHeader + kRecord * mesh.triangles.size());
  std::string header = "skullcut binary STL";  // must not start with "solid"
  header.resize(80, ' ');
  out += header;
  appendScalar<uint32_t>(out, uint32_t(mesh.triangles.size()));
  for (const Tri& t : mesh.triangles) {
    const Vec3& a = mesh.positions[t[0]];
    const Vec3& b = mesh.positions[t[1]];
    const Vec3& c = mesh.positions[t[2]];
    const Vec3 n = triangleNormal(a, b, c);
    for (const Vec3* p : {&n, &a, &b, &c})
      for (int k = 0; k < 3; ++k) appendScalar<float>(out, float((*p)[k]));
    appendScalar<uint16_t>(out, 0);
  }
  return out;
}

}  // namespace engine::io
