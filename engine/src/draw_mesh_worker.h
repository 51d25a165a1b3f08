#pragma once
// DrawMeshWorker: the renderer's background thread. For each geometry asked for it makes the DrawMeshes
// (draw_mesh.h) off the render thread, in two stages so that large fragments show early: first the
// proxies of everything asked for (with the full meshes' normals), then the full meshes in vertex-cache
// order (a mesh too small for a proxy has its full mesh made in the first stage). The render thread
// takes what is finished once a frame and uploads it; it never waits for the worker.

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "engine/draw_mesh.h"
#include "engine/scene_snapshot.h"

namespace engine {

class DrawMeshWorker {
 public:
  struct Finished {
    const FragmentGeometry* key = nullptr;
    std::weak_ptr<const FragmentGeometry> owner;
    std::shared_ptr<const DrawMesh> mesh;
    bool proxy = false;  // the proxy stage (mesh may be empty: no proxy for this geometry)
  };

  explicit DrawMeshWorker(ProxyParams params) : params_(params) {}
  ~DrawMeshWorker();  // stops the thread; what it was making is dropped
  DrawMeshWorker(const DrawMeshWorker&) = delete;
  DrawMeshWorker& operator=(const DrawMeshWorker&) = delete;

  // Queues geometry unless it is queued or being made (the thread starts on the first request).
  void request(const std::shared_ptr<const FragmentGeometry>& geometry);
  // Forgets a geometry the renderer no longer draws: its queued work is dropped.
  void cancel(const FragmentGeometry* key);
  std::vector<Finished> takeFinished();
  size_t inProgress() const;  // queued, being made, or finished and not taken yet (0: nothing left)

 private:
  void run();

  ProxyParams params_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::shared_ptr<const FragmentGeometry>> queue_;      // first stage
  std::deque<std::shared_ptr<const FragmentGeometry>> fullQueue_;  // second stage, after every first one
  std::set<const FragmentGeometry*> pending_;  // queued or being made
  std::vector<Finished> finished_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace engine
