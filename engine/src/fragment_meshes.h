#pragma once
// FragmentMeshes: the renderer's uploads, one entry per FragmentGeometry drawn: the full mesh and, for a
// large one, its interaction proxy. MeshDetail::Full uploads the full mesh at once, in the mesh's order;
// MeshDetail::Interactive hands a new geometry to the DrawMeshWorker and uploads what it finished at the
// start of each draw (proxy first, then the full mesh in vertex-cache order), never waiting for it.
// One draw is begin(), choose() for each fragment, end(): end() drops the entries no fragment used.

#include <map>
#include <memory>

#include "draw_mesh_worker.h"
#include "gl_functions.h"

namespace engine {

class FragmentMeshes {
 public:
  struct Buffers {
    GLuint vao = 0, vbo = 0, ebo = 0;
    GLsizei indexCount = 0;
    bool empty() const { return vao == 0; }
  };

  FragmentMeshes(gl::Functions& gl, ProxyParams proxy) : gl_(gl), proxyParams_(proxy) {}
  ~FragmentMeshes();  // stops the worker, then frees the buffers (the context must be current)
  FragmentMeshes(const FragmentMeshes&) = delete;
  FragmentMeshes& operator=(const FragmentMeshes&) = delete;

  // Makes sure every visible fragment of scene has an entry, and returns the scene to draw: scene, or
  // (interactive, a fragment with nothing uploaded yet) the last scene all of whose fragments had
  // something, when there was one.
  const SceneSnapshot& begin(const SceneSnapshot& scene, bool interactive);
  // What geometry is drawn from (its proxy when proxies is set and it has one, or while its full mesh is
  // not uploaded yet); null when nothing is uploaded. Marks the entry as used.
  const Buffers* choose(const FragmentGeometry& geometry, bool proxies, bool& isProxy);
  void end();  // drops the entries that neither begin() nor choose() used this draw

  size_t size() const { return entries_.size(); }
  size_t preparing() const { return worker_ ? worker_->inProgress() : 0; }

 private:
  struct Entry {
    std::weak_ptr<const FragmentGeometry> owner;
    Buffers full, proxy;
    bool used = false;
  };

  Buffers upload(const DrawMesh& mesh);
  void release(Buffers& b);
  Entry& entry(const std::shared_ptr<const FragmentGeometry>& geometry, bool& isNew);
  void takeFinished();

  gl::Functions& gl_;
  ProxyParams proxyParams_;
  std::map<const FragmentGeometry*, Entry> entries_;
  std::unique_ptr<DrawMeshWorker> worker_;  // started by the first interactive draw
  SceneSnapshot lastWhole_;                 // the last scene drawn whole, interactive
};

}  // namespace engine
