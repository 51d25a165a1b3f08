#pragma once
// SessionWorker: runs the workbench's PlanSession on its own thread, so long work (meshing a CT, a large
// cut) never freezes the window. The UI thread posts commands and reads, every frame, the scene from the
// snapshot channel (lock-free) and a small Status under a mutex (never held during work). After every
// step that changes the scene the plan is autosaved (atomically) beside the input.

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/scene_snapshot.h"

namespace app {

class SessionWorker {
 public:
  struct Status {
    bool busy = false;
    std::string working;          // what is running ("cut skull by plane"), empty when idle
    std::string lastError;        // the last step's error, one line; cleared by the next success
    std::string lastMessage;      // e.g. "saved plan to ..."
    nlohmann::ordered_json lastCut;  // the last cut's report
    std::vector<std::string> undoLabels, redoLabels;
    size_t steps = 0;             // steps in the plan
    engine::FragmentId selected = 0;
  };

  // autosavePath: where the plan is written after each change ("" for none); statusPath: a JSON of the
  // fragments written after each change ("" for none; for tests and scripts).
  SessionWorker(engine::SnapshotChannel& channel, std::string outputDir, std::string autosavePath,
                std::string statusPath);
  ~SessionWorker();  // finishes the running command, drops the queued ones

  // Queues a plan step ({"op": ...}); its result shows in status().
  void post(nlohmann::json step);
  void undo();
  void redo();
  void savePlan(const std::string& path);
  void exportScene(const std::string& path);
  void select(engine::FragmentId id);
  // Runs all the steps of a plan (restoring an autosave, opening a plan).
  void replay(const nlohmann::json& plan);
  // The collision models of every fragment of snapshot version `version` are built. The status file says
  // so ("collision_models_ready") while that version is the scene's, so a script can wait for it.
  void noteCollisionModelsReady(uint64_t version);

  Status status() const;
  bool idle() const;  // nothing running or queued

 private:
  void enqueue(std::function<void()> job);
  void loop();
  void afterChange();
  void writeStatusFile();
  void warmCutTargets();

  struct Impl;
  Impl* impl_;
  std::thread thread_;
};

}  // namespace app
