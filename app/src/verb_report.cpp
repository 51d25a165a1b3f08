// skullcut report PLAN_OR_SCENE -o DIR: the review page of a plan (run headless into DIR first) or of a
// scene file skullcut wrote (its plan's tables from the file's extras, two views rendered).

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli.h"
#include "engine/error.h"
#include "engine/scene_io.h"
#include "plan.h"
#include "review_page.h"

namespace app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;

const char* kReportUsage =
    "usage: skullcut report PLAN_OR_SCENE -o DIR\n"
    "  Writes DIR/index.html, a review page that opens offline in any browser: the 3D scene (fragments by\n"
    "  name and colour, landmarks), the movements table, the measurements before and after, every cut's\n"
    "  report and the rendered images. A plan (.json) is run into DIR first, as `skullcut plan` would; a\n"
    "  scene (.glb/.gltf, e.g. a plan's export) is shown with the tables its extras hold and two rendered views.\n";

ReviewInput fromSession(PlanSession& session, const std::string& title) {
  ReviewInput in;
  in.title = title;
  in.scene = session.scene().snapshot();
  in.planning = planningJson(session.scene().current());
  in.steps = session.reports();
  for (const ordered_json& s : session.reports())
    if (s.value("op", "") == "render" && s.contains("file"))
      in.images.push_back(fs::path(s["file"].get<std::string>()).filename().string());
  return in;
}

json readJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw engine::IoError(path, "cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return json::parse(ss.str());
  } catch (const json::parse_error& e) {
    throw engine::IoError(path, std::string("not JSON: ") + e.what());
  }
}

int runReport(const std::vector<std::string>& argv) {
  const Args args("report", argv, {"-o"}, {});
  const std::string input = args.positional(0, "PLAN_OR_SCENE");
  if (args.positionals().size() > 1) throw UsageError("report: one PLAN_OR_SCENE only");
  const std::string dir = args.required("-o");
  if (!fs::exists(threeJsPath()))
    throw engine::IoError(threeJsPath(), "three.js is not installed (bash scripts/setup.sh bundles it from npm's three)");
  const std::string title = "skullcut review: " + fs::path(input).filename().string();
  if (fs::path(input).extension() == ".json") {
    const json plan = readJsonFile(input);
    const fs::path parent = fs::path(input).parent_path();
    try {
      runPlan(plan, dir, parent.empty() ? "." : parent.string(),
              [&](PlanSession& session) { writeReviewPage(dir, fromSession(session, title)); });
    } catch (const StepError& e) {
      throw engine::GeometryError(e.what());
    }
  } else {
    const std::string ext = fs::path(input).extension().string();
    if (ext != ".glb" && ext != ".gltf") throw UsageError("report: PLAN_OR_SCENE is a plan (.json) or a scene (.glb, .gltf)");
    const engine::LoadedScene loaded = engine::readSceneGltf(input);  // fails here on a bad file, before any write
    fs::create_directories(dir);
    PlanSession session(dir, ".");
    try {
      session.run({{"op", "load"}, {"input", fs::absolute(input).string()}});
      for (const char* view : {"iso", "front"})
        session.run({{"op", "render"}, {"file", std::string(view) + ".png"}, {"view", view}, {"size", {800, 600}}});
    } catch (const StepError& e) {
      throw engine::GeometryError(e.what());
    }
    ReviewInput in = fromSession(session, title);
    const json extras = json::parse(loaded.extrasJson.empty() ? "{}" : loaded.extrasJson, nullptr, false);
    if (extras.is_object() && extras.contains("skullcut") && extras["skullcut"].is_object()) {
      const json& s = extras["skullcut"];
      if (s.contains("review") && s["review"].is_object()) in.planning = s["review"];
      if (s.contains("reports") && s["reports"].is_array()) in.steps = s["reports"];
    }
    writeReviewPage(dir, in);
  }
  progress("report", "wrote " + (fs::path(dir) / "index.html").string());
  return 0;
}

const RegisterVerb kReport({"report", "a review page (DIR/index.html, offline) of a plan or a scene", kReportUsage, runReport});

}  // namespace
}  // namespace app
