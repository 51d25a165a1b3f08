// skullcut bench render: frame time of the renderer through OSMesa (Mesa's llvmpipe, on the CPU) for
// the CT skull at 1M triangles, and for the default skull.

#include <chrono>

#include "bench.h"
#include "cli.h"
#include "engine/default_data.h"
#include "engine/offscreen_context.h"
#include "engine/renderer.h"

namespace app {
namespace {

nlohmann::ordered_json benchRender(int repetitions) {
  struct Case {
    std::string name;
    engine::TriMesh mesh;
  };
  std::vector<Case> cases;
  cases.push_back({"default-skull", engine::defaultSkullMesh()});
  cases.push_back({"ct-skull-330", ctSkullMesh(330)});
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (Case& c : cases) {
    engine::SceneSnapshot scene;
    engine::FragmentState f;
    f.id = 1;
    f.name = c.name;
    const size_t triangles = c.mesh.nTriangles();
    f.geometry = engine::FragmentGeometry::make(std::move(c.mesh));
    scene.fragments.push_back(f);
    const engine::Camera camera = engine::Camera::framing(scene.worldBounds(), engine::ViewPreset::Iso);
    for (const auto& [w, h] : {std::pair{1280, 960}, std::pair{640, 480}}) {
      engine::OffscreenContext context(w, h);
      engine::Renderer renderer(&engine::OffscreenContext::procAddress);
      const auto t0 = std::chrono::steady_clock::now();
      renderer.draw(scene, camera, {}, w, h);
      renderer.readPixels(1, 1);  // waits for the frame
      const double firstMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      engine::Camera turning = camera;
      const double frameMs = medianMs(std::max(repetitions, 5), [&] {
        turning.orbit(3.0, 0.0);
        renderer.draw(scene, turning, {}, w, h);
        renderer.readPixels(1, 1);
      });
      out.push_back({{"mesh", c.name},
                     {"triangles", triangles},
                     {"size", std::to_string(w) + "x" + std::to_string(h)},
                     {"first_frame_ms", firstMs},
                     {"frame_ms", frameMs},
                     {"fps", 1000.0 / frameMs}});
      progress("bench", c.name + " " + std::to_string(w) + "x" + std::to_string(h) + ": " + std::to_string(frameMs) +
                            " ms a frame (first, with upload: " + std::to_string(firstMs) + " ms)");
    }
  }
  return {{"bench", "render"}, {"renderer", "OSMesa llvmpipe, OpenGL 3.3 core"}, {"repetitions", repetitions},
          {"cases", out}};
}

const RegisterBenchSuite kRender({"render",
                                  "frame time of the renderer through OSMesa (llvmpipe) for the default skull and the\n"
                                  "         CT skull at 1M triangles, at 1280x960 and 640x480, turning the camera",
                                  benchRender});

}  // namespace
}  // namespace app
