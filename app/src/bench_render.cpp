// skullcut bench render: frame time of the renderer through OSMesa (Mesa's llvmpipe, on the CPU) for
// the CT skull at 1M triangles, and for the default skull, with the camera turning 3 degrees a frame.
//   still        MeshDetail::Full, what images and the render verb draw: the full mesh, uploaded in the
//                first frame
//   interactive  MeshDetail::Interactive with the level of detail on, as the workbench draws: meshes made
//                in the background (the first frames do not wait for them), and while the camera turns the
//                proxy when InteractionDetail says the full frames are too slow. Also the frame from the
//                full mesh (full_frame_ms), and how much the proxy's image differs from the full one's at
//                rest (the fraction of the bone's pixels off by more than the golden tests' tolerance).

#include <chrono>
#include <cstring>
#include <thread>

#include "bench.h"
#include "cli.h"
#include "engine/default_data.h"
#include "engine/interaction_detail.h"
#include "engine/offscreen_context.h"
#include "engine/renderer.h"

namespace app {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

constexpr int kGoldenTolerance = 12;  // per channel, as the golden-image tests compare

nlohmann::ordered_json stillCase(const engine::SceneSnapshot& scene, const engine::Camera& camera, int w, int h,
                                 int repetitions) {
  engine::OffscreenContext context(w, h);
  engine::Renderer renderer(&engine::OffscreenContext::procAddress);
  const auto t0 = Clock::now();
  renderer.draw(scene, camera, {}, w, h);
  renderer.readPixels(1, 1);  // waits for the frame
  const double firstMs = msSince(t0);
  engine::Camera turning = camera;
  const double frameMs = medianMs(std::max(repetitions, 5), [&] {
    turning.orbit(3.0, 0.0);
    renderer.draw(scene, turning, {}, w, h);
    renderer.readPixels(1, 1);
  });
  return {{"interactive", false}, {"first_frame_ms", firstMs}, {"frame_ms", frameMs}, {"fps", 1000.0 / frameMs}};
}

// The first frames of a new fragment: drawn at once (without it), then with its proxy, then its full mesh.
nlohmann::ordered_json loadingFrames(engine::Renderer& renderer, const engine::SceneSnapshot& scene,
                                     const engine::Camera& camera, int w, int h) {
  engine::RenderSettings settings;
  settings.detail = engine::MeshDetail::Interactive;
  const auto t0 = Clock::now();
  double firstMs = 0.0, longestMs = 0.0, proxyShownMs = -1.0, fullShownMs = -1.0;
  for (int frame = 0; fullShownMs < 0.0 && msSince(t0) < 60000.0; ++frame) {
    const auto f0 = Clock::now();
    renderer.draw(scene, camera, {}, w, h, settings);
    renderer.readPixels(1, 1);
    const double ms = msSince(f0);
    if (frame == 0) firstMs = ms;
    longestMs = std::max(longestMs, ms);
    const engine::DrawReport& r = renderer.lastDraw();
    if (proxyShownMs < 0.0 && r.proxyFragments > 0) proxyShownMs = msSince(t0);
    if (r.fragments > 0 && r.fullDetail() && renderer.preparing() == 0) fullShownMs = msSince(t0);
    if (r.fragments == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));  // nothing to draw yet
  }
  return {{"first_frame_ms", firstMs},
          {"proxy_shown_ms", proxyShownMs},
          {"full_shown_ms", fullShownMs},
          {"longest_loading_frame_ms", longestMs}};
}

nlohmann::ordered_json interactiveCase(const engine::SceneSnapshot& scene, const engine::Camera& camera, int w, int h,
                                       int repetitions) {
  engine::OffscreenContext context(w, h);
  engine::Renderer renderer(&engine::OffscreenContext::procAddress);
  nlohmann::ordered_json out = {{"interactive", true}};
  out.update(loadingFrames(renderer, scene, camera, w, h));
  engine::RenderSettings full;
  full.detail = engine::MeshDetail::Interactive;
  engine::InteractionDetail detail;
  engine::Camera turning = camera;
  std::vector<double> fullFrames;
  const int frames = std::max(repetitions, 5);
  const double fullMs = medianMs(frames, [&] {
    const auto t0 = Clock::now();
    turning.orbit(3.0, 0.0);
    renderer.draw(scene, turning, {}, w, h, full);
    renderer.readPixels(1, 1);
    detail.frameDrawn(msSince(t0), !renderer.lastDraw().fullDetail());
  });
  // The camera turns every frame; InteractionDetail decides from the full frames just measured.
  size_t lodFrames = 0;
  double clockMs = 0.0;
  const double frameMs = medianMs(frames, [&] {
    const auto t0 = Clock::now();
    turning.orbit(3.0, 0.0);
    detail.moved(clockMs);
    engine::RenderSettings s = full;
    s.proxies = detail.proxies(clockMs);
    renderer.draw(scene, turning, {}, w, h, s);
    renderer.readPixels(1, 1);
    const double ms = msSince(t0);
    clockMs += ms;
    detail.frameDrawn(ms, !renderer.lastDraw().fullDetail());
    if (renderer.lastDraw().proxyFragments > 0) lodFrames += 1;
  });
  // At rest: the proxy's image against the full mesh's.
  renderer.draw(scene, camera, {}, w, h, full);
  const engine::Image fullImage = renderer.readPixels(w, h);
  const size_t fullTriangles = renderer.lastDraw().triangles;
  engine::RenderSettings proxy = full;
  proxy.proxies = true;
  renderer.draw(scene, camera, {}, w, h, proxy);
  const engine::Image proxyImage = renderer.readPixels(w, h);
  const size_t proxyTriangles = renderer.lastDraw().proxyFragments > 0 ? renderer.lastDraw().triangles : 0;
  const engine::ImageDifference d = engine::compareImages(fullImage, proxyImage, kGoldenTolerance);
  size_t bone = 0;
  const uint8_t* background = fullImage.pixel(0, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (std::memcmp(fullImage.pixel(x, y), background, 3) != 0) bone += 1;
  out.update({{"frame_ms", frameMs},
              {"fps", 1000.0 / frameMs},
              {"full_frame_ms", fullMs},
              {"lod_frames", lodFrames},
              {"lod_triangles", proxyTriangles},
              {"full_triangles", fullTriangles},
              {"proxy_image_differing_bone_fraction", bone > 0 ? double(d.differingPixels) / double(bone) : 0.0},
              {"proxy_image_differing_fraction", d.fraction},
              {"proxy_image_max_channel_delta", d.maxChannelDelta}});
  return out;
}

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
      for (const bool interactive : {false, true}) {
        nlohmann::ordered_json row = {
            {"mesh", c.name}, {"triangles", triangles}, {"size", std::to_string(w) + "x" + std::to_string(h)}};
        row.update(interactive ? interactiveCase(scene, camera, w, h, repetitions)
                               : stillCase(scene, camera, w, h, repetitions));
        out.push_back(row);
        std::string line = c.name + " " + row["size"].get<std::string>() + (interactive ? " interactive" : " still") +
                           ": " + std::to_string(row["frame_ms"].get<double>()) + " ms a frame";
        if (interactive)
          line += " (full mesh " + std::to_string(row["full_frame_ms"].get<double>()) + " ms, proxy of " +
                  std::to_string(row["lod_triangles"].get<size_t>()) + " triangles)";
        progress("bench", line);
      }
    }
  }
  return {{"bench", "render"}, {"renderer", "OSMesa llvmpipe, OpenGL 3.3 core"}, {"repetitions", repetitions},
          {"cases", out}};
}

const RegisterBenchSuite kRender(
    {"render",
     "frame time of the renderer through OSMesa (llvmpipe) for the default skull and the\n"
     "         CT skull at 1M triangles, at 1280x960 and 640x480, turning the camera: still\n"
     "         (full meshes) and interactive (level of detail on, meshes made in the background)",
     benchRender});

}  // namespace
}  // namespace app
