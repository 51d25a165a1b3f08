// The command line as a user calls it: the real binary, real files, exit codes and one-line errors.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>

#include "engine/mesh_io.h"
#include "engine/mesh_measures.h"
#include "engine/volume_io.h"
#include "app_support.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace {

using test::errorLines;
using test::Result;
using test::skullcut;

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::scratchDir(std::string("cli-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    ::setenv("XDG_CACHE_HOME", (dir_ + "/cache").c_str(), 1);
  }
  void TearDown() override { ::unsetenv("XDG_CACHE_HOME"); }
  std::string dir_;
};

}  // namespace

TEST_F(Cli, MeshTheRealCtGivesAClosedSkullSizedMesh) {
  const Result r = skullcut(test::skullCtPath() + " --iso 2.9 -o " + dir_ + "/skull.ply", dir_);
  // The verb comes first: call again properly, and check the first call was refused as unknown.
  EXPECT_EQ(r.code, 2);
  const Result mesh = skullcut("mesh " + test::skullCtPath() + " --iso 2.9 -o " + dir_ + "/skull.ply", dir_);
  ASSERT_EQ(mesh.code, 0) << mesh.err;
  EXPECT_NE(mesh.err.find("isosurface at 2.9"), std::string::npos);  // progress on stderr
  const Result info = skullcut("info " + dir_ + "/skull.ply --json", dir_);
  ASSERT_EQ(info.code, 0) << info.err;
  const auto j = nlohmann::json::parse(info.out);
  EXPECT_TRUE(j["closed"].get<bool>());
  EXPECT_TRUE(j["oriented"].get<bool>());
  EXPECT_EQ(j["non_manifold_edges"], 0);
  EXPECT_EQ(j["boundary_edges"], 0);
  EXPECT_GT(j["volume"].get<double>(), 0.0);
  for (int a = 0; a < 3; ++a) {
    EXPECT_GT(j["bbox"]["size"][a].get<double>(), 120.0);  // why: a head is 14 to 22 cm along each axis
    EXPECT_LT(j["bbox"]["size"][a].get<double>(), 260.0);
  }
  // The file read back by our own loader is the mesh info described.
  const engine::TriMesh m = engine::readMesh(dir_ + "/skull.ply");
  EXPECT_EQ(m.nTriangles(), j["triangles"].get<size_t>());
}

TEST_F(Cli, MeshOptionsAndFormats) {
  const Result r = skullcut("mesh skull-ct --upsample 2 --smooth 5 --decimate 60000 -o " + dir_ + "/skull.stl", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const engine::MeshInfo info = engine::meshInfo(engine::readMesh(dir_ + "/skull.stl"));
  EXPECT_TRUE(info.closed);
  EXPECT_LE(info.triangles, 60000u);
  EXPECT_GT(info.triangles, 50000u);
  const Result glb = skullcut("mesh phantom --format glb -o " + dir_ + "/phantom.bin", dir_);
  ASSERT_EQ(glb.code, 0) << glb.err;
  EXPECT_TRUE(engine::meshInfo(engine::readMeshFromMemory(
                                   [&] {
                                     std::ifstream f(dir_ + "/phantom.bin", std::ios::binary);
                                     return std::string((std::istreambuf_iterator<char>(f)), {});
                                   }(),
                                   engine::MeshFormat::Glb))
                  .closed);
}

TEST_F(Cli, InfoOfTheDefaultSkullAndTheTable) {
  const Result r = skullcut("info skull", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("closed               yes"), std::string::npos);
  EXPECT_NE(r.out.find("bbox"), std::string::npos);
}

TEST_F(Cli, BadInputGivesOneLineAndNoFile) {
  const std::string out = dir_ + "/out.ply";
  struct Case {
    std::string args;
    int code;
    std::string mention;
  };
  std::ofstream(dir_ + "/garbage.nrrd") << "NRRD0004\ntype: float\ndimension: 3\nsizes: 1000 1000 1000\n"
                                           "encoding: raw\n\nxx";
  std::ofstream(dir_ + "/garbage.stl") << "solid x\nfacet normal 0 0 1\n outer loop\n vertex 0 0 nan\n";
  const std::vector<Case> cases = {
      {"mesh " + dir_ + "/missing.nrrd --iso 1 -o " + out, 1, "missing.nrrd"},
      {"mesh " + dir_ + "/garbage.nrrd --iso 1 -o " + out, 1, "garbage.nrrd"},
      {"mesh skull-ct --iso 99 -o " + out, 1, "nothing to mesh"},
      {"mesh skull-ct --iso 2.9", 2, "-o"},
      {"mesh skull-ct --iso two -o " + out, 2, "--iso"},
      {"mesh skull-ct --iso 2.9 -o " + dir_ + "/out.xyz", 1, "xyz"},
      {"mesh skull-ct --iso 2.9 --frobnicate -o " + out, 2, "--frobnicate"},
      {"info " + dir_ + "/garbage.stl", 1, "garbage.stl"},
      {"info", 2, "MESH"},
      {"frobnicate", 2, "frobnicate"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const Result r = skullcut(c.args, dir_);
    EXPECT_EQ(r.code, c.code);
    const auto errors = errorLines(r.err);
    ASSERT_EQ(errors.size(), 1u) << r.err;
    EXPECT_NE(errors[0].find(c.mention), std::string::npos) << r.err;
    EXPECT_EQ(r.err.substr(r.err.size() - errors[0].size() - 1), errors[0] + "\n");  // the last line
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST_F(Cli, CutPlaneWritesClosedSidesAndAReport) {
  const std::string out = dir_ + "/cut";
  const Result r = skullcut("cut-plane skull --point 120,130,120 --normal 0,0.2,1 --rho 0.05 -o " + out, dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream f(out + "/report.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["parameters"]["rho"], 0.05);
  const auto& res = j["result"];
  EXPECT_LE(res["max_border_distance"].get<double>(), 0.05);
  EXPECT_LT(res["volume_relative_error"].get<double>(), 1e-9);
  for (const char* phase : {"find", "split", "separate", "cap", "cut", "read", "write"})
    EXPECT_TRUE(j["timings_ms"].contains(phase)) << phase;
  // The written sides, read back by our own loader: closed, and their volumes add up to the input's.
  double volume = 0;
  for (const char* side : {"above", "below"}) {
    const engine::MeshInfo info = engine::meshInfo(engine::readMesh(out + "/" + side + ".ply"));
    EXPECT_TRUE(info.closed) << side;
    EXPECT_TRUE(info.oriented) << side;
    volume += info.volume;
  }
  EXPECT_NEAR(volume, res["volume_input"].get<double>(), 1e-9 * volume);  // why: binary PLY keeps doubles
}

TEST_F(Cli, CutPlaneThatMissesWritesNothing) {
  const std::string out = dir_ + "/cut";
  const Result r = skullcut("cut-plane skull --point 0,0,-500 --normal 0,0,1 -o " + out, dir_);
  EXPECT_EQ(r.code, 1);
  const auto errors = errorLines(r.err);
  ASSERT_EQ(errors.size(), 1u) << r.err;
  EXPECT_NE(errors[0].find("misses"), std::string::npos);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(skullcut("cut-plane skull --point 0,0 --normal 0,0,1 -o " + out, dir_).code, 2);
  EXPECT_EQ(skullcut("cut-plane skull --point 0,0,0 --normal 0,0,1 --rho -1 -o " + out, dir_).code, 2);
}

TEST_F(Cli, BenchGivesFiguresAsJson) {
  const Result ct = skullcut("bench ct --repetitions 1 --json", dir_);
  ASSERT_EQ(ct.code, 0) << ct.err;
  const auto j = nlohmann::json::parse(ct.out);
  ASSERT_EQ(j["cases"].size(), 2u);
  for (const auto& c : j["cases"]) {
    EXPECT_GT(c["triangles"].get<size_t>(), 100000u);
    EXPECT_GT(c["isosurface_ms"].get<double>(), 0.0);
  }
  const Result plane = skullcut("bench plane --repetitions 1 --json", dir_);
  ASSERT_EQ(plane.code, 0) << plane.err;
  const auto p = nlohmann::json::parse(plane.out);
  ASSERT_EQ(p["cases"].size(), 4u);  // two meshes, two planes
  for (const auto& c : p["cases"]) {
    EXPECT_GE(c["pieces"].get<size_t>(), 2u);
    EXPECT_GT(c["cgal_triangles"].get<size_t>(), 0u);
    EXPECT_GT(c["cgal_clip_one_side_ms"].get<double>(), 0.0);
  }
  EXPECT_EQ(skullcut("bench frobnicate", dir_).code, 2);
}

// A device name the registry does not know is a usage error before anything is measured.
TEST_F(Cli, BenchRefusesAnUnknownDeviceInOneLine) {
  const Result r = skullcut("bench haptics --device glove", dir_);
  EXPECT_EQ(r.code, 2);
  const std::vector<std::string> errors = test::errorLines(r.err);
  ASSERT_EQ(errors.size(), 1u) << r.err;
  EXPECT_NE(errors[0].find("unknown --device 'glove'"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("plugin:PATH.so"), std::string::npos) << errors[0];
  EXPECT_TRUE(r.out.empty());
}

TEST_F(Cli, HelpForEveryVerb) {
  const Result top = skullcut("--help", dir_);
  EXPECT_EQ(top.code, 0);
  for (const char* verb : {"mesh", "info", "cut-plane", "bench", "render", "plan", "demo", "workbench"}) {
    SCOPED_TRACE(verb);
    EXPECT_NE(top.out.find(std::string("  ") + verb + " "), std::string::npos);
    const Result r = skullcut(std::string(verb) + " --help", dir_);
    EXPECT_EQ(r.code, 0);
    EXPECT_EQ(r.out.rfind(std::string("usage: skullcut ") + verb, 0), 0u) << r.out;
  }
  // No verb opens the workbench; without a display that is one clear line and exit 1, not a crash.
  const std::string err = dir_ + "/nodisplay.txt";
  const int status = std::system(("env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(SKULLCUT_EXE) + " 2>" + err).c_str());
  EXPECT_EQ(WEXITSTATUS(status), 1);
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(errorLines(text).size(), 1u) << text;
  EXPECT_NE(text.find("display"), std::string::npos) << text;
}
