#include "window.h"

#include <GLFW/glfw3.h>

#include <stdexcept>

namespace app {

namespace {

std::string lastGlfwError() {
  const char* description = nullptr;
  glfwGetError(&description);
  return description ? description : "unknown GLFW error";
}

}  // namespace

Window::Window(int width, int height, const std::string& title, bool visible) {
  if (!glfwInit()) throw std::runtime_error("no display for a window (" + lastGlfwError() + ")");
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_SAMPLES, 0);  // no multisampling: images compare with the offscreen ones
  glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_SCALE_TO_MONITOR, GLFW_FALSE);
  window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!window_) {
    const std::string why = lastGlfwError();
    glfwTerminate();
    throw std::runtime_error("cannot open an OpenGL 3.3 core window (" + why + ")");
  }
  makeCurrent();
}

Window::~Window() {
  if (window_) glfwDestroyWindow(window_);
  glfwTerminate();
}

void Window::makeCurrent() { glfwMakeContextCurrent(window_); }

void* Window::procAddress(const char* name) { return reinterpret_cast<void*>(glfwGetProcAddress(name)); }

void Window::framebufferSize(int& width, int& height) const { glfwGetFramebufferSize(window_, &width, &height); }

}  // namespace app
