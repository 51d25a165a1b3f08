// The real workbench under Xvfb, driven by synthetic input (tests/app/workbench_drive.sh): choose the
// plane tool, click the bone, cut, screenshot; kill it and start again to restore the autosaved plan.
// And its --device option: an unknown name is a usage error; the servo loop runs on the device named
// (the simulated arm as a plugin included), or on the mouse when the named one is not there.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>

#include "app_support.h"
#include "engine/image.h"
#include "engine/mesh_measures.h"
#include "engine/phantom.h"
#include "test_support.h"

namespace {

using nlohmann::json;

using test::readJson;

bool haveXvfb() { return std::system("command -v xvfb-run >/dev/null 2>&1") == 0; }

// The workbench on the phantom under Xvfb for a few frames with extra args; its exit code and stderr.
test::Result workbenchFrames(const std::string& dir, const std::string& args) {
  const std::string err = dir + "/stderr.txt";
  const std::string cmd = "cd " + dir + " && timeout 300 xvfb-run -a -s '-screen 0 1024x768x24' " + SKULLCUT_EXE +
                          " workbench phantom --size 800x600 --fresh --autosave " + dir +
                          "/autosave.json --frames 30 " + args + " >" + dir + "/stdout.txt 2>" + err;
  const int status = std::system(cmd.c_str());
  std::ifstream f(err);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, {}, std::string((std::istreambuf_iterator<char>(f)), {})};
}

// "servo on NAME: N cycles", the line the workbench prints on exit; N or -1 when it is missing.
long servoCycles(const std::string& err, const std::string& device) {
  std::smatch m;
  if (!std::regex_search(err, m, std::regex("servo on " + device + ": ([0-9]+) cycles"))) return -1;
  return std::stol(m[1]);
}

TEST(Workbench, CutsThePhantomWithThePlaneToolAndRestoresAfterAKill) {
  if (std::system("command -v xvfb-run >/dev/null 2>&1 && command -v xdotool >/dev/null 2>&1") != 0)
    SKULLCUT_SKIP() << "needs xvfb-run and xdotool (apt-get install xvfb xdotool)";
  const std::string dir = test::scratchDir("workbench");
  const std::string script = std::string(SKULLCUT_TEST_DATA_DIR) + "/../app/workbench_drive.sh";
  const std::string cmd = "cd " + dir + " && timeout 400 xvfb-run -a -s '-screen 0 1280x900x24' bash " + script + " " +
                          SKULLCUT_EXE + " " + dir + " > " + dir + "/drive.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "see " << dir << "/drive.log and workbench.log";

  // The saved plan: the load, then the cut the mouse and keys made.
  const json plan = readJson(dir + "/autosave.json");
  ASSERT_EQ(plan["steps"].size(), 3u) << plan.dump();
  EXPECT_EQ(plan["steps"][0]["op"], "load");
  EXPECT_EQ(plan["steps"][1]["op"], "cut-plane");
  EXPECT_EQ(plan["steps"][1]["fragment"], "phantom");
  EXPECT_EQ(plan["steps"][2]["op"], "move");  // the grab: one step on release
  EXPECT_EQ(plan["steps"][2]["fragment"], "phantom.above");

  // Two closed fragments whose volumes add up to the phantom's.
  const json cut = readJson(dir + "/status-after-cut.json");
  ASSERT_EQ(cut["fragments"].size(), 2u) << cut.dump();
  double total = 0.0;
  for (const json& f : cut["fragments"]) {
    EXPECT_TRUE(f["closed"].get<bool>()) << f.dump();
    total += f["volume"].get<double>();
  }
  const double phantom = engine::signedVolume(engine::skullPhantom());
  EXPECT_NEAR(total, phantom, 1e-9 * phantom);

  // After the kill, the restarted workbench restored the same fragments from the autosave.
  const json restored = readJson(dir + "/status-restored.json");
  ASSERT_EQ(restored["fragments"].size(), cut["fragments"].size());
  for (size_t i = 0; i < cut["fragments"].size(); ++i) {
    EXPECT_EQ(restored["fragments"][i]["name"], cut["fragments"][i]["name"]);
    EXPECT_EQ(restored["fragments"][i]["volume"], cut["fragments"][i]["volume"]);
  }

  // The screenshot shows the palette (ImGui's dark panel at the top left, not the view's background)
  // and the cut skull in two colours (the fragments' palette colours) in the middle.
  const engine::Image shot = engine::readPng(dir + "/screenshot-1.png");
  ASSERT_EQ(shot.width, 1200);
  const uint8_t* panel = shot.pixel(150, 400);     // the Scene panel, below its two rows
  const uint8_t* background = shot.pixel(700, 60);  // the view's background, above the skull
  EXPECT_LT(int(panel[0]) + panel[1] + panel[2], int(background[0]) + background[1] + background[2]) << "no palette";
  size_t bluish = 0, warm = 0;
  for (int y = 200; y < 600; ++y)
    for (int x = 350; x < 850; ++x) {
      const uint8_t* p = shot.pixel(x, y);
      if (p[0] + p[1] + p[2] < 200) continue;  // too dark to tell
      if (p[2] > p[0] + 20) ++bluish;
      if (p[0] > p[2] + 15) ++warm;
    }
  EXPECT_GT(bluish, 2000u);
  EXPECT_GT(warm, 2000u);

  // While the upper piece was pressed into the lower one, the contact points (red markers, drawn over
  // everything) and the force showed.
  const engine::Image pressing = engine::readPng(dir + "/screenshot-2.png");
  size_t red = 0;
  for (int y = 0; y < pressing.height; ++y)
    for (int x = 0; x < pressing.width; ++x) {
      const uint8_t* p = pressing.pixel(x, y);
      if (p[0] > 200 && p[1] < 90 && p[2] < 90) ++red;
    }
  EXPECT_GT(red, 40u) << "no contact points drawn while pressing";
}

// Checked before any window opens: no display needed. The line names the devices there are.
TEST(Workbench, AnUnknownDeviceIsAOneLineErrorAndANonZeroExit) {
  const std::string dir = test::scratchDir("workbench-unknown-device");
  const test::Result r = test::skullcut("workbench phantom --device phantom-arm", dir);
  EXPECT_EQ(r.code, 2) << r.err;
  const std::vector<std::string> errors = test::errorLines(r.err);
  ASSERT_EQ(errors.size(), 1u) << r.err;
  EXPECT_NE(errors[0].find("unknown --device 'phantom-arm'"), std::string::npos) << errors[0];
  for (const char* name : {"mouse", "null", "spacemouse", "touch", "falcon"})
    EXPECT_NE(errors[0].find(name), std::string::npos) << errors[0];
  EXPECT_FALSE(std::filesystem::exists(dir + "/autosave.json"));
}

TEST(Workbench, TheServoLoopRunsOnTheNullDevice) {
  if (!haveXvfb()) SKULLCUT_SKIP() << "needs xvfb-run (apt-get install xvfb)";
  const std::string dir = test::scratchDir("workbench-null-device");
  const test::Result r = workbenchFrames(dir, "--device null");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("skullcut workbench: haptic device: null ("), std::string::npos) << r.err;
  // It ticked on that device (not on the mouse), and the null device answers Ok.
  EXPECT_GT(servoCycles(r.err, "null"), 0) << r.err;
  EXPECT_EQ(servoCycles(r.err, "mouse"), -1) << r.err;
  EXPECT_EQ(r.err.find("not available"), std::string::npos) << r.err;
}

// This build has no OpenHaptics backend, so a Touch is never there: the mouse takes its place, and
// the start says so (the same path as a SpaceMouse that is not plugged in).
TEST(Workbench, ADeviceThatIsNotThereFallsBackToTheMouseAndSaysSo) {
  if (!haveXvfb()) SKULLCUT_SKIP() << "needs xvfb-run (apt-get install xvfb)";
  const std::string dir = test::scratchDir("workbench-missing-device");
  const test::Result r = workbenchFrames(dir, "--device touch");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("haptic device touch not available (3D Systems Touch: this build has no OpenHaptics"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("the mouse drives the servo loop"), std::string::npos) << r.err;
  EXPECT_GT(servoCycles(r.err, "mouse"), 0) << r.err;
  EXPECT_EQ(servoCycles(r.err, "touch"), -1) << r.err;
}

// The simulated arm through dlopen: the servo runs on it, and the start names it and its limits.
TEST(Workbench, TheServoLoopRunsOnAPluginArm) {
  if (!haveXvfb()) SKULLCUT_SKIP() << "needs xvfb-run (apt-get install xvfb)";
  const std::string dir = test::scratchDir("workbench-plugin-device");
  const std::string device = std::string("plugin:") + SKULLCUT_SIM_ARM_PLUGIN;
  const test::Result r = workbenchFrames(dir, "--device " + device);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("haptic device: " + device + " (plugin simulated Touch: 3.3 N, 1.00 N/mm"), std::string::npos)
      << r.err;
  EXPECT_GT(servoCycles(r.err, device), 0) << r.err;
  EXPECT_EQ(r.err.find("not available"), std::string::npos) << r.err;
}

// A plugin that is refused (here: its open() fails) leaves the mouse in its place, with the one-line reason.
TEST(Workbench, ARefusedPluginFallsBackToTheMouseAndSaysWhy) {
  if (!haveXvfb()) SKULLCUT_SKIP() << "needs xvfb-run (apt-get install xvfb)";
  const std::string dir = test::scratchDir("workbench-refused-plugin");
  const std::string device = std::string("plugin:") + SKULLCUT_SIM_ARM_PLUGIN;
  setenv("SKULLCUT_PLUGIN_CONFIG", "fail_open=no-arm-on-this-desk", 1);  // the child inherits it
  const test::Result refused = workbenchFrames(dir, "--device " + device);
  unsetenv("SKULLCUT_PLUGIN_CONFIG");
  ASSERT_EQ(refused.code, 0) << refused.err;
  EXPECT_NE(refused.err.find("haptic device " + device + " not available (plugin " + SKULLCUT_SIM_ARM_PLUGIN +
                             ": simulated Touch: sim arm: asked to fail (no-arm-on-this-desk)): the mouse drives"),
            std::string::npos)
      << refused.err;
  EXPECT_GT(servoCycles(refused.err, "mouse"), 0) << refused.err;
}

}  // namespace
