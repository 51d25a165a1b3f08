// PLY (Stanford): ascii, binary_little_endian and binary_big_endian. Reads the "vertex" element's x, y, z (any
// scalar type) and the "face" element's "vertex_indices" (or "vertex_index") list; every other property and element
// is skipped by its declared type. Polygons are fan-triangulated. Writes doubles (exact) and int indices.

#include <cmath>

#include "mesh_io_internal.h"

namespace engine::io {

namespace {

enum class Type { Int8, Uint8, Int16, Uint16, Int32, Uint32, Float32, Float64 };

bool parseType(std::string_view s, Type& t) {
  static const std::pair<std::string_view, Type> names[] = {
      {"char", Type::Int8},     {"int8", Type::Int8},       {"uchar", Type::Uint8},    {"uint8", Type::Uint8},
      {"short", Type::Int16},   {"int16", Type::Int16},     {"ushort", Type::Uint16},  {"uint16", Type::Uint16},
      {"int", Type::Int32},     {"int32", Type::Int32},     {"uint", Type::Uint32},    {"uint32", Type::Uint32},
      {"float", Type::Float32}, {"float32", Type::Float32}, {"double", Type::Float64}, {"float64", Type::Float64}};
  for (const auto& [n, type] : names)
    if (s == n) {
      t = type;
      return true;
    }
  return false;
}

size_t sizeOf(Type t) {
  switch (t) {
    case Type::Int8:
    case Type::Uint8: return 1;
    case Type::Int16:
    case Type::Uint16: return 2;
    case Type::Int32:
    case Type::Uint32:
    case Type::Float32: return 4;
    case Type::Float64: return 8;
  }
  return 1;
}

bool isInteger(Type t) { return t != Type::Float32 && t != Type::Float64; }

struct Property {
  std::string name;
  Type type = Type::Float32;  // the item type for lists
  bool isList = false;
  Type countType = Type::Uint8;
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> properties;
};

enum class Encoding { Ascii, BinaryLittle, BinaryBig };

// Reads one value of a declared type from a binary body, refusing to read past the end.
class BinaryBody {
 public:
  BinaryBody(std::string_view bytes, size_t pos, bool big, const std::string& name)
      : bytes_(bytes), pos_(pos), big_(big), name_(name) {}
  size_t remaining() const { return bytes_.size() - pos_; }
  double value(Type t, const char* what) {
    const size_t n = sizeOf(t);
    if (remaining() < n) fail(name_, std::string("truncated PLY body while reading ") + what);
    const char* p = bytes_.data() + pos_;
    pos_ += n;
    switch (t) {
      case Type::Int8: return double(loadScalar<int8_t>(p, big_));
      case Type::Uint8: return double(loadScalar<uint8_t>(p, big_));
      case Type::Int16: return double(loadScalar<int16_t>(p, big_));
      case Type::Uint16: return double(loadScalar<uint16_t>(p, big_));
      case Type::Int32: return double(loadScalar<int32_t>(p, big_));
      case Type::Uint32: return double(loadScalar<uint32_t>(p, big_));
      case Type::Float32: return double(loadScalar<float>(p, big_));
      case Type::Float64: return loadScalar<double>(p, big_);
    }
    return 0.0;
  }

 private:
  std::string_view bytes_;
  size_t pos_;
  bool big_;
  const std::string& name_;
};

// Reads one whitespace-separated value; integer types must be written as integers.
class AsciiBody {
 public:
  explicit AsciiBody(TextCursor& in) : in_(in) {}
  size_t remaining() const { return in_.remaining(); }
  double value(Type t, const char* what) {
    std::string_view tok = in_.token();
    if (tok.empty()) in_.failHere(std::string("truncated PLY body while reading ") + what);
    if (isInteger(t)) {
      int64_t i = 0;
      if (!parseInt(tok, i))
        in_.failHere(std::string("expected an integer for ") + what + ", found '" + excerpt(tok) + "'");
      return double(i);
    }
    double v = 0.0;
    if (!parseDouble(tok, v))
      in_.failHere(std::string("expected a number for ") + what + ", found '" + excerpt(tok) + "'");
    return v;
  }

 private:
  TextCursor& in_;
};

// A list length or index read as double: integral by type, here checked to be in [0, limit].
uint64_t toCount(double v, uint64_t limit, const std::string& name, const char* what) {
  if (!(v >= 0.0) || v > double(limit)) {
    std::string shown;
    appendDouble(shown, v);
    fail(name, std::string("PLY ") + what + " " + shown + " out of range");
  }
  return uint64_t(v);
}

template <class Body>
void readBody(Body& body, const std::vector<Element>& elements, TriMesh& mesh, const std::string& name) {
  std::vector<uint32_t> polygon;
  uint64_t nVertices = 0;
  bool sawVertices = false;
  for (const Element& e : elements) {
    const bool isVertex = e.name == "vertex" && !sawVertices;
    const bool isFace = e.name == "face";
    int xyz[3] = {-1, -1, -1};
    int indices = -1;
    for (size_t p = 0; p < e.properties.size(); ++p) {
      const Property& prop = e.properties[p];
      if (isVertex && !prop.isList) {
        if (prop.name == "x") xyz[0] = int(p);
        if (prop.name == "y") xyz[1] = int(p);
        if (prop.name == "z") xyz[2] = int(p);
      }
      if (isFace && prop.isList && indices < 0 && (prop.name == "vertex_indices" || prop.name == "vertex_index"))
        indices = int(p);
    }
    if (isVertex) {
      if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0) fail(name, "PLY vertex element lacks scalar x, y and z properties");
      sawVertices = true;
      nVertices = e.count;
      mesh.positions.reserve(size_t(e.count));
    }
    if (isFace) {
      if (indices < 0) fail(name, "PLY face element has no vertex_indices list");
      mesh.triangles.reserve(size_t(e.count));
    }
    for (uint64_t item = 0; item < e.count; ++item) {
      double coord[3] = {0, 0, 0};
      for (size_t p = 0; p < e.properties.size(); ++p) {
        const Property& prop = e.properties[p];
        if (!prop.isList) {
          double v = body.value(prop.type, "a property");
          if (isVertex)
            for (int k = 0; k < 3; ++k)
              if (xyz[k] == int(p)) coord[k] = v;
          continue;
        }
        const uint64_t n = toCount(body.value(prop.countType, "a list length"), body.remaining(), name, "list length");
        if (isFace && int(p) == indices) {
          polygon.clear();
          for (uint64_t j = 0; j < n; ++j) {
            const uint64_t i = toCount(body.value(prop.type, "a vertex index"), std::numeric_limits<uint32_t>::max(),
                                       name, "vertex index");
            polygon.push_back(uint32_t(i));
          }
          if (polygon.size() < 3)
            fail(name, "PLY face " + std::to_string(item) + " has " + std::to_string(polygon.size()) + " vertices");
          for (size_t j = 1; j + 1 < polygon.size(); ++j)
            mesh.triangles.push_back({polygon[0], polygon[j], polygon[j + 1]});
        } else {
          for (uint64_t j = 0; j < n; ++j) body.value(prop.type, "a list item");
        }
      }
      if (isVertex) {
        if (!std::isfinite(coord[0]) || !std::isfinite(coord[1]) || !std::isfinite(coord[2]))
          fail(name, "PLY vertex " + std::to_string(item) + " has a non-finite coordinate");
        mesh.positions.emplace_back(coord[0], coord[1], coord[2]);
      }
    }
  }
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (uint32_t v : mesh.triangles[t])
      if (v >= nVertices)
        fail(name, "PLY face " + std::to_string(t) + " refers to vertex " + std::to_string(v) + " of " +
                       std::to_string(nVertices));
}

}  // namespace

TriMesh readPly(std::string_view bytes, const std::string& name) {
  if (bytes.substr(0, 3) != "ply" || (bytes.size() > 3 && bytes[3] != '\n' && bytes[3] != '\r'))
    fail(name, "not a PLY file (no 'ply' magic line)");
  TextCursor in(bytes, name);
  in.skipLine();
  bool sawFormat = false;
  Encoding encoding = Encoding::Ascii;
  std::vector<Element> elements;
  for (;;) {
    if (in.atEnd()) fail(name, "PLY header has no 'end_header'");
    std::string_view key = in.lineToken();
    if (key.empty() || key == "comment" || key == "obj_info") {
      in.skipLine();
      continue;
    }
    if (key == "end_header") {
      if (!in.lineToken().empty()) in.failHere("unexpected text after 'end_header'");
      in.skipLine();
      break;
    }
    if (key == "format") {
      std::string_view f = in.lineToken();
      if (f == "ascii")
        encoding = Encoding::Ascii;
      else if (f == "binary_little_endian")
        encoding = Encoding::BinaryLittle;
      else if (f == "binary_big_endian")
        encoding = Encoding::BinaryBig;
      else
        in.failHere("unknown PLY format " + TextCursor::describe(f));
      if (in.lineToken() != "1.0") in.failHere("unsupported PLY version (expected 1.0)");
      sawFormat = true;
    } else if (key == "element") {
      Element e;
      e.name = std::string(in.lineToken());
      std::string_view c = in.lineToken();
      int64_t count = 0;
      if (e.name.empty() || !parseInt(c, count)) in.failHere("expected 'element NAME COUNT'");
      if (count < 0) in.failHere("negative count " + std::to_string(count) + " for element '" + excerpt(e.name) + "'");
      e.count = uint64_t(count);
      elements.push_back(std::move(e));
    } else if (key == "property") {
      if (elements.empty()) in.failHere("property before any element");
      Property p;
      std::string_view t = in.lineToken();
      if (t == "list") {
        if (!parseType(in.lineToken(), p.countType) || !parseType(in.lineToken(), p.type))
          in.failHere("unknown type in list property");
        if (!isInteger(p.countType)) in.failHere("list length type must be an integer type");
        p.isList = true;
      } else if (!parseType(t, p.type)) {
        in.failHere("unknown property type " + TextCursor::describe(t));
      }
      p.name = std::string(in.lineToken());
      if (p.name.empty()) in.failHere("property without a name");
      elements.back().properties.push_back(std::move(p));
    } else {
      in.failHere("unknown PLY header line '" + excerpt(key) + "'");
    }
    in.skipLine();
  }
  if (!sawFormat) fail(name, "PLY header has no 'format' line");

  // Check the declared counts against the bytes left before anything is reserved.
  uint64_t remaining = in.remaining();
  bool vertexFound = false;
  for (const Element& e : elements) {
    if (e.properties.empty()) fail(name, "PLY element '" + excerpt(e.name) + "' has no properties");
    uint64_t minItem = 0;
    for (const Property& p : e.properties) {
      if (encoding == Encoding::Ascii)
        minItem += 2;  // one character and a separator
      else
        minItem += p.isList ? sizeOf(p.countType) : sizeOf(p.type);
    }
    const uint64_t slack = encoding == Encoding::Ascii ? 1 : 0;  // the last value needs no separator
    if (e.count > (remaining + slack) / minItem)
      fail(name, "PLY declares " + std::to_string(e.count) + " " + excerpt(e.name) + " items, more than the " +
                     std::to_string(remaining) + " bytes left can hold");
    remaining -= std::min(remaining, e.count * minItem);
    if (e.name == "vertex" && !vertexFound) {
      vertexFound = true;
      if (e.count > std::numeric_limits<uint32_t>::max()) fail(name, "too many vertices for 32-bit indices");
    }
  }
  if (!vertexFound) fail(name, "PLY file has no vertex element");

  TriMesh mesh;
  if (encoding == Encoding::Ascii) {
    AsciiBody body(in);
    readBody(body, elements, mesh, name);
  } else {
    BinaryBody body(bytes, in.pos(), encoding == Encoding::BinaryBig, name);
    readBody(body, elements, mesh, name);
  }
  return mesh;
}

std::string writePly(const TriMesh& mesh, bool ascii) {
  std::string out;
  const bool smallIndices = mesh.positions.size() <= size_t(std::numeric_limits<int32_t>::max());
  out += "ply\nformat ";
  out += ascii ? "ascii" : "binary_little_endian";
  out += " 1.0\ncomment written by skullcut\nelement vertex ";
  appendUint(out, mesh.positions.size());
  out += "\nproperty double x\nproperty double y\nproperty double z\nelement face ";
  appendUint(out, mesh.triangles.size());
  out += smallIndices ? "\nproperty list uchar int vertex_indices\nend_header\n"
                      : "\nproperty list uchar uint vertex_indices\nend_header\n";
  if (ascii) {
    out.reserve(out.size() + mesh.positions.size() * 64 + mesh.triangles.size() * 24);
    appendVertexLines(out, mesh, "");
    appendTriangleLines(out, mesh, "3 ", 0);
    return out;
  }
  out.reserve(out.size() + mesh.positions.size() * 24 + mesh.triangles.size() * 13);
  for (const Vec3& p : mesh.positions) {
    appendScalar<double>(out, p.x);
    appendScalar<double>(out, p.y);
    appendScalar<double>(out, p.z);
  }
  for (const Tri& t : mesh.triangles) {
    appendScalar<uint8_t>(out, 3);
    for (uint32_t v : t) appendScalar<uint32_t>(out, v);  // same bits as int below 2^31
  }
  return out;
}

}  // namespace engine::io
