// Scripted sessions through the real binary: the demo, plans that fail, replay, the glTF review file
// checked by the Khronos validator, and golden images of the demo's views.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <map>

#include "app_support.h"
#include "engine/image.h"
#include "engine/mesh_io.h"
#include "engine/mesh_measures.h"
#include "engine/scene_io.h"
#include "test_support.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using test::readJson;

void writeText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// The demo runs once for all the tests that look at what it wrote (once in each test process: CTest
// runs every test in a process of its own).
class Demo : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::scratchDir("demo");
    result_ = test::skullcut("demo -o " + dir_, dir_);
  }
  void SetUp() override { ASSERT_EQ(result_.code, 0) << result_.err; }
  static std::string dir_;
  static test::Result result_;
};
std::string Demo::dir_;
test::Result Demo::result_;

TEST_F(Demo, WritesTheSceneTheImagesAndAReportOfClosedFragments) {
  for (const char* f : {"scene.glb", "before.png", "cut.png", "after.png", "after-skull.png", "after-vault.png", "chin.stl",
                        "report.json"})
    EXPECT_TRUE(fs::exists(dir_ + "/" + f)) << f;
  const json report = readJson(dir_ + "/report.json");
  EXPECT_TRUE(report["ok"].get<bool>());
  EXPECT_EQ(report["steps_done"], report["plan_steps"]);
  std::set<std::string> names;
  for (const json& f : report["fragments"]) {
    SCOPED_TRACE(f["name"].get<std::string>());
    EXPECT_TRUE(f["closed"].get<bool>());
    EXPECT_TRUE(f["manifold"].get<bool>());
    EXPECT_GT(f["volume"].get<double>(), 0.0);
    names.insert(f["name"].get<std::string>());
  }
  EXPECT_EQ(names, (std::set<std::string>{"cranium", "vertebra", "chin", "ramus 1", "ramus 2", "vault segment"}));
  // Every cut kept its promises: border within rho, volumes adding up.
  size_t cuts = 0;
  for (const json& s : report["steps"]) {
    if (s["op"] != "cut-plane") continue;
    ++cuts;
    EXPECT_LE(s["cut"]["max_border_distance"].get<double>(), s["cut"]["rho"].get<double>());
    EXPECT_LT(s["cut"]["volume_relative_error"].get<double>(), 1e-9);
    EXPECT_TRUE(s["cut"]["timings_ms"].contains("cut"));
  }
  EXPECT_EQ(cuts, 4u);
  // The solid contour cut of the vault: separated, both parts closed, within tau, volumes adding up.
  size_t contours = 0;
  for (const json& s : report["steps"]) {
    if (s["op"] != "cut-contour") continue;
    ++contours;
    EXPECT_TRUE(s["separated"].get<bool>());
    EXPECT_TRUE(s["cut"]["fragment_closed"].get<bool>());
    EXPECT_TRUE(s["cut"]["remainder_closed"].get<bool>());
    EXPECT_LE(s["cut"]["hausdorff"].get<double>(), s["cut"]["tau"].get<double>());
    EXPECT_LT(s["cut"]["volume_relative_error"].get<double>(), 1e-9);
  }
  EXPECT_EQ(contours, 1u);
  // The chin was moved back 8 mm to close the gap the two segments left.
  for (const json& f : report["fragments"])
    if (f["name"] == "chin") {
      EXPECT_EQ(f["pose"]["translation"], json::array({0.0, 8.0, 0.0}));
    }
}

TEST_F(Demo, TheSetbackIsEightMmPosteriorInTheMovementsTableAndTheMeasurementsShowIt) {
  const json report = readJson(dir_ + "/report.json");
  // The chin moved by its pivot, pogonion, 8 mm posterior and nothing else; the vault segment moved too.
  ASSERT_EQ(report["movements"].size(), 2u) << report["movements"].dump();  // the chin and the vault segment
  for (const json& m : report["movements"])
    if (m["fragment"] == "chin") {
      EXPECT_NEAR(m["anterior_mm"].get<double>(), -8.0, 1e-9);
      for (const char* k : {"superior_mm", "left_mm", "pitch_deg", "roll_deg", "yaw_deg"}) EXPECT_NEAR(m[k].get<double>(), 0.0, 1e-9) << k;
    }
  // The landmarks followed the cuts onto the pieces they lie on.
  std::map<std::string, std::string> on;
  for (const json& l : report["landmarks"]) on[l["name"]] = l["fragment"];
  for (const char* l : {"Pog", "B", "Me"}) EXPECT_EQ(on[l], "chin") << l;
  for (const char* l : {"N", "S", "A", "OrL", "PoL", "PoR"}) EXPECT_EQ(on[l], "cranium") << l;
  EXPECT_TRUE(on["GoL"] == "ramus 1" || on["GoL"] == "ramus 2") << on["GoL"];
  std::map<std::string, json> m;
  for (const json& e : report["measurements"]) m[e["name"]] = e;
  auto change = [&](const char* name) { return m[name]["value"].get<double>() - m[name]["initial"].get<double>(); };
  EXPECT_NEAR(change("Pog to coronal"), -8.0, 1e-9);  // pogonion 8 mm behind where it was
  EXPECT_NEAR(change("Pog to midsagittal"), 0.0, 1e-9);
  EXPECT_NEAR(change("SNA"), 0.0, 1e-9);  // the maxilla stayed
  EXPECT_LT(change("SNB"), -1.0);         // the mandible went back
  EXPECT_LT(change("GoL-Pog"), -1.0);     // a shorter mandibular body
  EXPECT_EQ(m["SNB"]["unit"], "deg");
  EXPECT_EQ(m["N-Me"]["kind"], "distance");
}

TEST_F(Demo, TheSceneFileIsValidGltfForTheKhronosValidator) {
  const std::string validator = std::string(SKULLCUT_BINARY_DIR) + "/tools/node_modules/gltf-validator";
  ASSERT_TRUE(fs::exists(validator + "/package.json"))
      << "the glTF-Validator is not installed: bash scripts/setup.sh installs it (npm install gltf-validator)";
  const std::string script = std::string(SKULLCUT_TEST_DATA_DIR) + "/../tools/validate_gltf.js";
  const std::string out = dir_ + "/validator.json";
  const int status = std::system(("GLTF_VALIDATOR=" + validator + " node " + script + " " + dir_ + "/scene.glb > " + out).c_str());
  const json r = readJson(out);
  EXPECT_EQ(r["errors"], 0) << r.dump();
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST_F(Demo, TheSceneFileLoadsBackWithTheSamePosesAndThePlanReplaysToTheSameResult) {
  const json report = readJson(dir_ + "/report.json");
  const engine::LoadedScene scene = engine::readSceneGltf(dir_ + "/scene.glb");
  ASSERT_EQ(scene.fragments.size(), report["fragments"].size());
  for (size_t i = 0; i < scene.fragments.size(); ++i) {
    const json& f = report["fragments"][i];
    const engine::NewFragment& g = scene.fragments[i];
    EXPECT_EQ(g.name, f["name"]);
    const json t = f["pose"]["translation"], q = f["pose"]["rotation_wxyz"];
    EXPECT_EQ(g.pose.translation, engine::Vec3(t[0], t[1], t[2])) << g.name;
    EXPECT_NEAR(std::abs(glm::dot(g.pose.rotation, glm::dquat(q[0], q[1], q[2], q[3]))), 1.0, 1e-15) << g.name;
  }
  // The plan in the file's extras, replayed headless, gives the same fragments.
  const json extras = json::parse(scene.extrasJson);
  const std::string replayDir = test::scratchDir("demo-replay");
  writeText(replayDir + "/plan.json", extras.at("skullcut").at("plan").dump(2));
  const test::Result r = test::skullcut("plan " + replayDir + "/plan.json -o " + replayDir + "/out", replayDir);
  ASSERT_EQ(r.code, 0) << r.err;
  const json replay = readJson(replayDir + "/out/report.json");
  ASSERT_EQ(replay["fragments"].size(), report["fragments"].size());
  for (size_t i = 0; i < replay["fragments"].size(); ++i) {
    EXPECT_EQ(replay["fragments"][i]["name"], report["fragments"][i]["name"]);
    EXPECT_EQ(replay["fragments"][i]["triangles"], report["fragments"][i]["triangles"]);
    EXPECT_EQ(replay["fragments"][i]["volume"], report["fragments"][i]["volume"]);  // the same cuts, bit for bit
    EXPECT_EQ(replay["fragments"][i]["pose"], report["fragments"][i]["pose"]);
  }
}

TEST_F(Demo, TheStlOfOneFragmentIsItInTheWorld) {
  const json report = readJson(dir_ + "/report.json");
  const engine::TriMesh chin = engine::readMesh(dir_ + "/chin.stl");
  double volume = 0.0;
  for (const json& f : report["fragments"])
    if (f["name"] == "chin") volume = f["volume"];
  EXPECT_NEAR(engine::signedVolume(chin), volume, 1e-5 * volume);  // STL holds floats
  // Moved back 8 mm: the front of the chin is 8 mm further back than the skull's front (y = 35.7 mm).
  EXPECT_GT(chin.bounds().lo.y, 35.0 + 7.0);
}

// Golden images (VTK style): fixed size, no multisampling, a tolerance, a difference image on failure.
// SKULLCUT_UPDATE_GOLDEN=1 rewrites them from this run (then look at them before committing).
TEST_F(Demo, ImagesMatchTheGoldenOnes) {
  constexpr int kTolerance = 12;         // per channel, of 255: llvmpipe rounding, not a changed picture
  constexpr double kMaxFraction = 0.002; // of the pixels
  const std::string golden = std::string(SKULLCUT_TEST_DATA_DIR) + "/golden";
  for (const char* name : {"before.png", "cut.png", "after.png", "after-vault.png"}) {
    SCOPED_TRACE(name);
    const std::string ours = dir_ + "/" + name, theirs = golden + "/demo-" + name;
    if (std::getenv("SKULLCUT_UPDATE_GOLDEN")) {
      fs::copy_file(ours, theirs, fs::copy_options::overwrite_existing);
      continue;
    }
    ASSERT_TRUE(fs::exists(theirs)) << "no golden image " << theirs << " (SKULLCUT_UPDATE_GOLDEN=1 makes it)";
    const engine::ImageDifference d = engine::compareImages(engine::readPng(theirs), engine::readPng(ours), kTolerance);
    if (d.fraction > kMaxFraction) {
      const std::string diff = dir_ + "/diff-" + name;
      engine::writePng(diff, d.diff);
      ADD_FAILURE() << d.differingPixels << " pixels (" << 100.0 * d.fraction << "%) differ by more than " << kTolerance
                    << "; the difference is in " << diff;
    }
  }
  if (std::getenv("SKULLCUT_UPDATE_GOLDEN")) GTEST_SKIP() << "golden images rewritten";
}

class Plan : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::scratchDir(std::string("plan-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  test::Result plan(const std::string& text) {
    writeText(dir_ + "/plan.json", text);
    return test::skullcut("plan " + dir_ + "/plan.json -o " + dir_ + "/out", dir_);
  }
  std::string dir_;
};

TEST_F(Plan, ABadStepStopsThePlanNamingTheStepAndKeepsWhatWasDone) {
  const test::Result r = plan(R"({"skullcut_plan": 1, "steps": [
    {"op": "load", "input": "phantom"},
    {"op": "render", "file": "first.png", "size": [64, 48]},
    {"op": "cut-plane", "fragment": "maxilla", "point": [0, 0, 0], "normal": [0, 0, 1]},
    {"op": "render", "file": "never.png", "size": [64, 48]}]})");
  EXPECT_EQ(r.code, 1);
  const std::vector<std::string> errors = test::errorLines(r.err);
  ASSERT_EQ(errors.size(), 1u) << r.err;
  EXPECT_NE(errors[0].find("step 3 (cut-plane of 'maxilla')"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("the scene has: phantom"), std::string::npos) << errors[0];
  EXPECT_TRUE(fs::exists(dir_ + "/out/first.png"));
  EXPECT_FALSE(fs::exists(dir_ + "/out/never.png"));
  const json report = readJson(dir_ + "/out/report.json");
  EXPECT_FALSE(report["ok"].get<bool>());
  EXPECT_EQ(report["steps_done"], 2);
  EXPECT_EQ(report["fragments"].size(), 1u);  // the scene as it was before the failed step
}

TEST_F(Plan, APlaneThatMissesTheBoneIsRefusedAndTheFragmentStays) {
  const test::Result r = plan(R"({"skullcut_plan": 1, "steps": [
    {"op": "load", "input": "phantom", "name": "skull"},
    {"op": "cut-plane", "fragment": "skull", "point": [0, 0, 5000], "normal": [0, 0, 1]}]})");
  EXPECT_EQ(r.code, 1);
  const std::vector<std::string> errors = test::errorLines(r.err);
  ASSERT_EQ(errors.size(), 1u) << r.err;
  EXPECT_NE(errors[0].find("step 2 (cut-plane of 'skull')"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("miss"), std::string::npos) << errors[0];
  const json report = readJson(dir_ + "/out/report.json");
  ASSERT_EQ(report["fragments"].size(), 1u);
  EXPECT_EQ(report["fragments"][0]["name"], "skull");
}

TEST_F(Plan, MalformedPlansAndStepsGetOneLineEach) {
  struct Case {
    const char* text;
    const char* expected;
  };
  const Case cases[] = {
      {"{not json", "not JSON"},
      {R"({"steps": 3})", "\"steps\": [...]"},
      {R"({"skullcut_plan": 7, "steps": []})", "version 7"},
      {R"({"steps": [{"op": "teleport"}]})", "unknown op 'teleport'"},
      {R"({"steps": [{"input": "phantom"}]})", "needs \"op\""},
      {R"({"steps": [{"op": "load", "input": "phantom"}, {"op": "move", "fragment": "phantom", "translate": [1, 2]}]})",
       "\"translate\" must be [x, y, z]"},
      {R"({"steps": [{"op": "load", "input": "phantom"}, {"op": "export", "file": "../escape.glb"}]})", "inside the output folder"},
      {R"({"steps": [{"op": "load", "input": "/nonexistent/skull.stl"}]})", "/nonexistent/skull.stl"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    const test::Result r = plan(c.text);
    EXPECT_EQ(r.code, 1);
    const std::vector<std::string> errors = test::errorLines(r.err);
    ASSERT_EQ(errors.size(), 1u) << r.err;
    EXPECT_NE(errors[0].find(c.expected), std::string::npos) << errors[0];
  }
}

TEST_F(Plan, ARepairStepMakesAHoledSegmentationClosedBeforeItIsCut) {
  engine::TriMesh holed = engine::readMesh(test::cgalDataDir() + "/meshes/elephant.off");
  holed.triangles.erase(holed.triangles.begin() + 100, holed.triangles.begin() + 106);  // a small hole
  engine::writeMesh(holed, dir_ + "/holed.off");
  const test::Result r = plan(R"({"skullcut_plan": 1, "steps": [
    {"op": "load", "input": "holed.off", "name": "bone"},
    {"op": "repair", "fragment": "bone"},
    {"op": "cut-plane", "fragment": "bone", "point": [0, 0, 0], "normal": [0, 0, 1], "rho": 0.001, "grouping": "by-side"}]})");
  ASSERT_EQ(r.code, 0) << r.err;
  const json report = readJson(dir_ + "/out/report.json");
  EXPECT_TRUE(report["steps"][1]["repaired"].get<bool>());
  EXPECT_FALSE(report["steps"][0]["fragments"][0]["closed"].get<bool>());
  EXPECT_TRUE(report["steps"][1]["fragment"]["closed"].get<bool>());
  for (const json& f : report["fragments"]) EXPECT_TRUE(f["closed"].get<bool>()) << f["name"];  // capped: solid
  EXPECT_EQ(report["fragments"].size(), 2u);
}

TEST_F(Plan, OpenInputIsCutAsASurfaceWithAWarning) {
  engine::TriMesh holed = engine::readMesh(test::cgalDataDir() + "/meshes/elephant.off");
  holed.triangles.erase(holed.triangles.begin() + 100, holed.triangles.begin() + 106);
  engine::writeMesh(holed, dir_ + "/holed.off");
  const test::Result r = plan(R"({"skullcut_plan": 1, "steps": [
    {"op": "load", "input": "holed.off", "name": "bone"},
    {"op": "cut-plane", "fragment": "bone", "point": [0, 0, 0], "normal": [0, 0, 1], "rho": 0.001, "grouping": "by-side"}]})");
  ASSERT_EQ(r.code, 0) << r.err;
  const json report = readJson(dir_ + "/out/report.json");
  ASSERT_TRUE(report["steps"][1].contains("warnings")) << report["steps"][1].dump();
  EXPECT_NE(report["steps"][1]["warnings"][0].get<std::string>().find("open"), std::string::npos);
  EXPECT_FALSE(report["steps"][1]["cut"]["capped"].get<bool>());
  for (const json& f : report["fragments"]) EXPECT_FALSE(f["closed"].get<bool>());  // surfaces, as warned
}

// The scene-changing steps are one step each in the plan the export keeps; that plan, run again, gives the
// same scene.
TEST_F(Plan, MovesRotateAboutTheGivenCentreAndTheSavedPlanReplaysThem) {
  const test::Result r = plan(R"({"skullcut_plan": 1, "steps": [
    {"op": "load", "input": "phantom", "name": "a"},
    {"op": "move", "fragment": "a", "rotate": {"axis": [0, 0, 1], "angle_deg": 90, "centre": [0, 0, 0]}},
    {"op": "move", "fragment": "a", "translate": [10, 0, 0]},
    {"op": "colour", "fragment": "a", "rgb": [0.2, 0.4, 0.6]},
    {"op": "rename", "fragment": "a", "to": "b"},
    {"op": "export", "file": "scene.gltf"}]})");
  ASSERT_EQ(r.code, 0) << r.err;
  const engine::LoadedScene s = engine::readSceneGltf(dir_ + "/out/scene.gltf");
  ASSERT_EQ(s.fragments.size(), 1u);
  EXPECT_EQ(s.fragments[0].name, "b");
  // x -> y by the quarter turn about the origin, then 10 mm along x.
  const engine::Vec3 p = s.fragments[0].pose.apply({1.0, 0.0, 0.0});
  EXPECT_NEAR(p.x, 10.0, 1e-12);
  EXPECT_NEAR(p.y, 1.0, 1e-12);
  EXPECT_NEAR((*s.fragments[0].colour).y, 0.4f, 1e-6);

  json saved = json::parse(s.extrasJson)["skullcut"]["plan"];
  ASSERT_EQ(saved["steps"].size(), 5u);  // why: load, two moves, colour, rename; the export changes nothing
  EXPECT_EQ(saved["steps"][1]["op"], "move");
  saved["steps"].push_back({{"op", "export"}, {"file", "again.gltf"}});
  const test::Result again = plan(saved.dump());
  ASSERT_EQ(again.code, 0) << again.err;
  const engine::LoadedScene replayed = engine::readSceneGltf(dir_ + "/out/again.gltf");
  ASSERT_EQ(replayed.fragments.size(), 1u);
  EXPECT_EQ(replayed.fragments[0].name, "b");
  for (const engine::Vec3& q : {engine::Vec3(1, 0, 0), engine::Vec3(0, 1, 0), engine::Vec3(0, 0, 1)})
    EXPECT_LE(glm::length(replayed.fragments[0].pose.apply(q) - s.fragments[0].pose.apply(q)), 1e-12);
  EXPECT_EQ(replayed.fragments[0].geometry->mesh().nTriangles(), s.fragments[0].geometry->mesh().nTriangles());
}

// The window path (GLFW under Xvfb) draws what the offscreen path draws.
TEST(Render, TheGlfwWindowUnderXvfbDrawsWhatOsMesaDraws) {
  if (std::system("command -v xvfb-run >/dev/null 2>&1") != 0) SKULLCUT_SKIP() << "no xvfb-run (apt-get install xvfb)";
  const std::string dir = test::scratchDir("render-xvfb");
  const test::Result offscreen = test::skullcut("render phantom --size 320x240 --view iso -o " + dir + "/osmesa.png", dir);
  ASSERT_EQ(offscreen.code, 0) << offscreen.err;
  const std::string cmd = "xvfb-run -a -s '-screen 0 640x480x24' " + std::string(SKULLCUT_EXE) +
                          " render phantom --size 320x240 --view iso --backend glfw -o " + dir + "/glfw.png 2>" + dir +
                          "/glfw.err";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "see " << dir << "/glfw.err";
  const engine::ImageDifference d =
      engine::compareImages(engine::readPng(dir + "/osmesa.png"), engine::readPng(dir + "/glfw.png"), 12);
  EXPECT_LE(d.fraction, 0.002) << d.differingPixels << " pixels differ";
}

TEST(Render, BadArgumentsAreUsageErrors) {
  const std::string dir = test::scratchDir("render-bad");
  EXPECT_EQ(test::skullcut("render phantom --size 10x10 -o " + dir + "/a.png", dir).code, 2);
  EXPECT_EQ(test::skullcut("render phantom --size big -o " + dir + "/a.png", dir).code, 2);
  EXPECT_EQ(test::skullcut("render phantom --view sideways -o " + dir + "/a.png", dir).code, 2);
  EXPECT_EQ(test::skullcut("render phantom --backend vulkan -o " + dir + "/a.png", dir).code, 2);
  const test::Result missing = test::skullcut("render " + dir + "/none.glb -o " + dir + "/a.png", dir);
  EXPECT_EQ(missing.code, 1);
  EXPECT_FALSE(fs::exists(dir + "/a.png"));
}

}  // namespace

namespace {

// Every example plan shipped in assets/plans runs and leaves closed fragments whose volumes, with the
// deleted pieces', add up to what was loaded.
TEST(ExamplePlans, TheWedgeOsteotomyClosesItsGap) {
  const std::string dir = test::scratchDir("plan-wedge");
  const test::Result r = test::skullcut("plan " + std::string(SKULLCUT_ASSETS_DIR) + "/plans/wedge.json -o " + dir, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const json report = readJson(dir + "/report.json");
  ASSERT_EQ(report["fragments"].size(), 2u);
  for (const json& f : report["fragments"]) EXPECT_TRUE(f["closed"].get<bool>()) << f["name"];
  double loaded = 0.0, deletedWedge = 0.0;
  for (const json& s : report["steps"]) {
    if (s["op"] == "load") loaded = s["fragments"][0]["volume"];
    if (s["op"] == "cut-plane")
      for (const json& f : s["fragments"])
        if (f["name"] == "wedge") deletedWedge = f["volume"];
  }
  EXPECT_GT(deletedWedge, 0.0);
  EXPECT_NEAR(report["total_volume"].get<double>() + deletedWedge, loaded, 1e-9 * loaded);

  // The gap is closed: the front piece's cut face (its vertices within rho of the second plane, where the
  // cut left them) turns onto the back piece's (within rho of the first plane, y = -30). A turn the other
  // way would leave that face 20 degrees off it.
  const double rho = report["steps"][2]["cut"]["rho"];
  const engine::LoadedScene scene = engine::readSceneGltf(dir + "/wedge.glb");
  const engine::NewFragment* front = nullptr;
  for (const engine::NewFragment& f : scene.fragments)
    if (f.name == "front piece") front = &f;
  ASSERT_NE(front, nullptr);
  const engine::Vec3 hinge(0, -30, -60), secondNormal = glm::normalize(engine::Vec3(0, 0.9848, 0.1736));
  size_t onFace = 0;
  double farthest = 0.0;
  for (const engine::Vec3& q : front->geometry->mesh().positions) {
    if (std::abs(glm::dot(q - hinge, secondNormal)) > rho) continue;
    ++onFace;
    farthest = std::max(farthest, std::abs(front->pose.apply(q).y + 30.0));
  }
  EXPECT_GT(onFace, 100u);  // why: the face spans the vault's section, tens of mm across
  EXPECT_LE(farthest, 2.0 * rho + 1e-3 * rho) << "the front piece's cut face is off the back piece's";
}

}  // namespace
