#include "session_worker.h"

#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <filesystem>

#include "cut/scene_cut.h"
#include "engine/file_write.h"
#include "engine/mesh_topology.h"
#include "engine/scene_io.h"
#include "plan.h"
#include "review_page.h"

namespace app {

struct SessionWorker::Impl {
  explicit Impl(engine::SnapshotChannel& c, std::string out) : channel(c), session(out, ".", &c) {}
  engine::SnapshotChannel& channel;
  PlanSession session;
  std::string autosavePath, statusPath;
  mutable std::mutex mutex;  // guards status and queue
  std::condition_variable wake;
  std::deque<std::function<void()>> queue;
  bool stopping = false;
  Status status;
  uint64_t collisionReadyVersion = 0;  // the snapshot version whose collision models are built (worker thread)
  // Builds cut targets in the background (warmCutTargets); never waited for by the worker.
  std::thread warmer;
  std::atomic<bool> warming{false};
};

SessionWorker::SessionWorker(engine::SnapshotChannel& channel, std::string outputDir, std::string autosavePath,
                             std::string statusPath)
    : impl_(new Impl(channel, std::move(outputDir))) {
  impl_->autosavePath = std::move(autosavePath);
  impl_->statusPath = std::move(statusPath);
  thread_ = std::thread([this] { loop(); });
}

SessionWorker::~SessionWorker() {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->stopping = true;
    impl_->queue.clear();
  }
  impl_->wake.notify_all();
  thread_.join();
  if (impl_->warmer.joinable()) impl_->warmer.join();
  delete impl_;
}

void SessionWorker::enqueue(std::function<void()> job) {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->queue.push_back(std::move(job));
    impl_->status.busy = true;
  }
  impl_->wake.notify_one();
}

void SessionWorker::loop() {
  for (;;) {
    std::function<void()> job;
    {
      std::unique_lock<std::mutex> lock(impl_->mutex);
      impl_->wake.wait(lock, [&] { return impl_->stopping || !impl_->queue.empty(); });
      if (impl_->stopping) return;
      job = std::move(impl_->queue.front());
      impl_->queue.pop_front();
    }
    job();
    {
      std::lock_guard<std::mutex> lock(impl_->mutex);
      impl_->status.busy = !impl_->queue.empty();
      impl_->status.working.clear();
    }
    warmCutTargets();
  }
}

// After each command, the cut targets of the selected fragment and then the other visible ones are
// built on a background thread (cut::cutTargetFor keeps them), so the first cut of a fragment pays
// only for its section: about 0.15 s at 1M triangles each, at the idle scheduling class. The worker
// never waits for it; a command that comes first builds its own. At most one warmer runs; it stops at
// the worker's end.
void SessionWorker::warmCutTargets() {
  if (impl_->warming.load()) return;
  if (impl_->warmer.joinable()) impl_->warmer.join();  // finished
  const engine::SceneSnapshot scene = impl_->session.scene().current();
  const engine::FragmentId selected = impl_->session.scene().selected();
  std::vector<std::shared_ptr<const engine::FragmentGeometry>> order;
  for (const engine::FragmentState& f : scene.fragments)
    if (f.id == selected) order.push_back(f.geometry);
  for (const engine::FragmentState& f : scene.fragments)
    if (f.id != selected && f.visible && order.size() < 4) order.push_back(f.geometry);
  impl_->warming.store(true);
  impl_->warmer = std::thread([this, order] {
    // Only on time nobody else wants: the window's frames and the servo loop come first (a busy UI
    // thread lets a click and the key after it arrive in the wrong order).
    sched_param idle{};
    pthread_setschedparam(pthread_self(), SCHED_IDLE, &idle);
    for (const std::shared_ptr<const engine::FragmentGeometry>& g : order) {
      {
        std::lock_guard<std::mutex> lock(impl_->mutex);
        if (impl_->stopping) break;
      }
      try {
        cut::cutTargetFor(g);
      } catch (const std::exception&) {
        break;  // only a head start: the cut itself reports what is wrong
      }
    }
    impl_->warming.store(false);
  });
}

// The status file: the plan's length, the scene's fragments and whether their collision models are built.
void SessionWorker::writeStatusFile() {
  if (impl_->statusPath.empty()) return;
  PlanSession& s = impl_->session;
  nlohmann::ordered_json fragments = nlohmann::ordered_json::array();
  for (const engine::FragmentState& f : s.scene().current().fragments) {
    const engine::MeshAdjacency a(f.geometry->mesh());
    fragments.push_back({{"name", f.name}, {"triangles", f.geometry->mesh().nTriangles()},
                         {"closed", a.isClosed()}, {"volume", f.geometry->volume()}, {"visible", f.visible}});
  }
  const uint64_t version = impl_->channel.version();
  const nlohmann::ordered_json status = {{"steps", s.plan()["steps"].size()},
                                         {"snapshot", version},
                                         {"collision_models_ready", impl_->collisionReadyVersion == version},
                                         {"fragments", fragments}};
  try {
    engine::writeFileAtomically(impl_->statusPath, status.dump(2) + "\n");
  } catch (const std::exception&) {
  }
}

void SessionWorker::noteCollisionModelsReady(uint64_t version) {
  enqueue([this, version] {
    if (version != impl_->channel.version() || version == impl_->collisionReadyVersion) return;
    impl_->collisionReadyVersion = version;
    writeStatusFile();
  });
}

// Called on the worker thread after a command: history and files follow the scene.
void SessionWorker::afterChange() {
  PlanSession& s = impl_->session;
  if (!impl_->autosavePath.empty()) {
    try {
      engine::writeFileAtomically(impl_->autosavePath, s.plan().dump(2) + "\n");
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(impl_->mutex);
      impl_->status.lastError = std::string("autosave failed: ") + e.what();
    }
  }
  writeStatusFile();
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->status.undoLabels = s.scene().undoLabels();
  impl_->status.redoLabels = s.scene().redoLabels();
  impl_->status.steps = s.plan()["steps"].size();
  impl_->status.selected = s.scene().selected();
}

void SessionWorker::post(nlohmann::json step) {
  enqueue([this, step = std::move(step)] {
    {
      std::lock_guard<std::mutex> lock(impl_->mutex);
      impl_->status.working = step.value("op", std::string("step"));
    }
    try {
      const nlohmann::ordered_json report = impl_->session.run(step);
      std::lock_guard<std::mutex> lock(impl_->mutex);
      impl_->status.lastError.clear();
      if (report.contains("cut")) impl_->status.lastCut = report;
      if (report.contains("notes")) {  // a load step's series and why, repairs, iso: to the status line
        std::string notes;
        for (const auto& n : report["notes"]) notes += (notes.empty() ? "" : "; ") + n.get<std::string>();
        impl_->status.lastMessage = notes;
      }
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(impl_->mutex);
      impl_->status.lastError = e.what();
    }
    afterChange();
  });
}

void SessionWorker::replay(const nlohmann::json& plan) {
  if (!plan.is_object() || !plan.contains("steps") || !plan["steps"].is_array()) {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->status.lastError = "not a plan: {\"skullcut_plan\": 1, \"steps\": [...]}";
    return;
  }
  for (const nlohmann::json& step : plan["steps"]) post(step);
}

void SessionWorker::undo() {
  enqueue([this] {
    impl_->session.undo();
    afterChange();
  });
}

void SessionWorker::redo() {
  enqueue([this] {
    impl_->session.redo();
    afterChange();
  });
}

void SessionWorker::select(engine::FragmentId id) {
  enqueue([this, id] {
    impl_->session.scene().select(id);
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->status.selected = id;
  });
}

void SessionWorker::savePlan(const std::string& path) {
  enqueue([this, path] {
    std::string message, error;
    try {
      engine::writeFileAtomically(path, impl_->session.plan().dump(2) + "\n");
      message = "saved the plan to " + path;
    } catch (const std::exception& e) {
      error = e.what();
    }
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->status.lastMessage = message;
    if (!error.empty()) impl_->status.lastError = error;
  });
}

void SessionWorker::exportScene(const std::string& path) {
  enqueue([this, path] {
    std::string message, error;
    try {
      const engine::SceneSnapshot& scene = impl_->session.scene().current();
      const nlohmann::json extras = {{"skullcut", {{"plan", impl_->session.plan()}, {"reports", impl_->session.reports()},
                                                   {"review", planningJson(scene)}}}};
      engine::writeSceneGltf(path, scene, extras.dump());
      // The review page beside it, for a colleague without skullcut: PATH-review/index.html.
      const std::string page = (std::filesystem::path(path).replace_extension("").string()) + "-review";
      writeReviewPage(page, {"skullcut review: " + std::filesystem::path(path).filename().string(),
                             impl_->session.scene().snapshot(), planningJson(scene), impl_->session.reports(), {}});
      message = "exported the scene to " + path + " and its review page to " + page + "/index.html";
    } catch (const std::exception& e) {
      error = e.what();
    }
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->status.lastMessage = message;
    if (!error.empty()) impl_->status.lastError = error;
  });
}

SessionWorker::Status SessionWorker::status() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->status;
}

bool SessionWorker::idle() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return !impl_->status.busy && impl_->queue.empty();
}

}  // namespace app
