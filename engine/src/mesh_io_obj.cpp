// Wavefront OBJ: "v x y z [w | r g b]" and "f a b c ..." lines; face corners are "v", "v/vt", "v/vt/vn" or "v//vn",
// 1-based, negative = relative to the vertices read so far. Polygons are fan-triangulated; every other line (vt,
// vn, g, o, s, usemtl, l, p, comments) is ignored.

#include <cmath>

#include "mesh_io_internal.h"

namespace engine::io {

TriMesh readObj(std::string_view bytes, const std::string& name) {
  TriMesh mesh;
  TextCursor in(bytes, name);
  std::vector<uint32_t> polygon;
  bool sawVertexOrFace = false;
  while (!in.atEnd()) {
    std::string_view key = in.lineToken();
    if (key == "v") {
      sawVertexOrFace = true;
      double xyz[3];
      for (double& c : xyz) {
        std::string_view t = in.lineToken();
        if (!parseDouble(t, c)) in.failHere("expected a vertex coordinate, found " + TextCursor::describe(t));
        if (!std::isfinite(c)) in.failHere("non-finite vertex coordinate");
      }
      if (mesh.positions.size() >= std::numeric_limits<uint32_t>::max()) in.failHere("too many vertices");
      mesh.positions.emplace_back(xyz[0], xyz[1], xyz[2]);
    } else if (key == "f") {
      sawVertexOrFace = true;
      polygon.clear();
      for (;;) {
        std::string_view t = in.lineToken();
        if (t.empty()) break;
        std::string_view index = t.substr(0, t.find('/'));
        int64_t i = 0;
        if (!parseInt(index, i)) in.failHere("expected a vertex index, found " + TextCursor::describe(t));
        const int64_t n = int64_t(mesh.positions.size());
        if (i < 0) {
          if (-i > n) in.failHere("relative index " + std::to_string(i) + " reaches before the first vertex");
          i += n;
        } else if (i == 0) {
          in.failHere("vertex index 0 (OBJ indices start at 1)");
        } else {
          if (i > int64_t(std::numeric_limits<uint32_t>::max()))
            in.failHere("vertex index " + std::to_string(i) + " out of range");
          i -= 1;  // checked against the final vertex count below: OBJ allows forward references
        }
        polygon.push_back(uint32_t(i));
      }
      if (polygon.size() < 3) in.failHere("face with " + std::to_string(polygon.size()) + " vertices");
      for (size_t k = 1; k + 1 < polygon.size(); ++k)
        mesh.triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
    }
    in.skipLine();
  }
  if (!sawVertexOrFace) fail(name, "no 'v' or 'f' lines: not an OBJ mesh");
  const size_t n = mesh.positions.size();
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (uint32_t v : mesh.triangles[t])
      if (v >= n)
        fail(name, "face " + std::to_string(t) + " refers to vertex " + std::to_string(uint64_t(v) + 1) + " of " +
                       std::to_string(n));
  return mesh;
}

std::string writeObj(const TriMesh& mesh) {
  std::string out;
  out.reserve(mesh.positions.size() * 64 + mesh.triangles.size() * 24 + 64);
  out += "# skullcut\n";
  appendVertexLines(out, mesh, "v ");
  appendTriangleLines(out, mesh, "f ", 1);
  return out;
}

}  // namespace engine::io
