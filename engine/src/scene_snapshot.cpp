#include "engine/scene_snapshot.h"

#include "engine/mesh_measures.h"

namespace engine {

FragmentGeometry::FragmentGeometry(Private, TriMesh mesh)
    : mesh_(std::move(mesh)), tree_(mesh_), volume_(signedVolume(mesh_)), area_(surfaceArea(mesh_)) {}

std::shared_ptr<const FragmentGeometry> FragmentGeometry::make(TriMesh mesh) {
  return std::make_shared<const FragmentGeometry>(Private{}, std::move(mesh));
}

const FragmentState* SceneSnapshot::find(FragmentId id) const {
  for (const FragmentState& f : fragments)
    if (f.id == id) return &f;
  return nullptr;
}

const FragmentState* SceneSnapshot::findByName(const std::string& name) const {
  for (const FragmentState& f : fragments)
    if (f.name == name) return &f;
  return nullptr;
}

const Landmark* SceneSnapshot::findLandmark(const std::string& name) const {
  for (const Landmark& l : landmarks)
    if (l.name == name) return &l;
  return nullptr;
}

Aabb SceneSnapshot::worldBounds(bool visibleOnly) const {
  Aabb box;
  for (const FragmentState& f : fragments) {
    if ((visibleOnly && !f.visible) || !f.geometry) continue;
    const Aabb local = f.geometry->bounds();
    if (local.empty()) continue;
    for (int corner = 0; corner < 8; ++corner) {
      const Vec3 p{corner & 1 ? local.hi.x : local.lo.x, corner & 2 ? local.hi.y : local.lo.y,
                   corner & 4 ? local.hi.z : local.lo.z};
      box.extend(f.pose.apply(p));
    }
  }
  return box;
}

SnapshotChannel::SnapshotChannel() : current_(std::make_shared<const SceneSnapshot>()) {}

void SnapshotChannel::publish(std::shared_ptr<const SceneSnapshot> snapshot) {
  const uint64_t v = snapshot ? snapshot->version : 0;
  current_.store(std::move(snapshot), std::memory_order_release);
  version_.store(v, std::memory_order_release);
}

std::shared_ptr<const SceneSnapshot> SnapshotChannel::acquire() const {
  return current_.load(std::memory_order_acquire);
}

}  // namespace engine
