#include "engine/offscreen_context.h"

#include <GL/osmesa.h>

#include <string>

namespace engine {

namespace {
constexpr int kMaxSide = 8192;
}

OffscreenContext::OffscreenContext(int width, int height) {
  if (width <= 0 || height <= 0 || width > kMaxSide || height > kMaxSide)
    throw RenderError("an offscreen image of " + std::to_string(width) + "x" + std::to_string(height) +
                      " pixels (1 to " + std::to_string(kMaxSide) + " a side)");
  const int attributes[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                            OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                            OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  context_ = OSMesaCreateContextAttribs(attributes, nullptr);
  if (!context_) throw RenderError("OSMesa could not create an OpenGL 3.3 core context");
  resize(width, height);
}

OffscreenContext::~OffscreenContext() {
  if (context_) OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

void OffscreenContext::resize(int width, int height) {
  if (width <= 0 || height <= 0 || width > kMaxSide || height > kMaxSide)
    throw RenderError("an offscreen image of " + std::to_string(width) + "x" + std::to_string(height) + " pixels");
  width_ = width;
  height_ = height;
  buffer_.assign(size_t(width) * size_t(height) * 4, 0);
  makeCurrent();
}

void OffscreenContext::makeCurrent() {
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(context_), buffer_.data(), GL_UNSIGNED_BYTE, width_, height_))
    throw RenderError("OSMesa could not make its context current");
}

void* OffscreenContext::procAddress(const char* name) { return reinterpret_cast<void*>(OSMesaGetProcAddress(name)); }

Image renderOffscreen(const SceneSnapshot& scene, const Camera& camera, const Overlay& overlay, int width, int height,
                      const RenderSettings& settings) {
  OffscreenContext context(width, height);
  Renderer renderer(&OffscreenContext::procAddress);
  renderer.draw(scene, camera, overlay, width, height, settings);
  return renderer.readPixels(width, height);
}

}  // namespace engine
