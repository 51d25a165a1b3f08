// Geomview OFF: a header keyword ("OFF", or with prefixes "ST", "C", "N", "4", "n": "COFF", "NOFF", "CNOFF",
// "STOFF"...), then "nV nF nE", nV vertex lines "x y z [normal] [colour] [texture]" and nF face lines "n i1 .. in
// [colour]".
// '#' starts a comment anywhere. Extra values on a vertex or face line are skipped, so per-vertex normals and colours
// and per-face colours are ignored. Polygons are fan-triangulated. 4D ("4OFF") and binary OFF are refused.

#include <cmath>

#include "mesh_io_internal.h"

namespace engine::io {

namespace {

// Skips blank and comment lines, leaving the cursor at the start of the next line holding data.
void skipToData(TextCursor& in) { in.skipSpace(true); }

}  // namespace

TriMesh readOff(std::string_view bytes, const std::string& name) {
  TextCursor in(bytes, name);
  std::string_view key = in.token(true);
  if (key.size() < 3 || key.substr(key.size() - 3) != "OFF")
    in.failHere("expected an OFF header keyword, found " + TextCursor::describe(key));
  std::string_view prefix = key.substr(0, key.size() - 3);
  if (prefix.substr(0, 2) == "ST") prefix.remove_prefix(2);
  if (!prefix.empty() && prefix[0] == 'C') prefix.remove_prefix(1);
  if (!prefix.empty() && prefix[0] == 'N') prefix.remove_prefix(1);
  if (!prefix.empty() && prefix[0] == '4') in.failHere("4D OFF is not supported");
  if (!prefix.empty() && prefix[0] == 'n') {
    // "nOFF": the dimension follows the keyword.
    int64_t dim = in.integer(true, "the dimension of an nOFF file");
    if (dim != 3) in.failHere("nOFF of dimension " + std::to_string(dim) + " is not supported");
    prefix.remove_prefix(1);
  }
  if (!prefix.empty()) in.failHere("unknown OFF header keyword '" + excerpt(key) + "'");
  {
    TextCursor peek = in;
    if (peek.token(true) == "BINARY") in.failHere("binary OFF is not supported");
  }
  const int64_t nv = in.integer(true, "the vertex count");
  const int64_t nf = in.integer(true, "the face count");
  in.integer(true, "the edge count");
  in.skipLine();
  if (nv < 0 || nf < 0) in.failHere("negative vertex or face count");
  if (nv > int64_t(std::numeric_limits<uint32_t>::max())) in.failHere("too many vertices for 32-bit indices");
  // A vertex line needs at least 6 bytes ("0 0 0\n"), a face line at least 8 ("3 0 1 2\n").
  const uint64_t minBytes = uint64_t(nv) * 6 + uint64_t(nf) * 8;
  if (minBytes > uint64_t(in.remaining()) + 1)
    in.failHere("declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) + " faces, but only " +
                std::to_string(in.remaining()) + " bytes follow");

  TriMesh mesh;
  mesh.positions.reserve(size_t(nv));
  mesh.triangles.reserve(size_t(nf));
  for (int64_t v = 0; v < nv; ++v) {
    skipToData(in);
    double xyz[3];
    for (double& c : xyz) {
      std::string_view t = in.lineToken();
      if (!parseDouble(t, c))
        in.failHere("vertex " + std::to_string(v) + ": expected a coordinate, found " + TextCursor::describe(t));
      if (!std::isfinite(c)) in.failHere("vertex " + std::to_string(v) + " has a non-finite coordinate");
    }
    mesh.positions.emplace_back(xyz[0], xyz[1], xyz[2]);
    in.skipLine();
  }
  std::vector<uint32_t> polygon;
  for (int64_t f = 0; f < nf; ++f) {
    skipToData(in);
    std::string_view t = in.lineToken();
    int64_t k = 0;
    if (!parseInt(t, k))
      in.failHere("face " + std::to_string(f) + ": expected a vertex count, found " + TextCursor::describe(t));
    if (k < 3) in.failHere("face " + std::to_string(f) + " has " + std::to_string(k) + " vertices");
    // Each index needs at least two bytes; refuse counts the rest of the file cannot hold before looping.
    if (uint64_t(k) > uint64_t(in.remaining()) / 2 + 1)
      in.failHere("face " + std::to_string(f) + " declares " + std::to_string(k) +
                  " vertices, more than the file holds");
    polygon.clear();
    for (int64_t j = 0; j < k; ++j) {
      t = in.lineToken();
      int64_t i = 0;
      if (!parseInt(t, i))
        in.failHere("face " + std::to_string(f) + ": expected a vertex index, found " + TextCursor::describe(t));
      if (i < 0 || i >= nv)
        in.failHere("face " + std::to_string(f) + " refers to vertex " + std::to_string(i) + " of " +
                    std::to_string(nv));
      polygon.push_back(uint32_t(i));
    }
    for (size_t j = 1; j + 1 < polygon.size(); ++j) mesh.triangles.push_back({polygon[0], polygon[j], polygon[j + 1]});
    in.skipLine();  // per-face colour
  }
  return mesh;
}

std::string writeOff(const TriMesh& mesh) {
  std::string out;
  out.reserve(mesh.positions.size() * 64 + mesh.triangles.size() * 24 + 64);
  out += "OFF\n";
  appendUint(out, mesh.positions.size());
  out += ' ';
  appendUint(out, mesh.triangles.size());
  out += " 0\n";
  appendVertexLines(out, mesh, "");
  appendTriangleLines(out, mesh, "3 ", 0);
  return out;
}

}  // namespace engine::io
