// Tests of engine/src/mesh_io*.cpp: round trips for every format on hand-built and real libcgal-demo meshes, the
// glTF output checked by tinygltf itself, format quirks (binary STL starting with "solid", OBJ relative indices,
// PLY big endian with extra properties, OFF colours), atomic writes, and a malformed corpus refused cleanly.

#include "engine/mesh_io.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <random>
#include <sstream>

// tiny_gltf.h includes "json.hpp" and the stb headers unqualified; give it the packaged paths. The implementation
// lives in the engine library (mesh_io_gltf.cpp).
#define TINYGLTF_NO_INCLUDE_JSON
#define TINYGLTF_NO_INCLUDE_STB_IMAGE
#define TINYGLTF_NO_INCLUDE_STB_IMAGE_WRITE
#include <stb/stb_image.h>
#include <stb/stb_image_write.h>
#include <tiny_gltf.h>
#include <nlohmann/json.hpp>  // first: tiny_gltf.h needs it

#include "engine/error.h"
#include "test_support.h"

namespace {

using engine::IoError;
using engine::MeshFormat;
using engine::TriMesh;
using engine::Vec3;
namespace fs = std::filesystem;

const MeshFormat kAllFormats[] = {MeshFormat::Stl,      MeshFormat::StlAscii, MeshFormat::Obj,  MeshFormat::Ply,
                                  MeshFormat::PlyAscii, MeshFormat::Off,      MeshFormat::Gltf, MeshFormat::Glb};

// Formats that store doubles in shortest round-trip form or as binary doubles, and keep vertex order.
bool keepsMeshExactly(MeshFormat f) {
  return f == MeshFormat::Obj || f == MeshFormat::Off || f == MeshFormat::Ply || f == MeshFormat::PlyAscii;
}

// Signed volume, computed here: sum of p0 . (p1 x p2) / 6 (the measures module is tested on its own).
double signedVolume(const TriMesh& m) {
  double v = 0.0;
  for (const auto& t : m.triangles) {
    const Vec3& a = m.positions[t[0]];
    const Vec3& b = m.positions[t[1]];
    const Vec3& c = m.positions[t[2]];
    v += a.x * (b.y * c.z - b.z * c.y) - a.y * (b.x * c.z - b.z * c.x) + a.z * (b.x * c.y - b.y * c.x);
  }
  return v / 6.0;
}

// The same mesh with every coordinate rounded to float: float formats then lose nothing.
TriMesh roundedToFloat(TriMesh m) {
  for (Vec3& p : m.positions) p = Vec3(double(float(p.x)), double(float(p.y)), double(float(p.z)));
  return m;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A unit cube with coordinates that are not exact in binary (0.1 steps), 8 vertices, 12 outward triangles.
TriMesh cube(double s = 0.1) {
  TriMesh m;
  for (int i = 0; i < 8; ++i) m.positions.push_back(Vec3(i & 1 ? s : 0.0, i & 2 ? s : 0.0, i & 4 ? s : 0.0) + 0.3);
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

// A closed torus of nu x nv quads (2 nu nv triangles, nu nv vertices), radii in mm.
TriMesh torus(int nu, int nv, double R = 50.0, double r = 20.0) {
  TriMesh m;
  m.positions.reserve(size_t(nu) * size_t(nv));
  const double kTwoPi = 6.283185307179586;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = kTwoPi * i / nu, v = kTwoPi * j / nv;
      m.positions.push_back(
          Vec3((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)));
    }
  m.triangles.reserve(2 * size_t(nu) * size_t(nv));
  auto id = [&](int i, int j) { return uint32_t(((i + nu) % nu) * nv + (j + nv) % nv); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

// Asserts an IoError whose one-line message names `name`.
template <class F>
void expectRefused(F&& f, const std::string& name) {
  try {
    f();
    ADD_FAILURE() << name << ": accepted, expected an IoError";
  } catch (const IoError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(name), std::string::npos) << "message does not name the file: " << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "message spans lines: " << what;
    std::cout << "  refused: " << what << "\n";
  }
}

// === Formats by name and extension

TEST(MeshIoFormat, FromPathAndName) {
  EXPECT_EQ(engine::meshFormatFromPath("a/b.stl"), MeshFormat::Stl);
  EXPECT_EQ(engine::meshFormatFromPath("B.STL"), MeshFormat::Stl);
  EXPECT_EQ(engine::meshFormatFromPath("x.obj"), MeshFormat::Obj);
  EXPECT_EQ(engine::meshFormatFromPath("x.Ply"), MeshFormat::Ply);
  EXPECT_EQ(engine::meshFormatFromPath("x.off"), MeshFormat::Off);
  EXPECT_EQ(engine::meshFormatFromPath("x.gltf"), MeshFormat::Gltf);
  EXPECT_EQ(engine::meshFormatFromPath("x.glb"), MeshFormat::Glb);
  expectRefused([] { engine::meshFormatFromPath("mesh.xyz"); }, "mesh.xyz");
  expectRefused([] { engine::meshFormatFromPath("noextension"); }, "noextension");
  for (MeshFormat f : kAllFormats) EXPECT_EQ(engine::parseMeshFormat(engine::meshFormatName(f)), f);
  EXPECT_EQ(engine::parseMeshFormat("stl-ascii"), MeshFormat::StlAscii);
  EXPECT_EQ(engine::parseMeshFormat("ply-ascii"), MeshFormat::PlyAscii);
  expectRefused([] { engine::parseMeshFormat("vrml"); }, "vrml");
}

// === Round trips

// Write, read back: counts equal, volume equal to 1e-9 relative; exact formats give the identical mesh.
void checkRoundTrip(const TriMesh& original, const std::string& label) {
  const std::string dir = test::scratchDir("mesh_io_round_trip");
  const TriMesh floatExact = roundedToFloat(original);
  const double volume = signedVolume(original);
  for (MeshFormat f : kAllFormats) {
    SCOPED_TRACE(label + " as " + engine::meshFormatName(f));
    const std::string path = dir + "/" + label + "-" + engine::meshFormatName(f) + engine::meshFormatExtension(f);
    const bool exact = keepsMeshExactly(f) || f == MeshFormat::StlAscii;
    const TriMesh& source = exact ? original : floatExact;
    engine::writeMesh(source, path, f);
    const TriMesh back = engine::readMesh(path);
    back.validate();
    EXPECT_EQ(back.nTriangles(), source.nTriangles());
    EXPECT_EQ(back.nVertices(), source.nVertices());
    const double expected = exact ? volume : signedVolume(floatExact);
    EXPECT_NEAR(signedVolume(back), expected, 1e-9 * std::abs(expected) + 1e-300);
    if (keepsMeshExactly(f)) {
      EXPECT_TRUE(back == source) << "not bit-identical";
    }
    // The in-memory entry points agree with the file ones.
    const TriMesh fromMemory = engine::readMeshFromMemory(readFile(path), f, path);
    EXPECT_TRUE(fromMemory == back);
    EXPECT_EQ(engine::writeMeshToMemory(source, f), readFile(path));
  }
}

TEST(MeshIoRoundTrip, HandBuiltCube) { checkRoundTrip(cube(), "cube"); }

TEST(MeshIoRoundTrip, Torus) { checkRoundTrip(torus(40, 30), "torus"); }

TEST(MeshIoRoundTrip, RealCgalMeshes) {
  for (const std::string name : {"cube", "elephant", "sphere", "femur", "bones"}) {
    const std::string path = test::cgalDataDir() + "/meshes/" + name + ".off";
    if (!fs::exists(path)) SKULLCUT_SKIP() << "libcgal-demo mesh missing: " << path;
    std::cout << name << "\n";
    const TriMesh mesh = engine::readMesh(path);
    ASSERT_GT(mesh.nTriangles(), 0u) << name;
    mesh.validate();
    checkRoundTrip(mesh, name);
  }
}

TEST(MeshIoRoundTrip, EmptyMeshInStructuredFormats) {
  // Formats with a header can hold zero triangles; OBJ without any v/f line is refused as "not an OBJ mesh".
  const TriMesh empty;
  for (MeshFormat f : {MeshFormat::Stl, MeshFormat::StlAscii, MeshFormat::Ply, MeshFormat::PlyAscii, MeshFormat::Off,
                       MeshFormat::Gltf, MeshFormat::Glb}) {
    const TriMesh back = engine::readMeshFromMemory(engine::writeMeshToMemory(empty, f), f);
    EXPECT_TRUE(back.empty()) << engine::meshFormatName(f);
  }
}

// === glTF checked by tinygltf itself

TEST(MeshIoGltf, GlbAndGltfLoadInTinygltfWithoutWarnings) {
  const std::string dir = test::scratchDir("mesh_io_gltf");
  const TriMesh mesh = torus(24, 12);
  for (MeshFormat f : {MeshFormat::Glb, MeshFormat::Gltf}) {
    const std::string path = dir + "/torus" + engine::meshFormatExtension(f);
    engine::writeMesh(mesh, path);
    tinygltf::TinyGLTF loader;
    tinygltf::Model model;
    std::string err, warn;
    const bool ok = f == MeshFormat::Glb ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                                         : loader.LoadASCIIFromFile(&model, &err, &warn, path);
    EXPECT_TRUE(ok) << path;
    EXPECT_EQ(err, "") << path;
    EXPECT_EQ(warn, "") << path;
    ASSERT_EQ(model.meshes.size(), 1u);
    const tinygltf::Primitive& prim = model.meshes[0].primitives.at(0);
    EXPECT_EQ(prim.mode, TINYGLTF_MODE_TRIANGLES);
    const tinygltf::Accessor& pos = model.accessors.at(size_t(prim.attributes.at("POSITION")));
    EXPECT_EQ(pos.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
    EXPECT_EQ(pos.type, TINYGLTF_TYPE_VEC3);
    EXPECT_EQ(pos.count, mesh.nVertices());
    ASSERT_EQ(pos.minValues.size(), 3u);  // required by the glTF spec for POSITION
    ASSERT_EQ(pos.maxValues.size(), 3u);
    EXPECT_NEAR(pos.maxValues[2], 20.0, 1e-5);  // the torus' tube radius
    EXPECT_TRUE(prim.attributes.count("NORMAL"));
    const tinygltf::Accessor& idx = model.accessors.at(size_t(prim.indices));
    EXPECT_EQ(idx.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
    EXPECT_EQ(idx.count, 3 * mesh.nTriangles());
  }
}

TEST(MeshIoGltf, NodeTransformsAreApplied) {
  // Two instances of one mesh, one translated by +10 in x and one mirrored (scale -1 in x, so its triangles are
  // flipped back to keep the volume positive): the result holds both, and the volume doubles.
  const TriMesh c = roundedToFloat(cube(1.0));
  const std::string glb = engine::writeMeshToMemory(c, MeshFormat::Gltf);
  nlohmann::json j = nlohmann::json::parse(glb);
  j["nodes"] = nlohmann::json::array({{{"mesh", 0}, {"translation", {10.0, 0.0, 0.0}}},
                                      {{"children", {2}}},
                                      {{"mesh", 0}, {"scale", {-1.0, 1.0, 1.0}}}});
  j["scenes"][0]["nodes"] = {0, 1};
  const TriMesh both = engine::readMeshFromMemory(j.dump(), MeshFormat::Gltf);
  ASSERT_EQ(both.nTriangles(), 2 * c.nTriangles());
  EXPECT_NEAR(signedVolume(both), 2 * signedVolume(c), 1e-12);
  EXPECT_GT(both.bounds().hi.x, 10.0);
  EXPECT_LT(both.bounds().lo.x, -1.0);
}

TEST(MeshIoGltf, ExternalBufferBesideTheFileButNotFromMemory) {
  // A .gltf whose buffer is a separate .bin: read from its folder by readMesh, refused by readMeshFromMemory, which
  // never touches the file system.
  const std::string dir = test::scratchDir("mesh_io_gltf_external");
  const float pos[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  const uint32_t idx[12] = {0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2};
  std::string bin(reinterpret_cast<const char*>(pos), sizeof(pos));
  bin.append(reinterpret_cast<const char*>(idx), sizeof(idx));
  { std::ofstream(dir + "/tet.bin", std::ios::binary) << bin; }
  const nlohmann::json j = {{"asset", {{"version", "2.0"}}},
                            {"buffers", {{{"uri", "tet.bin"}, {"byteLength", bin.size()}}}},
                            {"bufferViews",
                             {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
                              {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 48}}}},
                            {"accessors",
                             {{{"bufferView", 0},
                               {"componentType", 5126},
                               {"type", "VEC3"},
                               {"count", 4},
                               {"min", {0, 0, 0}},
                               {"max", {1, 1, 1}}},
                              {{"bufferView", 1}, {"componentType", 5125}, {"type", "SCALAR"}, {"count", 12}}}},
                            {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}}};
  { std::ofstream(dir + "/tet.gltf") << j.dump(); }
  const TriMesh tet = engine::readMesh(dir + "/tet.gltf");  // no scene: every primitive, untransformed
  EXPECT_EQ(tet.nVertices(), 4u);
  EXPECT_EQ(tet.nTriangles(), 4u);
  EXPECT_NEAR(signedVolume(tet), 1.0 / 6.0, 1e-15);  // outward orientation kept
  expectRefused([&] { engine::readMeshFromMemory(j.dump(), MeshFormat::Gltf, "tet-in-memory.gltf"); },
                "tet-in-memory.gltf");
}

// === Format quirks

TEST(MeshIoStl, BinaryStartingWithSolidIsReadAsBinary) {
  // Many exporters write "solid" at the start of a binary header; the size 84 + 50 n decides.
  std::string bytes = engine::writeMeshToMemory(roundedToFloat(cube()), MeshFormat::Stl);
  std::memcpy(bytes.data(), "solid exported by a careless tool", 33);
  ASSERT_EQ(bytes.size(), 84u + 50u * 12u);
  const TriMesh back = engine::readMeshFromMemory(bytes, MeshFormat::Stl, "solid.stl");
  EXPECT_EQ(back.nTriangles(), 12u);
  EXPECT_EQ(back.nVertices(), 8u);  // welded: each cube corner is shared by 3 to 6 triangles
}

TEST(MeshIoStl, WeldsExactlyIncludingSignedZero) {
  // Two triangles sharing an edge, one written with -0: identical coordinates, so 4 vertices, not 6 or 5.
  const std::string ascii =
      "solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n"
      " endfacet\n facet normal 0 0 1\n  outer loop\n   vertex 1 0 0\n   vertex 1 1 0\n   vertex -0 1.0 0\n"
      "  endloop\n endfacet\nendsolid t\n";
  const TriMesh m = engine::readMeshFromMemory(ascii, MeshFormat::StlAscii);
  EXPECT_EQ(m.nVertices(), 4u);
  EXPECT_EQ(m.nTriangles(), 2u);
  // Nearly identical is not identical: welding is exact, tolerance belongs to repair.
  std::string apart = ascii;
  apart.replace(apart.find("1.0"), 3, "1.0000000001");
  EXPECT_EQ(engine::readMeshFromMemory(apart, MeshFormat::StlAscii).nVertices(), 5u);
}

TEST(MeshIoObj, RelativeIndicesPolygonsAndCornerForms) {
  // A quad with v//vn corners, a triangle with relative indices, a pentagon with v/vt/vn corners: 2 + 1 + 3 triangles.
  const std::string obj =
      "# test\nmtllib x.mtl\no thing\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\ng a\ns 1\n"
      "f 1//1 2//1 3//1 4//1\n"
      "v 2 0 0 1.0\nv 3 0 0 0.5 0.5 0.5\n"
      "f -1 -2 -4\n"
      "usemtl m\nf 1/1/1 2/1/1 5/1/1 6/1 3\nl 1 2\n";
  const TriMesh m = engine::readMeshFromMemory(obj, MeshFormat::Obj);
  ASSERT_EQ(m.nVertices(), 6u);
  ASSERT_EQ(m.nTriangles(), 6u);
  EXPECT_EQ(m.triangles[0], (engine::Tri{0, 1, 2}));
  EXPECT_EQ(m.triangles[1], (engine::Tri{0, 2, 3}));
  EXPECT_EQ(m.triangles[2], (engine::Tri{5, 4, 2}));  // -1 is the latest vertex (6th), -4 the third
  EXPECT_EQ(m.triangles[5], (engine::Tri{0, 5, 2}));
}

TEST(MeshIoPly, BigEndianWithExtraPropertiesAndElements) {
  // Vertex with a uchar colour between y and z and a list property, face with an int count and a trailing float,
  // an extra "edge" element: everything not x, y, z and vertex_indices is skipped by its type.
  std::string ply =
      "ply\nformat binary_big_endian 1.0\ncomment hand-built\nelement vertex 4\nproperty float x\nproperty double y\n"
      "property uchar red\nproperty float z\nproperty list uchar short extra\nelement face 1\n"
      "property list int uint vertex_indices\nproperty float quality\nelement edge 1\nproperty int a\nproperty int b\n"
      "end_header\n";
  auto be = [&](const void* p, size_t n) {
    for (size_t i = 0; i < n; ++i) ply += static_cast<const char*>(p)[n - 1 - i];
  };
  const float xs[4] = {0, 1, 1, 0};
  const double ys[4] = {0, 0, 1, 1};
  for (int v = 0; v < 4; ++v) {
    be(&xs[v], 4);
    be(&ys[v], 8);
    ply += char(200);
    const float z = 0.5f;
    be(&z, 4);
    ply += char(2);
    const int16_t e[2] = {7, 8};
    be(&e[0], 2);
    be(&e[1], 2);
  }
  const int32_t four = 4;
  be(&four, 4);
  for (uint32_t i : {0u, 1u, 2u, 3u}) be(&i, 4);
  const float q = 1.5f;
  be(&q, 4);
  const int32_t ab[2] = {0, 1};
  be(&ab[0], 4);
  be(&ab[1], 4);
  const TriMesh m = engine::readMeshFromMemory(ply, MeshFormat::Ply);
  ASSERT_EQ(m.nVertices(), 4u);
  ASSERT_EQ(m.nTriangles(), 2u);  // the quad, fan-triangulated
  EXPECT_EQ(m.positions[2], Vec3(1, 1, 0.5));
  EXPECT_EQ(m.triangles[1], (engine::Tri{0, 2, 3}));
}

TEST(MeshIoPly, AsciiWithColoursAndUcharCounts) {
  const std::string ply =
      "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n"
      "property uchar red\r\nelement face 1\r\nproperty list uchar int vertex_index\r\nend_header\r\n"
      "0 0 0 255\r\n1 0 0 0\r\n0 1 0 12\r\n3 0 1 2\r\n";
  const TriMesh m = engine::readMeshFromMemory(ply, MeshFormat::PlyAscii);
  EXPECT_EQ(m.nVertices(), 3u);
  EXPECT_EQ(m.nTriangles(), 1u);
}

TEST(MeshIoOff, HeaderVariantsCommentsColoursAndPolygons) {
  const std::string coff =
      "COFF # colours per vertex\n# a comment line\n5 2 0\n0 0 0 1 0 0 1\n1 0 0 0 1 0 1\n1 1 0 0 0 1 1\n"
      "0 1 0 1 1 1 1\n\n2 2 2 1 1 1 1\n4 0 1 2 3 255 0 0\n3 1 4 2\n";
  const TriMesh m = engine::readMeshFromMemory(coff, MeshFormat::Off);
  EXPECT_EQ(m.nVertices(), 5u);
  EXPECT_EQ(m.nTriangles(), 3u);
  const std::string noff = "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n";
  EXPECT_EQ(engine::readMeshFromMemory(noff, MeshFormat::Off).nTriangles(), 1u);
  EXPECT_EQ(engine::readMeshFromMemory("OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2", MeshFormat::Off).nTriangles(), 1u);
}

// === Atomic writes

TEST(MeshIoAtomic, FailedWriteLeavesNothingBehind) {
  const std::string dir = test::scratchDir("mesh_io_atomic");
  const std::string path = dir + "/mesh.obj";
  engine::writeMesh(cube(), path);
  const std::string before = readFile(path);
  TriMesh broken = cube();
  broken.triangles.push_back({0, 1, 99});
  expectRefused([&] { engine::writeMesh(broken, path); }, path);
  EXPECT_EQ(readFile(path), before) << "the old file must be intact";
  TriMesh infinite = cube();
  infinite.positions[0].x = INFINITY;
  expectRefused([&] { engine::writeMesh(infinite, dir + "/inf.stl"); }, "inf.stl");
  TriMesh huge = cube();
  huge.positions[0].x = 1e300;  // finite, but not a float
  expectRefused([&] { engine::writeMesh(huge, dir + "/huge.glb"); }, "huge.glb");
  expectRefused([&] { engine::writeMesh(cube(), dir + "/no/such/folder/m.ply"); }, "m.ply");
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  }
  EXPECT_EQ(files, 1u);
  expectRefused([&] { engine::readMesh(dir + "/missing.stl"); }, "missing.stl");
  fs::create_directories(dir + "/folder.off");
  expectRefused([&] { engine::readMesh(dir + "/folder.off"); }, "folder.off");  // not a regular file
  fs::remove(dir + "/folder.off");
  EXPECT_EQ(engine::readMesh(path), cube());  // overwriting works too
  engine::writeMesh(torus(5, 4), path);
  EXPECT_EQ(engine::readMesh(path).nTriangles(), 40u);
}

// === Malformed input

TEST(MeshIoMalformed, CorpusIsRefusedWithTheFileNamed) {
  const fs::path dir = fs::path(test::testDataDir()) / "malformed";
  ASSERT_TRUE(fs::is_directory(dir)) << dir << " (generate with scripts/make_malformed_corpus.py)";
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() != ".md") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  EXPECT_GE(files.size(), 60u);
  for (const fs::path& p : files) {
    SCOPED_TRACE(p.string());
    expectRefused([&] { engine::readMesh(p.string()); }, p.filename().string());
    const std::string bytes = readFile(p.string());
    const MeshFormat f = engine::meshFormatFromPath(p.string());
    expectRefused([&] { engine::readMeshFromMemory(bytes, f, p.filename().string()); }, p.filename().string());
  }
}

TEST(MeshIoMalformed, EveryTruncationIsRefusedOrValid) {
  // Every prefix of a small valid file: binary formats must refuse all of them; text formats may accept a prefix
  // that ends between lines, but only with a valid mesh. Nothing else may escape (no crash, no other exception).
  const TriMesh m = roundedToFloat(cube());
  for (MeshFormat f : kAllFormats) {
    const std::string bytes = engine::writeMeshToMemory(m, f);
    const bool binary = f == MeshFormat::Stl || f == MeshFormat::Ply || f == MeshFormat::Glb;
    size_t accepted = 0;
    for (size_t n = 0; n < bytes.size(); ++n) {
      try {
        const TriMesh back = engine::readMeshFromMemory(std::string_view(bytes).substr(0, n), f, "prefix");
        back.validate();
        ++accepted;
      } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("prefix"), std::string::npos);
      }
    }
    if (binary) {
      EXPECT_EQ(accepted, 0u) << engine::meshFormatName(f);
    }
  }
}

TEST(MeshIoMalformed, RandomBytesAndBitFlips) {
  // Deterministic noise: random buffers and single-byte corruptions of valid files give a mesh or an IoError.
  std::mt19937 rng(12345);
  const TriMesh m = roundedToFloat(cube());
  for (MeshFormat f : kAllFormats) {
    const std::string valid = engine::writeMeshToMemory(m, f);
    for (int trial = 0; trial < 300; ++trial) {
      std::string bytes = valid;
      if (trial % 3 == 0) {
        bytes.resize(rng() % 600);
        for (char& c : bytes) c = char(rng());
      } else {
        for (int k = 0; k < 1 + trial % 4; ++k) bytes[rng() % bytes.size()] = char(rng());
      }
      try {
        engine::readMeshFromMemory(bytes, f, "noise").validate();
      } catch (const IoError&) {
      }
    }
  }
}

// === Size (its speed is measured by engine_bench's BM_ReadBinaryStl1M)

TEST(MeshIoSize, MillionTriangleBinaryStlReadsBackWelded) {
  const std::string dir = test::scratchDir("mesh_io_size");
  const TriMesh big = torus(1000, 500);  // 1,000,000 triangles, 500,000 vertices
  const std::string path = dir + "/torus-1m.stl";
  engine::writeMesh(big, path);
  const TriMesh back = engine::readMesh(path);
  EXPECT_EQ(back.nTriangles(), 1000000u);
  EXPECT_EQ(back.nVertices(), 500000u);  // welded back exactly
  // why: STL keeps floats, so each corner comes back within float rounding of where it was.
  EXPECT_NEAR(glm::length(back.bounds().lo - big.bounds().lo), 0.0, 1e-5 * glm::length(big.bounds().size()));
  EXPECT_NEAR(glm::length(back.bounds().hi - big.bounds().hi), 0.0, 1e-5 * glm::length(big.bounds().size()));
}

}  // namespace
