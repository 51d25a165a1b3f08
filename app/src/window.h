#pragma once
// Window: the `glfw` backend of the renderer, an OpenGL 3.3 core context in a GLFW window (the
// workbench's, or a hidden one for `skullcut render --backend glfw`). Needs a display (X11, or Xvfb).

#include <string>

struct GLFWwindow;

namespace app {

class Window {
 public:
  // Throws std::runtime_error with GLFW's reason when there is no display or no 3.3 core context.
  Window(int width, int height, const std::string& title, bool visible);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  GLFWwindow* handle() const { return window_; }
  void makeCurrent();
  static void* procAddress(const char* name);  // for engine::Renderer
  // Framebuffer size in pixels (differs from the window size on high-DPI screens).
  void framebufferSize(int& width, int& height) const;

 private:
  GLFWwindow* window_ = nullptr;
};

}  // namespace app
