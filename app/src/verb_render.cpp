// skullcut render SCENE -o PNG [--size WxH] [--view NAME]: an offscreen image, no display needed.

#include <cstdio>

#include "cli.h"
#include "engine/offscreen_context.h"
#include "engine/scene_io.h"
#include "window.h"

namespace app {
namespace {

std::string usage() {
  std::string views;
  for (const std::string& v : engine::viewPresetNames()) views += (views.empty() ? "" : "|") + v;
  return "usage: skullcut render SCENE -o PNG [--size WxH] [--view " + views + "]\n"
         "  Draws SCENE through OSMesa (Mesa's CPU renderer) into a PNG, with axes and a scale bar in mm.\n"
         "  SCENE      a scene written by skullcut (.glb, .gltf: every fragment in its pose and colour), any\n"
         "             mesh file, or a named input (skull, phantom)\n"
         "  --size WxH image size in pixels, default 1280x960\n"
         "  --view V   direction of view, default front (the CT frame: x left, y back, z up)\n"
         "  --backend B  osmesa (default, no display) or glfw (a hidden window: needs a display or Xvfb)\n";
}

std::pair<int, int> parseSize(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w < 16 || h < 16 ||
      w > 8192 || h > 8192)
    throw UsageError("render: --size wants WxH, 16 to 8192 pixels a side (got '" + text + "')");
  return {w, h};
}

int run(const std::vector<std::string>& argv) {
  const Args args("render", argv, {"-o", "--size", "--view", "--backend"}, {});
  const std::string backend = args.value("--backend").value_or("osmesa");
  if (backend != "osmesa" && backend != "glfw") throw UsageError("render: --backend is osmesa or glfw");
  const std::string input = args.positional(0, "SCENE");
  if (args.positionals().size() > 1) throw UsageError("render: one SCENE only");
  const std::string out = args.required("-o");
  const auto [width, height] = parseSize(args.value("--size").value_or("1280x960"));
  const std::string viewName = args.value("--view").value_or("front");
  const auto view = engine::viewPresetFromName(viewName);
  if (!view) throw UsageError("render: unknown view '" + viewName + "'\n" + usage());

  Stopwatch clock;
  engine::LoadedScene loaded = engine::loadSceneInput(input);
  engine::Scene scene;
  scene.replace(0, std::move(loaded.fragments), "load " + input);
  progress("render", "loaded " + std::to_string(scene.current().fragments.size()) + " fragments in " +
                         std::to_string(int(clock.ms())) + " ms");
  clock.restart();
  const engine::Camera camera = engine::Camera::framing(scene.current().worldBounds(), *view);
  engine::Image image;
  if (backend == "glfw") {
    Window window(width, height, "skullcut render", false);
    int fw = 0, fh = 0;
    window.framebufferSize(fw, fh);
    if (fw != width || fh != height)
      throw engine::RenderError("the window's framebuffer is " + std::to_string(fw) + "x" + std::to_string(fh));
    engine::Renderer renderer(&Window::procAddress);
    progress("render", "OpenGL " + renderer.glVersion());
    renderer.draw(scene.current(), camera, {}, width, height);
    image = renderer.readPixels(width, height);
  } else {
    image = engine::renderOffscreen(scene.current(), camera, {}, width, height);
  }
  progress("render", "drew " + std::to_string(width) + "x" + std::to_string(height) + " in " +
                         std::to_string(int(clock.ms())) + " ms");
  engine::writePng(out, image);
  return 0;
}

const RegisterVerb kRegister({"render", "an offscreen PNG of a scene or mesh (no display needed)", "", run, usage});

}  // namespace
}  // namespace app
