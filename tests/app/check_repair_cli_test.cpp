// `skullcut check` and `skullcut repair` through the real binary: words and JSON, files written
// atomically, exit codes and one-line errors.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "app_support.h"
#include "damaged_meshes.h"
#include "engine/mesh_io.h"
#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace {

using test::errorLines;
using test::Result;
using test::skullcut;

class CheckRepairCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::scratchDir(std::string("check-repair-") +
                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    ::setenv("XDG_CACHE_HOME", (dir_ + "/cache").c_str(), 1);
  }
  void TearDown() override { ::unsetenv("XDG_CACHE_HOME"); }
  std::string dir_;
};

std::set<std::string> kinds(const nlohmann::json& problems) {
  std::set<std::string> k;
  for (const auto& p : problems) k.insert(p["kind"].get<std::string>());
  return k;
}

}  // namespace

TEST_F(CheckRepairCli, CheckOfACleanMeshSaysSoAndEveryToolWorks) {
  const std::string path = test::cgalDataDir() + "/meshes/fandisk.off";
  const Result words = skullcut("check " + path, dir_);
  ASSERT_EQ(words.code, 0) << words.err;
  EXPECT_NE(words.out.find("no problems found"), std::string::npos) << words.out;
  const Result json = skullcut("check " + path + " --json", dir_);
  ASSERT_EQ(json.code, 0) << json.err;
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_TRUE(j["clean"].get<bool>());
  EXPECT_TRUE(j["problems"].empty());
  for (const char* tool : {"plane_cut_solid", "plane_cut_surface", "contour_cut", "haptics", "printing_3d"})
    EXPECT_TRUE(j["tools"][tool]["usable"].get<bool>()) << tool;
}

TEST_F(CheckRepairCli, CheckNamesTheProblemsInWordsAndJson) {
  // Two flaws at once: a punched hole and duplicated triangles, written as an OFF the verb reads back.
  const engine::TriMesh elephant = test::loadCgalMesh("elephant");
  const std::string path = dir_ + "/dirty.off";
  engine::writeMesh(test::duplicateTriangles(test::punchHole(elephant, 100, 12), 200), path);
  const Result words = skullcut("check " + path, dir_);
  ASSERT_EQ(words.code, 0) << words.err;
  EXPECT_NE(words.out.find("small hole"), std::string::npos) << words.out;
  EXPECT_NE(words.out.find("repeat"), std::string::npos) << words.out;
  EXPECT_NE(words.out.find("plane cut (solid)   no"), std::string::npos) << words.out;
  const Result json = skullcut("check " + path + " --json", dir_);
  ASSERT_EQ(json.code, 0) << json.err;
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_EQ(kinds(j["problems"]), (std::set<std::string>{"small_holes", "duplicate_triangles"}));
  EXPECT_FALSE(j["clean"].get<bool>());
  EXPECT_FALSE(j["tools"]["plane_cut_solid"]["usable"].get<bool>());
  EXPECT_FALSE(j["tools"]["plane_cut_solid"]["reason"].get<std::string>().empty());
  for (const auto& p : j["problems"]) {
    EXPECT_GT(p["count"].get<size_t>(), 0u);
    EXPECT_EQ(p["bbox"]["min"].size(), 3u);
  }
}

TEST_F(CheckRepairCli, CheckOfTheDefaultSkullIsClean) {
  const Result r = skullcut("check skull --json", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out)["clean"].get<bool>()) << r.out;
}

TEST_F(CheckRepairCli, RepairWritesAClosedMeshAndAReport) {
  const engine::TriMesh elephant = test::loadCgalMesh("elephant");
  const std::string in = dir_ + "/soup.stl", out = dir_ + "/fixed.ply";
  // An STL of the elephant with a hole and a flipped twin: the reader welds the soup, repair does the rest.
  engine::writeMesh(test::withFlippedComponent(test::punchHole(elephant, 100, 12)), in);
  const Result r = skullcut("repair " + in + " -o " + out + " --json", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["wrapped"].get<bool>());
  EXPECT_TRUE(kinds(j["problems_after"]).empty()) << r.out;
  EXPECT_TRUE(kinds(j["problems_before"]).count("small_holes")) << r.out;
  // why: the reversed twin is open (holed), so its facing cannot be judged before the hole is filled; repair
  // turns it outward afterwards, and the output holds two outward elephants.
  EXPECT_EQ(kinds(j["problems_before"]), (std::set<std::string>{"small_holes"})) << r.out;
  EXPECT_TRUE(j["timings_ms"].contains("total"));
  const engine::TriMesh fixed = engine::readMesh(out);
  const engine::MeshAdjacency adj(fixed);
  EXPECT_TRUE(adj.isClosed());
  EXPECT_TRUE(adj.isManifold());
  EXPECT_EQ(fixed.nTriangles(), j["output_triangles"].get<size_t>());
  EXPECT_NEAR(engine::signedVolume(fixed), 2 * engine::signedVolume(elephant), 0.02 * engine::signedVolume(elephant));
  // Atomic: no temporary left beside OUT.
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  // The words form of the report.
  const Result words = skullcut("repair " + in + " -o " + dir_ + "/fixed2.off", dir_);
  ASSERT_EQ(words.code, 0) << words.err;
  EXPECT_NE(words.out.find("fill_holes"), std::string::npos) << words.out;
  EXPECT_NE(words.out.find("closed, manifold"), std::string::npos) << words.out;
  // And check agrees.
  const Result check = skullcut("check " + out + " --json", dir_);
  ASSERT_EQ(check.code, 0) << check.err;
  EXPECT_TRUE(nlohmann::json::parse(check.out)["clean"].get<bool>()) << check.out;
}

TEST_F(CheckRepairCli, RepairWithWrapUsesTheGivenParameters) {
  const std::string in = test::cgalDataDir() + "/meshes/fandisk.off", out = dir_ + "/wrap.off";
  const Result r = skullcut("repair " + in + " -o " + out + " --wrap 0.2,0.01 --json", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["wrapped"].get<bool>());
  EXPECT_DOUBLE_EQ(j["wrap"]["alpha"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(j["wrap"]["offset"].get<double>(), 0.01);
  EXPECT_LE(j["distance"]["output_to_input"].get<double>(), 0.0101);
  EXPECT_TRUE(engine::MeshAdjacency(engine::readMesh(out)).isClosed());
  const Result bad = skullcut("repair " + in + " -o " + out + " --wrap 0.2", dir_);
  EXPECT_EQ(bad.code, 2);  // a usage error
  EXPECT_EQ(errorLines(bad.err).size(), 1u) << bad.err;
}

TEST_F(CheckRepairCli, BadInputIsOneLineAndExitOne) {
  const std::string out = dir_ + "/out.off";
  for (const std::string& verb :
       {std::string("check ") + dir_ + "/missing.off", "repair " + dir_ + "/missing.off -o " + out}) {
    const Result r = skullcut(verb, dir_);
    EXPECT_EQ(r.code, 1) << verb;
    ASSERT_EQ(errorLines(r.err).size(), 1u) << r.err;
  }
  const std::string malformed = dir_ + "/malformed.off";
  std::ofstream(malformed) << "OFF\n3 1 0\n0 0 0\n1 0 0\n";  // truncated: the third vertex and the face missing
  for (const std::string& verb : {"check " + malformed, "repair " + malformed + " -o " + out}) {
    const Result r = skullcut(verb, dir_);
    EXPECT_EQ(r.code, 1) << verb;
    EXPECT_EQ(errorLines(r.err).size(), 1u) << r.err;
  }
  // Nothing can repair an empty mesh: refused, and OUT not written.
  const std::string empty = dir_ + "/empty.off";
  std::ofstream(empty) << "OFF\n0 0 0\n";
  const Result r = skullcut("repair " + empty + " -o " + out, dir_);
  EXPECT_EQ(r.code, 1);
  ASSERT_EQ(errorLines(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("nothing to repair"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  const Result check = skullcut("check " + empty + " --json", dir_);
  ASSERT_EQ(check.code, 0) << check.err;
  EXPECT_EQ(kinds(nlohmann::json::parse(check.out)["problems"]), (std::set<std::string>{"empty"}));
}
