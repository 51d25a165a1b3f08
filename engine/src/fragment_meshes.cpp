#include "fragment_meshes.h"

namespace engine {

FragmentMeshes::~FragmentMeshes() {
  worker_.reset();
  for (auto& [key, e] : entries_) {
    release(e.full);
    release(e.proxy);
  }
}

FragmentMeshes::Buffers FragmentMeshes::upload(const DrawMesh& d) {
  Buffers b;
  if (d.indices.empty()) return b;
  gl_.GenVertexArrays(1, &b.vao);
  gl_.BindVertexArray(b.vao);
  gl_.GenBuffers(1, &b.vbo);
  gl_.BindBuffer(GL_ARRAY_BUFFER, b.vbo);
  gl_.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(d.vertices.size() * sizeof(float)), d.vertices.data(), GL_STATIC_DRAW);
  gl_.GenBuffers(1, &b.ebo);
  gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, b.ebo);
  gl_.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(d.indices.size() * sizeof(uint32_t)), d.indices.data(),
                 GL_STATIC_DRAW);
  const GLsizei stride = GLsizei(DrawMesh::kFloatsPerVertex * sizeof(float));
  gl_.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
  gl_.EnableVertexAttribArray(0);
  gl_.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(3 * sizeof(float)));
  gl_.EnableVertexAttribArray(1);
  gl_.BindVertexArray(0);
  b.indexCount = GLsizei(d.indices.size());
  return b;
}

void FragmentMeshes::release(Buffers& b) {
  if (b.empty()) return;
  gl_.DeleteBuffers(1, &b.vbo);
  gl_.DeleteBuffers(1, &b.ebo);
  gl_.DeleteVertexArrays(1, &b.vao);
  b = {};
}

// A fresh entry when geometry is new, or when a freed geometry's address came back.
FragmentMeshes::Entry& FragmentMeshes::entry(const std::shared_ptr<const FragmentGeometry>& geometry, bool& isNew) {
  auto it = entries_.find(geometry.get());
  isNew = it == entries_.end() || it->second.owner.lock() != geometry;
  if (!isNew) return it->second;
  if (it != entries_.end()) {
    release(it->second.full);
    release(it->second.proxy);
  }
  Entry& e = entries_[geometry.get()];
  e = Entry{};
  e.owner = geometry;
  return e;
}

void FragmentMeshes::takeFinished() {
  if (!worker_) return;
  for (DrawMeshWorker::Finished& f : worker_->takeFinished()) {
    const auto owner = f.owner.lock();
    auto it = entries_.find(f.key);
    if (!owner || it == entries_.end() || it->second.owner.lock() != owner) continue;  // no longer drawn
    Buffers& target = f.proxy ? it->second.proxy : it->second.full;
    release(target);
    target = upload(*f.mesh);
  }
}

const SceneSnapshot& FragmentMeshes::begin(const SceneSnapshot& scene, bool interactive) {
  for (auto& [key, e] : entries_) e.used = false;
  if (interactive) takeFinished();
  bool whole = true;
  for (const FragmentState& f : scene.fragments) {
    if (!f.visible || !f.geometry || f.geometry->mesh().empty()) continue;
    bool isNew = false;
    Entry& e = entry(f.geometry, isNew);
    e.used = true;
    if (!interactive && e.full.empty()) e.full = upload(makeDrawMesh(f.geometry->mesh(), false));
    if (interactive && isNew) {
      if (!worker_) worker_ = std::make_unique<DrawMeshWorker>(proxyParams_);
      worker_->request(f.geometry);
    }
    whole = whole && !(e.full.empty() && e.proxy.empty());
  }
  if (!interactive) {
    lastWhole_ = {};
    return scene;
  }
  if (whole) {
    lastWhole_ = scene;
    return scene;
  }
  return lastWhole_.fragments.empty() ? scene : lastWhole_;
}

const FragmentMeshes::Buffers* FragmentMeshes::choose(const FragmentGeometry& geometry, bool proxies, bool& isProxy) {
  isProxy = false;
  const auto it = entries_.find(&geometry);
  if (it == entries_.end()) return nullptr;
  Entry& e = it->second;
  e.used = true;
  isProxy = !e.proxy.empty() && (proxies || e.full.empty());
  if (isProxy) return &e.proxy;
  return e.full.empty() ? nullptr : &e.full;
}

void FragmentMeshes::end() {
  for (auto it = entries_.begin(); it != entries_.end();) {
    if (it->second.used) {
      ++it;
      continue;
    }
    release(it->second.full);
    release(it->second.proxy);
    if (worker_) worker_->cancel(it->first);
    it = entries_.erase(it);
  }
}

}  // namespace engine
