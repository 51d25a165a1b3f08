// `skullcut cut-contour` as a user calls it: the real binary, a real mesh and polyline files, exit codes,
// one-line errors, and nothing written when the cut is refused.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "engine/aabb_tree.h"
#include "engine/mesh_io.h"
#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"
#include "engine/phantom.h"
#include "app_support.h"
#include "test_support.h"

namespace fs = std::filesystem;
using engine::Vec3;

namespace {

using test::errorLines;
using test::Result;
using test::skullcut;

// The phantom at 2 mm written once as OFF, and blade paths on its vault.
class CutContourCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(test::scratchDir("cli-cut-contour"));
    mesh_ = new engine::TriMesh(engine::skullPhantom({2.0}));
    engine::writeMesh(*mesh_, *dir_ + "/phantom.off", engine::MeshFormat::Off);
    const engine::AabbTree tree(*mesh_);
    const Vec3 top = tree.closestPoint(mesh_->bounds().center() + Vec3(0, 0, 200))->point;
    std::ofstream closed(*dir_ + "/circle.txt"), half(*dir_ + "/half.txt"), off(*dir_ + "/off.txt"),
        eight(*dir_ + "/eight.txt");
    closed.precision(17), half.precision(17), off.precision(17), eight.precision(17);
    const int n = 600;  // why: 9.5 mm radius (60 mm round), a point every 0.1 mm like a traced blade path
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * i / n;
      const Vec3 p = tree.closestPoint(top + 9.5 * Vec3(std::cos(a), std::sin(a), 0))->point;
      closed << p.x << " " << p.y << " " << p.z << "\n";
      if (i < n / 2) half << p.x << " " << p.y << " " << p.z << "\n";
      off << p.x << " " << p.y << " " << p.z + (i == n / 3 ? 40.0 : 0.0) << "\n";
      const Vec3 q = tree.closestPoint(top + Vec3(10 * std::sin(a), 5 * std::sin(2 * a), 0))->point;
      eight << q.x << " " << q.y << " " << q.z << "\n";
    }
    eight << "\n# the figure of eight crosses itself at the top\n";
  }
  static void TearDownTestSuite() {
    delete mesh_;
    delete dir_;
  }
  void SetUp() override { ::setenv("XDG_CACHE_HOME", (*dir_ + "/cache").c_str(), 1); }
  void TearDown() override { ::unsetenv("XDG_CACHE_HOME"); }
  static std::string* dir_;
  static engine::TriMesh* mesh_;
};
std::string* CutContourCli::dir_ = nullptr;
engine::TriMesh* CutContourCli::mesh_ = nullptr;

}  // namespace

TEST_F(CutContourCli, AClosedSurfaceContourWritesBothPartsAndTheReport) {
  const std::string out = *dir_ + "/surface";
  const Result r =
      skullcut("cut-contour " + *dir_ + "/phantom.off --polyline " + *dir_ + "/circle.txt -o " + out, *dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const engine::TriMesh fragment = engine::readMesh(out + "/fragment.off"),
                        remainder = engine::readMesh(out + "/remainder.off");
  std::ifstream f(out + "/report.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["verb"], "cut-contour");
  const auto& res = j["result"];
  for (const char* key : {"tau", "upsilon", "delta", "refinement_splits", "intersection_points", "samples",
                          "hausdorff", "shortest_new_edge", "smallest_new_angle_deg", "regions", "closed",
                          "volume_input", "volume_fragment", "volume_remainder"})
    EXPECT_TRUE(res.contains(key)) << key;
  EXPECT_TRUE(res["diagnostics"].contains("rewalks"));
  for (const char* key : {"project", "refine", "intersect", "sample", "insert", "separate", "cut", "read", "write"})
    EXPECT_TRUE(j["timings_ms"].contains(key)) << key;
  EXPECT_DOUBLE_EQ(res["tau"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(res["delta"].get<double>(), 5 * 0.25 * 0.25);
  EXPECT_TRUE(res["closed"].get<bool>());
  EXPECT_TRUE(res["separated"].get<bool>());
  EXPECT_LE(res["hausdorff"].get<double>(), 0.25);
  EXPECT_EQ(res["regions"]["fragment_triangles"].get<size_t>(), fragment.nTriangles());
  // A surface cut of a closed mesh: two open parts whose borders are the contour, volumes adding up.
  const engine::MeshAdjacency fa(fragment), ra(remainder);
  EXPECT_GT(fa.nBoundaryEdges(), 100u);  // why: a 60 mm contour of edges shorter than 0.6 mm
  EXPECT_EQ(fa.nBoundaryEdges(), ra.nBoundaryEdges());
  EXPECT_TRUE(fa.isManifold() && ra.isManifold() && fa.isConsistentlyOriented() && ra.isConsistentlyOriented());
  const double v0 = engine::signedVolume(engine::readMesh(*dir_ + "/phantom.off"));
  EXPECT_NEAR(engine::signedVolume(fragment) + engine::signedVolume(remainder), v0, 1e-9 * std::abs(v0));
  EXPECT_LT(fragment.nTriangles(), remainder.nTriangles() / 20);
}

TEST_F(CutContourCli, ASolidContourGivesTwoClosedParts) {
  const std::string out = *dir_ + "/solid";
  const Result r = skullcut("cut-contour " + *dir_ + "/phantom.off --polyline " + *dir_ +
                                "/circle.txt --solid --direction 0,0,-1 --format ply -o " + out,
                            *dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const engine::TriMesh fragment = engine::readMesh(out + "/fragment.ply"),
                        remainder = engine::readMesh(out + "/remainder.ply");
  for (const engine::TriMesh* m : {&fragment, &remainder}) {
    const engine::MeshAdjacency a(*m);
    EXPECT_TRUE(a.isClosed());
    EXPECT_TRUE(a.isManifold());
    EXPECT_TRUE(a.isConsistentlyOriented());
  }
  const double v0 = engine::signedVolume(engine::readMesh(*dir_ + "/phantom.off"));
  // why: binary PLY keeps doubles, so the sum holds to 1e-9
  EXPECT_NEAR(engine::signedVolume(fragment) + engine::signedVolume(remainder), v0, 1e-9 * std::abs(v0));
  const double plug = engine::signedVolume(fragment);
  EXPECT_GT(plug, M_PI * 9.5 * 9.5 * 3.0);  // why: the phantom's wall is 4 to 8 mm thick
  EXPECT_LT(plug, M_PI * 9.5 * 9.5 * 9.0);
  std::ifstream f(out + "/report.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_TRUE(j["result"]["fragment_closed"].get<bool>());
  EXPECT_TRUE(j["result"]["remainder_closed"].get<bool>());
  EXPECT_GT(j["result"]["strip_triangles"].get<size_t>(), 100u);
}

TEST_F(CutContourCli, AnOpenContourOnAClosedMeshIsAnIncision) {
  const std::string out = *dir_ + "/incision";
  const Result r = skullcut("cut-contour " + *dir_ + "/phantom.off --polyline " + *dir_ + "/half.txt -o " + out, *dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("incision"), std::string::npos);
  EXPECT_FALSE(fs::exists(out + "/fragment.off"));
  const engine::TriMesh remainder = engine::readMesh(out + "/remainder.off");
  EXPECT_TRUE(engine::MeshAdjacency(remainder).isClosed());
  std::ifstream f(out + "/report.json");
  EXPECT_FALSE(nlohmann::json::parse(f)["result"]["separated"].get<bool>());
}

TEST_F(CutContourCli, BadInputGetsOneLineAndNothingIsWritten) {
  struct Case {
    std::string args, expect;
  };
  const std::string mesh = *dir_ + "/phantom.off";
  const std::vector<Case> cases = {
      {"--polyline " + *dir_ + "/missing.txt", "missing.txt"},
      {"--polyline " + *dir_ + "/off.txt", "leaves the surface"},
      {"--polyline " + *dir_ + "/eight.txt", "itself"},
      {"--polyline " + *dir_ + "/half.txt --solid --direction 0,0,-1", "closed contour"},
      {"--polyline " + *dir_ + "/circle.txt --solid --direction 0,0,1", "out of the bone"},
  };
  int i = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const std::string out = *dir_ + "/refused" + std::to_string(i++);
    const Result r = skullcut("cut-contour " + mesh + " " + c.args + " -o " + out, *dir_);
    EXPECT_EQ(r.code, 1);
    const auto errors = errorLines(r.err);
    ASSERT_EQ(errors.size(), 1u) << r.err;
    EXPECT_EQ(errors[0].rfind("skullcut error: cut-contour: ", 0), 0u) << errors[0];
    EXPECT_NE(errors[0].find(c.expect), std::string::npos) << errors[0];
    EXPECT_FALSE(fs::exists(out));
  }
  const Result usage = skullcut("cut-contour " + mesh + " -o " + *dir_ + "/x", *dir_);
  EXPECT_EQ(usage.code, 2);  // --polyline is required
}
