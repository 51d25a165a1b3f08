#pragma once
// The command layer: every scene operation a user can do, as one JSON step {"op": ...}. `skullcut plan`,
// `skullcut demo` and the workbench all go through PlanSession, so whatever is done in the window can be
// saved as a plan and replayed headless to the same result. The format is in docs/plan-format.md.

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/offscreen_context.h"
#include "engine/renderer.h"
#include "engine/scene.h"

namespace app {

// A step that cannot be done: names the step ("step 3 (cut-plane of 'mandible')") and why.
class StepError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class PlanSession {
 public:
  // outputDir: where render and export steps write (relative file names); baseDir: where load steps'
  // relative paths are found (the plan file's folder).
  // channel: where the scene publishes its snapshots (the workbench's renderer reads them), or null.
  PlanSession(std::string outputDir, std::string baseDir, engine::SnapshotChannel* channel = nullptr);
  ~PlanSession();

  // Runs one step. A step that changes the scene is one undoable scene step; on failure (StepError,
  // with the step named by its 1-based index) the scene is exactly as before. Returns the step's report.
  nlohmann::ordered_json run(const nlohmann::json& step);

  engine::Scene& scene() { return scene_; }
  const engine::Scene& scene() const { return scene_; }
  // The steps that made the current scene, in order (undone steps excluded): the plan to save.
  nlohmann::json plan() const;
  void undo();
  void redo();
  const nlohmann::ordered_json& reports() const { return reports_; }
  size_t stepsRun() const { return stepsRun_; }

  // Draws the current scene offscreen (the same renderer as the window's).
  engine::Image render(const engine::Camera& camera, const engine::Overlay& overlay, int width, int height);

 private:
  nlohmann::ordered_json runOp(const nlohmann::json& step, const std::string& op);
  // The surgeon's steps (plan_surgeon.cpp): landmark, measure, frame, a move in the frame, mirror.
  static bool isFrameMove(const nlohmann::json& step);
  nlohmann::ordered_json runPlanningOp(const nlohmann::json& step, const std::string& op);
  nlohmann::ordered_json runFrameMove(const nlohmann::json& step);
  engine::FragmentId fragmentOf(const nlohmann::json& step) const;
  std::string outputPath(const std::string& file) const;
  std::string inputPath(const std::string& file) const;

  std::string outputDir_, baseDir_;
  engine::Scene scene_;
  std::vector<nlohmann::json> applied_, undone_;  // scene-changing steps, parallel to the scene history
  nlohmann::ordered_json reports_ = nlohmann::ordered_json::array();
  size_t stepsRun_ = 0;
  std::unique_ptr<engine::OffscreenContext> context_;
  std::unique_ptr<engine::Renderer> renderer_;
};

// report.json's landmarks (name, fragment, point), measurements (name, kind, unit, initial, value) and
// movements (fragment, anterior_mm, superior_mm, left_mm, pitch_deg, roll_deg, yaw_deg), as they stand.
nlohmann::ordered_json planningJson(const engine::SceneSnapshot& snapshot);

// Runs a whole plan ({"skullcut_plan": 1, "steps": [...]}) into dir. Stops at the first failing step;
// DIR/report.json is written in every case (with the error), then the StepError is rethrown. finished,
// when given, is called with the session after a plan that ran to its end (the review page is made there).
void runPlan(const nlohmann::json& plan, const std::string& dir, const std::string& baseDir,
             const std::function<void(PlanSession&)>& finished = {});

}  // namespace app
