// skullcut report: the review page, opened in headless Chromium (Debian's chromium, WebGL through
// SwiftShader, every host unresolvable so nothing can be fetched): the 3D scene draws (a screenshot
// that is not blank where the view is), and the movements table lists every moved fragment with its
// numbers as report.json gives them.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>

#include "app_support.h"
#include "engine/image.h"
#include "test_support.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), {});
}

const char* kPlan = R"({"skullcut_plan": 1, "steps": [
  {"op": "load", "input": "phantom", "name": "skull"},
  {"op": "landmark", "name": "Pog", "point": [0, 90, -85]},
  {"op": "landmark", "name": "N", "point": [0, 110, 40]},
  {"op": "measure", "name": "N-Pog", "distance": ["N", "Pog"]},
  {"op": "cut-plane", "fragment": "skull", "point": [0, 0, -30], "normal": [0, 0, 1], "grouping": "by-side",
   "names": {"above": "cranium", "below": "jaw"}},
  {"op": "cut-plane", "fragment": "cranium", "point": [0, 0, 40], "normal": [0, 0, 1], "grouping": "by-side",
   "names": {"above": "vault", "below": "cranium"}},
  {"op": "move", "fragment": "jaw", "anterior": -4.5, "superior": 2, "pitch": 3, "pivot": "Pog"},
  {"op": "move", "fragment": "vault", "superior": 12, "yaw": -5},
  {"op": "render", "file": "front.png", "view": "front", "size": [320, 240]},
  {"op": "export", "file": "scene.glb"}]})";

// Runs chromium headless on the page with the flags the brief of this test names; returns its exit code.
int chromium(const std::string& page, const std::string& dir, const std::string& what) {
  const std::string cmd = "chromium --headless --no-sandbox --disable-gpu --disable-background-networking --no-first-run "
                          "--use-angle=swiftshader --enable-unsafe-swiftshader --host-resolver-rules='MAP * ~NOTFOUND' "
                          "--user-data-dir=" + dir + "/profile --window-size=1200,900 --virtual-time-budget=15000 " + what +
                          " file://" + page + " 2>" + dir + "/chromium.err";
  return std::system(cmd.c_str());
}

class ReviewPage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::scratchDir("review-page");
    std::ofstream(dir_ + "/plan.json") << kPlan;
    result_ = test::skullcut("report " + dir_ + "/plan.json -o " + dir_ + "/out", dir_);
  }
  void SetUp() override {
    ASSERT_EQ(result_.code, 0) << result_.err;
    if (std::system("command -v chromium >/dev/null 2>&1") != 0) SKULLCUT_SKIP() << "no chromium (apt-get install chromium)";
  }
  static std::string dir_;
  static test::Result result_;
};
std::string ReviewPage::dir_;
test::Result ReviewPage::result_;

TEST_F(ReviewPage, EverythingItShowsIsBesideItAndNothingIsFetched) {
  for (const char* f : {"index.html", "three.iife.min.js", "viewer.js", "review-data.js", "front.png", "report.json"})
    EXPECT_TRUE(fs::exists(dir_ + "/out/" + f)) << f;
  // The page and its viewer name no other place: scripts and images are relative file names.
  for (const char* f : {"index.html", "viewer.js"}) {
    const std::string text = slurp(dir_ + "/out/" + f);
    EXPECT_EQ(text.find("http://"), std::string::npos) << f;
    EXPECT_EQ(text.find("https://"), std::string::npos) << f;
    EXPECT_EQ(text.find("//cdn"), std::string::npos) << f;
  }
}

TEST_F(ReviewPage, TheSceneDrawsInHeadlessChromium) {
  const std::string shot = dir_ + "/shot.png";
  ASSERT_EQ(chromium(dir_ + "/out/index.html", dir_, "--screenshot=" + shot), 0) << slurp(dir_ + "/chromium.err");
  const engine::Image image = engine::readPng(shot);
  ASSERT_EQ(image.width, 1200);
  // The canvas spans the page's width below the title; count the pixels there that are neither the view's
  // background (#20242b) nor the page's white: the bone and the landmarks.
  std::set<uint32_t> colours;
  size_t drawn = 0;
  for (int y = 100; y < 560; ++y)
    for (int x = 30; x < 1100; ++x) {
      const uint8_t* p = image.pixel(x, y);
      const bool background = std::abs(p[0] - 0x20) < 6 && std::abs(p[1] - 0x24) < 6 && std::abs(p[2] - 0x2b) < 6;
      const bool white = p[0] > 245 && p[1] > 245 && p[2] > 245;
      if (!background && !white) ++drawn;
      colours.insert(uint32_t(p[0]) << 16 | uint32_t(p[1]) << 8 | p[2]);
    }
  EXPECT_GT(drawn, 20000u) << "the 3D view is blank: see " << shot;
  EXPECT_GT(colours.size(), 50u) << "shading gives many colours: see " << shot;
}

TEST_F(ReviewPage, TheMovementsTableListsEveryMovedFragmentWithItsNumbers) {
  const std::string dom = dir_ + "/dom.html";
  ASSERT_EQ(chromium(dir_ + "/out/index.html", dir_, "--dump-dom > " + dom), 0) << slurp(dir_ + "/chromium.err");
  const std::string html = slurp(dom);
  // The viewer ran and drew triangles.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(html, m, std::regex("data-drawn-triangles=\"([0-9]+)\""))) << "the viewer did not draw";
  EXPECT_GT(std::stoul(m[1]), 1000u);

  std::ifstream in(dir_ + "/out/report.json");
  const json report = json::parse(in);
  ASSERT_EQ(report["movements"].size(), 2u) << report["movements"].dump();
  for (const json& move : report["movements"]) {
    const std::string name = move["fragment"];
    SCOPED_TRACE(name);
    const size_t row = html.find("<tr data-fragment=\"" + name + "\">");
    ASSERT_NE(row, std::string::npos);
    const std::string cells = html.substr(row, html.find("</tr>", row) - row);
    for (const char* k : {"anterior_mm", "superior_mm", "left_mm", "pitch_deg", "roll_deg", "yaw_deg"}) {
      char expected[64];
      std::snprintf(expected, sizeof expected, "%.2f", move[k].get<double>());
      std::string want = std::string(expected) == "-0.00" ? "0.00" : expected;
      EXPECT_NE(cells.find(std::string("class=\"") + k + "\">" + want + "<"), std::string::npos) << k << " " << want << " in " << cells;
    }
  }
  // The numbers are the plan's: the jaw's pivot went 4.5 mm posterior and 2 mm up, pitched 3 degrees.
  EXPECT_NE(html.find("class=\"anterior_mm\">-4.50<"), std::string::npos);
  EXPECT_NE(html.find("class=\"pitch_deg\">3.00<"), std::string::npos);
  EXPECT_NE(html.find("class=\"yaw_deg\">-5.00<"), std::string::npos);
  // Measurements before and after, and both cuts' reports.
  EXPECT_NE(html.find("data-measurement=\"N-Pog\""), std::string::npos);
  size_t cuts = 0;
  for (size_t at = html.find("class=\"cut\""); at != std::string::npos; at = html.find("class=\"cut\"", at + 1)) ++cuts;
  EXPECT_EQ(cuts, 2u);
  EXPECT_NE(html.find("<img src=\"front.png\""), std::string::npos);
}

TEST_F(ReviewPage, OfASceneFileShowsTheTablesItsExtrasHoldAndItsLandmarks) {
  const test::Result r = test::skullcut("report " + dir_ + "/out/scene.glb -o " + dir_ + "/from-scene", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string html = slurp(dir_ + "/from-scene/index.html");
  for (const char* fragment : {"jaw", "vault"}) EXPECT_NE(html.find(std::string("<tr data-fragment=\"") + fragment + "\">"), std::string::npos);
  EXPECT_NE(html.find("class=\"anterior_mm\">-4.50<"), std::string::npos);
  EXPECT_NE(html.find("data-measurement=\"N-Pog\""), std::string::npos);
  EXPECT_NE(html.find("<img src=\"iso.png\""), std::string::npos);  // rendered from the scene
  const std::string data = slurp(dir_ + "/from-scene/review-data.js");
  for (const char* landmark : {"\"Pog\"", "\"N\""}) EXPECT_NE(data.find(landmark), std::string::npos) << landmark;
}

TEST(ReviewPageErrors, AMissingInputIsOneLineAndWritesNothing) {
  const std::string dir = test::scratchDir("review-page-bad");
  const test::Result r = test::skullcut("report " + dir + "/none.glb -o " + dir + "/out", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(test::errorLines(r.err).size(), 1u) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/out/index.html"));
  EXPECT_EQ(test::skullcut("report " + dir + "/plan.txt -o " + dir + "/out", dir).code, 2);
}

}  // namespace
