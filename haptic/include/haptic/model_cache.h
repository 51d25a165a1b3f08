#pragma once
// ModelCache: the collision models of the scene's geometries, keyed by the FragmentGeometry pointer
// (geometry is shared between snapshots and only a cut makes new geometry). Built synchronously by
// update() or in the background by start(): a worker watches the SnapshotChannel, builds a model for
// every geometry it has not seen (seconds for 1M triangles) and publishes a new immutable table. The
// servo thread reads version() (one atomic load) and table() (no allocation) and never waits; it
// hands objects it no longer needs to retire(), so that memory is freed off the 1 kHz path.

#include <atomic>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

#include "haptic/collision_model.h"
#include "haptic/spsc_ring.h"

namespace haptic {

struct ModelTable {
  std::vector<std::pair<const engine::FragmentGeometry*, std::shared_ptr<const CollisionModel>>> entries;
  const CollisionModel* find(const engine::FragmentGeometry* geometry) const noexcept;
};

class ModelCache {
 public:
  explicit ModelCache(CollisionModelParams params = {});
  ~ModelCache();  // stops the worker
  ModelCache(const ModelCache&) = delete;
  ModelCache& operator=(const ModelCache&) = delete;

  // Builds what the snapshot lacks and drops models of geometries it no longer holds. Not on the servo
  // thread. Returns the number of models built.
  size_t update(const engine::SceneSnapshot& snapshot);
  // The background worker: polls channel every pollMs and calls update() on each new version.
  void start(const engine::SnapshotChannel& channel, int pollMs = 5);
  void stop();

  // Servo side, lock-free.
  uint64_t version() const noexcept { return version_.load(std::memory_order_acquire); }
  std::shared_ptr<const ModelTable> table() const noexcept { return table_.load(std::memory_order_acquire); }
  // Hands over the servo thread's last reference to something, to be released by the worker (or by the
  // next update()). False when the ring is full: the caller then releases it itself.
  bool retire(std::shared_ptr<const void> object) noexcept;
  // Whether every geometry of the snapshot has a model.
  bool ready(const engine::SceneSnapshot& snapshot) const;

 private:
  void drainRetired();

  CollisionModelParams params_;
  std::atomic<std::shared_ptr<const ModelTable>> table_;
  std::atomic<uint64_t> version_{0};
  SpscRing<std::shared_ptr<const void>> retired_{256};
  std::atomic<bool> stop_{false};
  std::thread worker_;
};

}  // namespace haptic
