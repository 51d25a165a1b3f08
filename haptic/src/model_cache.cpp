#include "haptic/model_cache.h"

#include <chrono>

namespace haptic {

const CollisionModel* ModelTable::find(const engine::FragmentGeometry* geometry) const noexcept {
  for (const auto& [key, model] : entries)
    if (key == geometry) return model.get();
  return nullptr;
}

ModelCache::ModelCache(CollisionModelParams params) : params_(params), table_(std::make_shared<const ModelTable>()) {}

ModelCache::~ModelCache() { stop(); }

size_t ModelCache::update(const engine::SceneSnapshot& snapshot) {
  drainRetired();
  const std::shared_ptr<const ModelTable> old = table();
  auto next = std::make_shared<ModelTable>();
  size_t built = 0;
  for (const engine::FragmentState& f : snapshot.fragments) {
    if (!f.geometry || next->find(f.geometry.get())) continue;
    for (const auto& entry : old->entries)
      if (entry.first == f.geometry.get()) next->entries.push_back(entry);
    if (next->find(f.geometry.get())) continue;
    next->entries.emplace_back(f.geometry.get(), CollisionModel::build(f.geometry, params_));
    ++built;
  }
  bool same = next->entries.size() == old->entries.size();
  for (size_t i = 0; same && i < next->entries.size(); ++i) same = next->entries[i].first == old->entries[i].first;
  if (!same) {
    table_.store(std::move(next), std::memory_order_release);
    version_.fetch_add(1, std::memory_order_acq_rel);
  }
  return built;
}

bool ModelCache::ready(const engine::SceneSnapshot& snapshot) const {
  const std::shared_ptr<const ModelTable> t = table();
  for (const engine::FragmentState& f : snapshot.fragments)
    if (f.geometry && !t->find(f.geometry.get())) return false;
  return true;
}

void ModelCache::start(const engine::SnapshotChannel& channel, int pollMs) {
  stop();
  stop_.store(false);
  worker_ = std::thread([this, &channel, pollMs] {
    uint64_t seen = ~uint64_t(0);
    while (!stop_.load(std::memory_order_acquire)) {
      drainRetired();
      const uint64_t v = channel.version();
      if (v != seen) {
        seen = v;
        try {
          update(*channel.acquire());
        } catch (...) {
          // A model that cannot be built leaves that fragment without collision; the loop goes on.
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(pollMs));
    }
  });
}

void ModelCache::stop() {
  stop_.store(true, std::memory_order_release);
  if (worker_.joinable()) worker_.join();
}

bool ModelCache::retire(std::shared_ptr<const void> object) noexcept { return retired_.push(std::move(object)); }

void ModelCache::drainRetired() {
  std::shared_ptr<const void> dropped;
  while (retired_.pop(dropped)) dropped.reset();
}

}  // namespace haptic
