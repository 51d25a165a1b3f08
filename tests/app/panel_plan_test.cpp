// The workbench's Plan panel under Xvfb, driven by xdotool as a user would: two landmarks placed on
// the bone with the mouse and their distance measured, a move typed in; the autosaved plan holds the
// steps, and replayed headless it gives the distance the landmarks' coordinates give and the move.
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

TEST(PlanPanel, TwoLandmarksPlacedWithTheMouseTheirDistanceAndATypedMove) {
  if (std::system("command -v xvfb-run >/dev/null 2>&1 && command -v xdotool >/dev/null 2>&1") != 0)
    SKULLCUT_SKIP() << "needs xvfb-run and xdotool (apt-get install xvfb xdotool)";
  const std::string dir = test::scratchDir("workbench-plan");
  const std::string script = std::string(SKULLCUT_TEST_DATA_DIR) + "/../app/workbench_plan_drive.sh";
  const std::string cmd = "cd " + dir + " && timeout 300 xvfb-run -a -s '-screen 0 1280x900x24' bash " + script + " " +
                          SKULLCUT_EXE + " " + dir + " > " + dir + "/drive.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "see " << dir << "/drive.log and workbench.log";
  const json plan = readJson(dir + "/autosave.json");
  ASSERT_EQ(plan["steps"].size(), 5u) << plan.dump();
  EXPECT_EQ(plan["steps"][1]["op"], "landmark");
  EXPECT_EQ(plan["steps"][1]["name"], "N");  // the first of the names offered, then the next one
  EXPECT_EQ(plan["steps"][2]["name"], "S");
  EXPECT_EQ(plan["steps"][3]["op"], "measure");
  EXPECT_EQ(plan["steps"][3]["distance"], json::array({"N", "S"}));
  EXPECT_TRUE(fs::exists(dir + "/screenshot-1.png"));
  // The move typed into the panel: 5 mm anterior, about the centroid.
  EXPECT_EQ(plan["steps"][4]["op"], "move");
  EXPECT_EQ(plan["steps"][4]["fragment"], "phantom");
  EXPECT_EQ(plan["steps"][4]["anterior"], 5.0);
  EXPECT_EQ(plan["steps"][4]["pitch"], 0.0);

  // The same plan headless: the distance is that of the two landmarks, both on the phantom's surface.
  const test::Result r = test::skullcut("plan " + dir + "/autosave.json -o " + dir + "/replay", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const json report = readJson(dir + "/replay/report.json");
  ASSERT_EQ(report["landmarks"].size(), 2u);
  const json a = report["landmarks"][0]["point"], b = report["landmarks"][1]["point"];
  double d2 = 0.0;
  for (size_t k = 0; k < 3; ++k) d2 += (a[k].get<double>() - b[k].get<double>()) * (a[k].get<double>() - b[k].get<double>());
  EXPECT_GT(std::sqrt(d2), 1.0);  // two different places
  EXPECT_NEAR(report["measurements"][0]["value"].get<double>(), std::sqrt(d2), 1e-9);
  for (size_t i = 1; i <= 2; ++i) EXPECT_LT(report["steps"][i]["snapped_mm"].get<double>(), 1e-3) << "clicked on the surface";
  // The movements table the panel shows: the phantom, 5 mm anterior.
  ASSERT_EQ(report["movements"].size(), 1u);
  EXPECT_NEAR(report["movements"][0]["anterior_mm"].get<double>(), 5.0, 1e-9);
}

}  // namespace
