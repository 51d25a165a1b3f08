// skullcut plan PLAN.json -o DIR and skullcut demo -o DIR: scripted planning sessions, headless.

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli.h"
#include "engine/error.h"
#include "plan.h"

namespace app {
namespace {

namespace fs = std::filesystem;

const char* kPlanUsage =
    "usage: skullcut plan PLAN.json -o DIR\n"
    "  Runs a planning session written as JSON (docs/plan-format.md; examples in assets/plans/): load a\n"
    "  CT or mesh, plane and contour cuts, landmarks, measurements, moves (in the world or in the patient's\n"
    "  frame), mirroring, deletes, renders, exports. Writes what the steps name into DIR and\n"
    "  DIR/report.json. A step that fails stops the plan with a message naming it; what was done up to it\n"
    "  is still written, and the exit code is 1.\n";

const char* kDemoUsage =
    "usage: skullcut demo -o DIR\n"
    "  A scripted planning session on the default skull, headless (assets/plans/demo.json): a mandibular\n"
    "  setback (two plane cuts through the jaw take out a segment on each side, the front is brought back\n"
    "  to close the gap, as in the paper's Figure A1) and a segment of the cranial vault freed and moved\n"
    "  away. Writes DIR/scene.glb, DIR/before.png, DIR/after*.png and DIR/report.json.\n";

nlohmann::json readPlan(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw engine::IoError(path, "cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return nlohmann::json::parse(ss.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw engine::IoError(path, std::string("not JSON: ") + e.what());
  }
}

int runPlanFile(const std::string& verb, const std::string& path, const std::string& dir) {
  const nlohmann::json plan = readPlan(path);
  const fs::path parent = fs::path(path).parent_path();
  try {
    runPlan(plan, dir, parent.empty() ? "." : parent.string());
  } catch (const StepError& e) {
    throw engine::GeometryError(e.what());
  }
  progress(verb, "wrote " + (fs::path(dir) / "report.json").string());
  return 0;
}

int runPlanVerb(const std::vector<std::string>& argv) {
  const Args args("plan", argv, {"-o"}, {});
  const std::string path = args.positional(0, "PLAN.json");
  if (args.positionals().size() > 1) throw UsageError("plan: one PLAN.json only");
  return runPlanFile("plan", path, args.required("-o"));
}

int runDemoVerb(const std::vector<std::string>& argv) {
  const Args args("demo", argv, {"-o"}, {});
  if (!args.positionals().empty()) throw UsageError("demo: takes no input (it plans on the default skull)");
  return runPlanFile("demo", std::string(SKULLCUT_ASSETS_DIR) + "/plans/demo.json", args.required("-o"));
}

const RegisterVerb kPlan({"plan", "run a scripted planning session (load, cut, move, render, export)", kPlanUsage,
                          runPlanVerb});
const RegisterVerb kDemo({"demo", "a scripted planning session on the default skull (scene.glb, PNGs, report)",
                          kDemoUsage, runDemoVerb});

}  // namespace
}  // namespace app
