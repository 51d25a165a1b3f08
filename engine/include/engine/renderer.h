#pragma once
// Renderer: the one OpenGL 3.3 core renderer of skullcut, used unchanged by the GLFW window (app/) and
// by the OSMesa offscreen context (offscreen_context.h). It draws a SceneSnapshot: shaded fragments in
// their colours (the selected one highlighted), and an overlay of the tools: the transparent cutting
// plane, the blade, the traced contour, contact points with force arrows, axes and a scale bar in mm.
//
// Sections: Camera and views, Overlay, Renderer.
// The caller owns the context: make it current before constructing, drawing and destroying.

#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

#include "engine/draw_mesh.h"
#include "engine/image.h"
#include "engine/scene_snapshot.h"

namespace engine {

class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// === Camera and views

// Named views of the anatomy. The CT's axes are taken as x to the patient's left, y to the back,
// z up (the DICOM patient frame, LPS): "front" looks at the face along +y.
enum class ViewPreset { Front, Back, Left, Right, Top, Bottom, Iso };
std::optional<ViewPreset> viewPresetFromName(const std::string& name);  // "front", "left", ...
std::string viewPresetName(ViewPreset view);
std::vector<std::string> viewPresetNames();

// An orbit camera: looks at target from distance mm, turned by yaw about z and pitch above the
// horizontal. Perspective with a vertical field of view of fovYDeg.
struct Camera {
  Vec3 target{0.0};
  double distance = 500.0;  // mm
  double yawDeg = 0.0;      // 0: looking along +y (the front view)
  double pitchDeg = 0.0;    // +90: looking straight down
  double fovYDeg = 30.0;

  Vec3 eye() const;
  Vec3 forward() const;  // unit, from eye to target
  Vec3 up() const;       // unit, perpendicular to forward
  glm::dmat4 view() const;
  glm::dmat4 projection(double aspect) const;  // near and far planes fitted to distance
  bool operator==(const Camera&) const = default;

  // The whole box in view from the named direction, with a margin.
  static Camera framing(const Aabb& box, ViewPreset view);
  void orbit(double dYawDeg, double dPitchDeg);       // pitch kept within +-89.9 degrees
  void pan(double dxFraction, double dyFraction);     // in fractions of the view height
  void zoom(double factor);                           // distance /= factor
  // The world ray through pixel (x, y) of a width x height view (y down): origin and unit direction.
  std::pair<Vec3, Vec3> ray(double x, double y, int width, int height) const;
};

// === Overlay: tools and feedback drawn over the scene (not part of the plan)

struct PlaneOverlay {
  Vec3 point{0.0}, normal{0.0, 0.0, 1.0};
  double halfSize = 80.0;                         // mm, half the side of the square shown
  glm::vec4 colour{0.25f, 0.6f, 1.0f, 0.35f};     // RGBA, alpha for the transparent surface
};
struct BladeOverlay {
  Vec3 tip{0.0}, direction{0.0, 0.0, -1.0};  // the blade extends from tip against direction
  double length = 40.0;                      // mm
};
struct ContactOverlay {
  Vec3 point{0.0};
  Vec3 force{0.0};  // N, drawn as an arrow of newtonsToMm mm per N
};
struct Overlay {
  std::vector<PlaneOverlay> planes;  // cutting planes: the tool's, or those a plan will cut with
  std::optional<BladeOverlay> blade;
  std::vector<Vec3> tracedContour;  // the blade tip's path, mm
  std::vector<ContactOverlay> contacts;
  double newtonsToMm = 5.0;
  bool axes = true;
  bool scaleBar = true;
  bool annotations = true;  // the scene's annotations (planned contours)
  int hudInsetBottom = 0;   // pixels kept free at the bottom (a status bar over the view)
};

// How the fragments' meshes reach the view.
enum class MeshDetail {
  Full,         // every fragment from its full mesh, uploaded before draw() returns: images, screenshots,
                // the render verb, the golden tests
  Interactive,  // the window: meshes are made in the background (draw_mesh.h) and never waited for. A large
                // fragment shows its proxy first, then its full mesh; while a new fragment has neither yet
                // (just after a cut or a load) the last scene that could be drawn is drawn instead
};

struct RenderSettings {
  FragmentId selected = 0;                      // highlighted; 0 for none
  glm::vec3 background{0.11f, 0.12f, 0.14f};
  MeshDetail detail = MeshDetail::Full;
  bool proxies = false;  // Interactive only: large fragments from their proxies (interaction_detail.h decides)
};

// What the last draw() drew.
struct DrawReport {
  size_t fragments = 0;       // fragments drawn
  size_t proxyFragments = 0;  // of those, drawn from their proxy
  size_t triangles = 0;       // triangles sent, a proxy counted by its own
  bool heldPrevious = false;  // the last drawable scene was drawn: a new fragment's meshes were not ready
  size_t missing = 0;         // visible fragments of the scene drawn with nothing uploaded yet
  // Every visible fragment drawn from its full mesh: the frame's time is the full meshes' time.
  bool fullDetail() const { return proxyFragments == 0 && !heldPrevious && missing == 0; }
};

// === Renderer

class Renderer {
 public:
  using ProcLoader = void* (*)(const char* name);
  // Loads the GL functions through getProc and compiles the shaders of shaderDir (default: the
  // assets' shaders). Throws RenderError with the compiler's log when a shader does not build.
  // proxy: which fragments get an interaction proxy, and how coarse (MeshDetail::Interactive only).
  explicit Renderer(ProcLoader getProc, const std::string& shaderDir = defaultShaderDir(), ProxyParams proxy = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Draws into the current framebuffer's width x height pixels. Fragment meshes are uploaded once
  // per FragmentGeometry and dropped when a draw does not use them.
  void draw(const SceneSnapshot& scene, const Camera& camera, const Overlay& overlay, int width, int height,
            const RenderSettings& settings = {});
  const DrawReport& lastDraw() const;
  // Geometries whose meshes are still being made in the background or wait for the next draw to be
  // uploaded (MeshDetail::Interactive); 0 when everything drawn is uploaded.
  size_t preparing() const;
  // The current framebuffer's pixels, top row first.
  Image readPixels(int width, int height);
  size_t uploadedMeshes() const;
  std::string glVersion() const;

  static std::string defaultShaderDir();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace engine
