#pragma once
// OffscreenContext: an OpenGL 3.3 core context through OSMesa (Mesa's llvmpipe on the CPU), drawing
// into memory with no display: the `osmesa` backend of the renderer, for `skullcut render`, the demo's
// images and the golden-image tests. Fixed size, no multisampling.

#include <cstdint>
#include <vector>

#include "engine/image.h"
#include "engine/renderer.h"

namespace engine {

class OffscreenContext {
 public:
  // Throws RenderError when OSMesa cannot make a 3.3 core context of that size.
  OffscreenContext(int width, int height);
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

  void makeCurrent();
  void resize(int width, int height);  // keeps the context (and the renderer's uploads)
  int width() const { return width_; }
  int height() const { return height_; }
  static void* procAddress(const char* name);  // for Renderer's loader

 private:
  void* context_ = nullptr;  // OSMesaContext
  int width_ = 0, height_ = 0;
  std::vector<uint8_t> buffer_;
};

// One image of the scene, offscreen: a context, a renderer, one draw. For many images keep a context
// and a renderer instead (uploads are reused).
Image renderOffscreen(const SceneSnapshot& scene, const Camera& camera, const Overlay& overlay, int width, int height,
                      const RenderSettings& settings = {});

}  // namespace engine
