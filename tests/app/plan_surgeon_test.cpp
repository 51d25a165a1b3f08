// The surgeon's plan steps through the real binary, on the phantom: landmarks snapped to bone and
// following their piece through a cut, moves in the patient's frame, mirroring, and report.json's
// landmarks, measurements and movements, each checked against the coordinates the report gives.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "app_support.h"
#include "test_support.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using test::readJson;

struct P {
  double x, y, z;
};
P point(const json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }
double distance(const P& a, const P& b) { return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z)); }

const json& byName(const json& list, const std::string& key, const std::string& name) {
  for (const json& e : list)
    if (e[key] == name) return e;
  ADD_FAILURE() << "no " << name << " in " << list.dump();
  static const json none;
  return none;
}

// The phantom cut into a cranium and a jaw (with the cranial base the rami hold); landmarks on both; the
// jaw moved 5 mm anterior, then pitched 3 degrees about pogonion; the jaw mirrored as a copy, and that
// copy mirrored back in place. The frame is the volume's LPS axes (anterior -y): the phantom's face is at
// +y, so "anterior" takes its jaw backwards, which changes nothing of what is checked.
const char* kPlan = R"({"skullcut_plan": 1, "steps": [
  {"op": "load", "input": "phantom", "name": "skull"},
  {"op": "landmark", "name": "Pog", "point": [0, 90, -85]},
  {"op": "landmark", "name": "GoR", "point": [-60, -20, -85]},
  {"op": "landmark", "name": "N", "point": [0, 110, 40]},
  {"op": "landmark", "name": "S", "point": [0, -10, 40]},
  {"op": "measure", "name": "N-Pog", "distance": ["N", "Pog"]},
  {"op": "measure", "name": "S-N-Pog", "angle": ["S", "N", "Pog"]},
  {"op": "measure", "name": "Pog-coronal", "to_plane": "Pog", "plane": "coronal"},
  {"op": "cut-plane", "fragment": "skull", "point": [0, 0, -30], "normal": [0, 0, 1], "grouping": "by-side",
   "names": {"above": "cranium", "below": "jaw"}},
  {"op": "move", "fragment": "jaw", "anterior": 5},
  {"op": "landmark", "name": "after move", "point": [10, 90, -70], "fragment": "jaw"},
  {"op": "move", "fragment": "jaw", "pitch": 3, "pivot": "Pog"},
  {"op": "mirror", "fragment": "jaw", "as": "jaw mirrored"},
  {"op": "mirror", "fragment": "jaw mirrored"},
  {"op": "export", "file": "scene.glb"}]})";

class SurgeonPlan : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::scratchDir("plan-surgeon");
    std::ofstream(dir_ + "/plan.json") << kPlan;
    result_ = test::skullcut("plan " + dir_ + "/plan.json -o " + dir_ + "/out", dir_);
  }
  void SetUp() override {
    ASSERT_EQ(result_.code, 0) << result_.err;
    report_ = readJson(dir_ + "/out/report.json");
  }
  const json& step(size_t i) const { return report_["steps"][i - 1]; }  // 1-based, as the plan numbers them
  static std::string dir_;
  static test::Result result_;
  json report_;
};
std::string SurgeonPlan::dir_;
test::Result SurgeonPlan::result_;

TEST_F(SurgeonPlan, LandmarksLandOnTheBoneAndFollowThePieceTheyLieOn) {
  for (size_t i = 2; i <= 5; ++i) {
    EXPECT_EQ(step(i)["fragment"], "skull");
    EXPECT_GT(step(i)["snapped_mm"].get<double>(), 0.0) << "given off the surface";
  }
  const json& landmarks = report_["landmarks"];
  EXPECT_EQ(byName(landmarks, "name", "Pog")["fragment"], "jaw");
  EXPECT_EQ(byName(landmarks, "name", "GoR")["fragment"], "jaw");
  EXPECT_EQ(byName(landmarks, "name", "N")["fragment"], "cranium");
  EXPECT_EQ(byName(landmarks, "name", "S")["fragment"], "cranium");
  // The jaw's mirrored copy took its landmarks along (renamed: see the mirror test).
  EXPECT_EQ(byName(landmarks, "name", "Pog (jaw mirrored)")["fragment"], "jaw mirrored");
}

TEST_F(SurgeonPlan, AnteriorFiveMovesTheJawAndItsLandmarksByFiveAndTheTableSaysFive) {
  const P pogBefore = point(step(2)["point"]);
  const json& moved = step(10);
  EXPECT_NEAR(moved["since_made"]["anterior_mm"].get<double>(), 5.0, 1e-9);
  EXPECT_NEAR(moved["since_made"]["superior_mm"].get<double>(), 0.0, 1e-9);
  // The pivot of step 12 is Pog where the move of step 10 left it: 5 mm anterior, -y in LPS.
  const P pivot = point(step(12)["pivot_point"]);
  EXPECT_NEAR(pivot.x, pogBefore.x, 1e-9);
  EXPECT_NEAR(pivot.y, pogBefore.y - 5.0, 1e-9);
  EXPECT_NEAR(pivot.z, pogBefore.z, 1e-9);
  const json& jaw = byName(report_["movements"], "fragment", "jaw");
  EXPECT_NEAR(jaw["anterior_mm"].get<double>(), 5.0, 1e-9);
  EXPECT_NEAR(jaw["superior_mm"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(jaw["left_mm"].get<double>(), 0.0, 1e-9);
  // Only the jaw moved (the cranium did not; the mirrored copies were made where they lie).
  EXPECT_EQ(report_["movements"].size(), 1u) << report_["movements"].dump();
}

TEST_F(SurgeonPlan, PitchThreeAboutPogonionLeavesPogonionInPlace) {
  const P pivot = point(step(12)["pivot_point"]);
  const P pog = point(byName(report_["landmarks"], "name", "Pog")["point"]);
  EXPECT_LE(distance(pog, pivot), 1e-9);
  const json& jaw = byName(report_["movements"], "fragment", "jaw");
  EXPECT_NEAR(jaw["pitch_deg"].get<double>(), 3.0, 1e-9);
  EXPECT_NEAR(jaw["roll_deg"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(jaw["yaw_deg"].get<double>(), 0.0, 1e-9);
  // A landmark away from the pivot turned with the jaw.
  const P after = point(byName(report_["landmarks"], "name", "after move")["point"]);
  EXPECT_GT(distance(after, point(step(11)["point"])), 0.0);
}

TEST_F(SurgeonPlan, MeasurementsAreThoseOfTheLandmarksCoordinates) {
  const json& l = report_["landmarks"];
  const P n = point(byName(l, "name", "N")["point"]), pog = point(byName(l, "name", "Pog")["point"]),
          s = point(byName(l, "name", "S")["point"]);
  const json& m = report_["measurements"];
  const json& np = byName(m, "name", "N-Pog");
  EXPECT_EQ(np["kind"], "distance");
  EXPECT_EQ(np["unit"], "mm");
  EXPECT_NEAR(np["value"].get<double>(), distance(n, pog), 1e-9);
  EXPECT_NEAR(np["initial"].get<double>(), distance(point(step(4)["point"]), point(step(2)["point"])), 1e-9);
  const json& angle = byName(m, "name", "S-N-Pog");
  EXPECT_EQ(angle["unit"], "deg");
  const P u{s.x - n.x, s.y - n.y, s.z - n.z}, v{pog.x - n.x, pog.y - n.y, pog.z - n.z};
  const double cosine = (u.x * v.x + u.y * v.y + u.z * v.z) / (distance(s, n) * distance(pog, n));
  EXPECT_NEAR(angle["value"].get<double>(), std::acos(cosine) * 180.0 / M_PI, 1e-9);
  // Pogonion's signed distance from the coronal plane grew by the 5 mm it moved anterior (the pitch
  // about it moved it no further).
  const json& coronal = byName(m, "name", "Pog-coronal");
  EXPECT_NEAR(coronal["value"].get<double>() - coronal["initial"].get<double>(), 5.0, 1e-9);
}

TEST_F(SurgeonPlan, MirroredFragmentsAreClosedOutwardSolidsOfTheSameVolume) {
  const json& jaw = byName(report_["fragments"], "name", "jaw");
  const json& copy = byName(report_["fragments"], "name", "jaw mirrored");
  EXPECT_TRUE(copy["closed"].get<bool>());
  EXPECT_TRUE(copy["manifold"].get<bool>());
  EXPECT_GT(copy["volume"].get<double>(), 0.0);
  EXPECT_NEAR(copy["volume"].get<double>(), jaw["volume"].get<double>(), 1e-9 * jaw["volume"].get<double>());
  EXPECT_EQ(copy["triangles"], jaw["triangles"]);
  // Mirrored back in place, its GoL is GoR again (the jaw's own GoR keeps the name, so it is marked).
  bool found = false;
  for (const json& l : report_["landmarks"]) found = found || l["name"] == "GoR (jaw mirrored)";
  EXPECT_TRUE(found) << report_["landmarks"].dump();
}

TEST(SurgeonPlanErrors, BadPlanningStepsGetOneLineNamingTheStep) {
  struct Case {
    const char* steps;
    const char* expected;
  };
  const Case cases[] = {
      {R"({"op": "measure", "name": "x", "distance": ["N", "nowhere"]})", "no landmark named 'nowhere'"},
      {R"({"op": "measure", "name": "x", "angle": ["N", "N"]})", "names 3 landmarks"},
      {R"({"op": "move", "fragment": "p", "anterior": 5, "translate": [1, 0, 0]})", "not both"},
      {R"({"op": "move", "fragment": "p", "pitch": 3, "pivot": "Q"})", "no landmark named 'Q'"},
      {R"({"op": "frame", "landmarks": {"PoL": "N", "PoR": "N", "OrL": "N", "N": "N", "S": "N"}})", "collinear"},
      {R"({"op": "mirror", "fragment": "p", "as": "p"})", "exists already"},
      {R"({"op": "landmark", "name": "N", "point": [0, 0]})", "\"point\" must be [x, y, z]"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.steps);
    const std::string dir = test::scratchDir("plan-surgeon-bad");
    std::ofstream(dir + "/plan.json") << R"({"steps": [{"op": "load", "input": "phantom", "name": "p"},
      {"op": "landmark", "name": "N", "point": [0, 110, 40]}, )" << c.steps << "]}";
    const test::Result r = test::skullcut("plan " + dir + "/plan.json -o " + dir + "/out", dir);
    EXPECT_EQ(r.code, 1);
    const std::vector<std::string> errors = test::errorLines(r.err);
    ASSERT_EQ(errors.size(), 1u) << r.err;
    EXPECT_NE(errors[0].find("step 3"), std::string::npos) << errors[0];
    EXPECT_NE(errors[0].find(c.expected), std::string::npos) << errors[0];
  }
}

}  // namespace
