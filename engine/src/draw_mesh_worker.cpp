#include "draw_mesh_worker.h"

#include <algorithm>

namespace engine {

DrawMeshWorker::~DrawMeshWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    queue_.clear();
    fullQueue_.clear();
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void DrawMeshWorker::request(const std::shared_ptr<const FragmentGeometry>& geometry) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!pending_.insert(geometry.get()).second) return;
    queue_.push_back(geometry);
    if (!thread_.joinable()) thread_ = std::thread([this] { run(); });
  }
  wake_.notify_one();
}

void DrawMeshWorker::cancel(const FragmentGeometry* key) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto* q : {&queue_, &fullQueue_}) {
    const auto it = std::find_if(q->begin(), q->end(), [&](const auto& g) { return g.get() == key; });
    if (it == q->end()) continue;
    q->erase(it);
    pending_.erase(key);
    return;
  }
  // Being made: it finishes and the renderer drops the result.
}

std::vector<DrawMeshWorker::Finished> DrawMeshWorker::takeFinished() {
  std::lock_guard<std::mutex> lock(mutex_);
  return std::move(finished_);
}

size_t DrawMeshWorker::inProgress() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pending_.size() + finished_.size();
}

void DrawMeshWorker::run() {
  for (;;) {
    std::shared_ptr<const FragmentGeometry> geometry;
    bool firstStage = true;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || !queue_.empty() || !fullQueue_.empty(); });
      if (stop_) return;
      firstStage = !queue_.empty();
      auto& q = firstStage ? queue_ : fullQueue_;
      geometry = std::move(q.front());
      q.pop_front();
    }
    const FragmentGeometry* key = geometry.get();
    auto publish = [&](std::shared_ptr<const DrawMesh> mesh, bool proxy) {
      std::lock_guard<std::mutex> lock(mutex_);
      finished_.push_back({key, geometry, std::move(mesh), proxy});
      if (proxy) {
        fullQueue_.push_back(geometry);
      } else {
        pending_.erase(key);
      }
    };
    if (!firstStage || geometry->mesh().nTriangles() < params_.minTriangles) {
      publish(std::make_shared<const DrawMesh>(makeDrawMesh(geometry->mesh(), true)), false);
    } else {
      const DrawMesh full = makeDrawMesh(geometry->mesh(), false);
      publish(std::make_shared<const DrawMesh>(makeProxyDrawMesh(full, params_)), true);
    }
    geometry.reset();  // outside the lock: the last reference may free a large mesh
  }
}

}  // namespace engine
