#include "workbench.h"

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_stdlib.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "device_panel.h"
#include "engine/default_data.h"
#include "engine/image.h"
#include "engine/interaction_detail.h"
#include "engine/mesh_topology.h"
#include "engine/renderer.h"
#include "engine/volume_io.h"
#include "haptic/collision.h"
#include "haptic/device_registry.h"
#include "haptic/model_cache.h"
#include "haptic/mouse_device.h"
#include "haptic/servo_controller.h"
#include "haptic/servo_loop.h"
#include "panel_plan.h"
#include "session_worker.h"
#include "window.h"

namespace app {

namespace {

namespace fs = std::filesystem;
using engine::Vec3;
using nlohmann::json;

json toJson(const Vec3& v) { return json::array({v.x, v.y, v.z}); }

enum class Tool { Grab, Plane, Blade };

struct Hit {
  engine::FragmentId id = 0;
  Vec3 point{0.0};
  double t = 0.0;
};

// The nearest visible fragment under the ray (world frame), through each fragment's tree.
std::optional<Hit> pick(const engine::SceneSnapshot& scene, const Vec3& origin, const Vec3& dir) {
  std::optional<Hit> best;
  for (const engine::FragmentState& f : scene.fragments) {
    if (!f.visible || !f.geometry) continue;
    const engine::Pose inv = f.pose.inverse();
    const auto hit = f.geometry->tree().rayCast(inv.apply(origin), inv.applyVector(dir));
    if (hit && (!best || hit->t < best->t)) best = Hit{f.id, origin + dir * hit->t, hit->t};
  }
  return best;
}

const char* kHelp =
    "Mouse\n"
    "  left click on bone     select it (plane tool: put the plane there)\n"
    "  left drag              plane: drag the centre dot to move the plane along its normal,\n"
    "                         the ring to turn it; grab: move the fragment in the view plane\n"
    "                         (Shift: turn it about the grabbed point); blade: trace the cut\n"
    "                         while the button is held, cut on release; on empty space: orbit\n"
    "  right drag             orbit      middle drag / Shift+right drag   pan      wheel   zoom\n"
    "Keys\n"
    "  G P B                  grab, plane, blade tool\n"
    "  Enter                  cut with the plane\n"
    "  Ctrl+Z  Ctrl+Y         undo, redo\n"
    "  Delete  H              delete, hide the selected fragment\n"
    "  1..7                   views: front back left right top bottom iso;  F  frame all\n"
    "  L  M                   place landmarks by clicking the bone; measure the last two placed\n"
    "  Ctrl+S  Ctrl+E         save the plan, export the scene (glTF)\n"
    "  F12                    screenshot      F1  this help      Ctrl+Q  quit\n";

class Workbench {
 public:
  explicit Workbench(const WorkbenchOptions& o)
      : options_(o),
        window_(o.width, o.height, "skullcut workbench", true),
        renderer_(&Window::procAddress),
        worker_(channel_, o.screenshotDir, autosavePath(o), o.status) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;  // the same layout every start (tests drive it by position)
    ImGui::StyleColorsDark();
    // Our key callback first, so ImGui's chains to it: ImGui 1.86 reads keys as held-down state, and a
    // press and release within one frame (fast typing, xdotool) would be lost; ours queues presses.
    glfwSetWindowUserPointer(window_.handle(), this);
    glfwSetKeyCallback(window_.handle(), [](GLFWwindow* w, int key, int, int action, int mods) {
      if (action == GLFW_PRESS || action == GLFW_REPEAT)
        static_cast<Workbench*>(glfwGetWindowUserPointer(w))->keys_.push_back({key, mods});
    });
    ImGui_ImplGlfw_InitForOpenGL(window_.handle(), true);
    ImGui_ImplOpenGL3_Init("#version 330 core");
    glfwSwapInterval(o.frames > 0 ? 0 : 1);
    models_.start(channel_);  // collision models of every fragment, built in the background
    // The servo loop on the chosen device (the mouse proxy by default: the mouse is the haptic device of
    // a laptop): 1 kHz spinning for a device that renders force, sleeping at a lower rate for one that
    // renders none (servo_loop.h, servoParamsFor).
    haptic::Device& device = openServoDevice();
    servo_ = std::make_unique<haptic::ServoController>(device, channel_, models_);
    servoLoop_ = std::make_unique<haptic::ServoLoop>(*servo_, haptic::servoParamsFor(device.info()));
    servoLoop_->start();
    start();
  }

  // The device named by --device, opened; one that is not there leaves the mouse proxy in its place
  // (a surgeon can plan with the mouse; the status line says what happened and how to get the device).
  haptic::Device& openServoDevice() {
    deviceName_ = options_.device;
    if (options_.device != "mouse") {
      haptic::OpenedDevice opened = haptic::openDevice(options_.device);
      if (opened.status == haptic::DeviceStatus::Ok) {
        device_ = std::move(opened.device);
        deviceMessage_ = "haptic device: " + options_.device + " (" + opened.message + ")";
      } else {
        deviceName_ = "mouse";
        deviceMessage_ = "haptic device " + options_.device + " not available (" + opened.message +
                         "): the mouse drives the servo loop; restart with --device " + options_.device +
                         " once it is there";
      }
    } else {
      deviceMessage_ = "haptic device: mouse (the cursor is the device point)";
    }
    std::fprintf(stderr, "skullcut workbench: %s\n", deviceMessage_.c_str());
    // A fallback stays on the status line (in the error colour, short; stderr has the reason) until
    // something else goes wrong.
    if (deviceName_ == options_.device) {
      message_ = deviceMessage_;
    } else {
      localError_ = "haptic device " + options_.device + " not available: the mouse drives the servo loop";
    }
    return device_ ? *device_ : static_cast<haptic::Device&>(mouse_);
  }

  ~Workbench() {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }

  int run() {
    std::vector<double> frameMs, movingMs, restMs;
    while (!glfwWindowShouldClose(window_.handle()) && !quit_) {
      const auto t0 = std::chrono::steady_clock::now();
      glfwPollEvents();
      frame();
      glfwSwapBuffers(window_.handle());
      frameMs.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      const engine::DrawReport& drawn = renderer_.lastDraw();
      detail_.frameDrawn(frameMs.back(), !drawn.fullDetail());
      if (drewMoving_) {
        movingMs.push_back(frameMs.back());
      } else if (drawn.fragments > 0 && drawn.fullDetail()) {  // at rest, every fragment drawn in full
        restMs.push_back(frameMs.back());
      }
      recentMs_.push_back(float(frameMs.back()));
      if (recentMs_.size() > 120) recentMs_.erase(recentMs_.begin());
      if (options_.frames > 0 && int(frameMs.size()) >= options_.frames && worker_.idle()) break;
    }
    if (!frameMs.empty()) {
      std::vector<double> sorted = frameMs;
      std::sort(sorted.begin(), sorted.end());
      std::fprintf(stderr, "skullcut workbench: %zu frames, median %.1f ms, p90 %.1f ms\n", sorted.size(),
                   sorted[sorted.size() / 2], sorted[sorted.size() * 9 / 10]);
      std::fprintf(stderr, "skullcut workbench: median %.1f ms moving (%zu frames), %.1f ms at rest (%zu)\n",
                   medianOf(movingMs), movingMs.size(), medianOf(restMs), restMs.size());
    }
    const haptic::ServoStats::Summary servo = servoLoop_->stats().summary();
    std::fprintf(stderr,
                 "skullcut workbench: servo on %s: %llu cycles, status %s, p99 period error %.0f us, %llu overruns%s\n",
                 deviceName_.c_str(), (unsigned long long)servo.cycles, haptic::toString(servo_->output().status),
                 servo.periodErrorP99Us, (unsigned long long)servo.overruns, servo.realtime ? ", SCHED_FIFO" : "");
    return 0;
  }

 private:
  static double medianOf(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
  }

  static std::string autosavePath(const WorkbenchOptions& o) {
    if (!o.autosave.empty()) return o.autosave;
    if (fs::exists(o.input) && fs::path(o.input).extension() != ".json") return o.input + ".autosave.json";
    if (fs::path(o.input).extension() == ".json") return o.input + ".autosave.json";
    return engine::cacheDir() + "/" + o.input + ".autosave.json";
  }

  void start() {
    const std::string saved = autosavePath(options_);
    if (fs::exists(saved) && options_.restore != WorkbenchOptions::Restore::No) {
      if (options_.restore == WorkbenchOptions::Restore::Yes) {
        restore(saved);
      } else {
        askRestore_ = true;
      }
      return;
    }
    openInput();
  }

  void openInput() {
    const std::string input = fs::exists(options_.input) ? fs::absolute(options_.input).string() : options_.input;
    if (fs::path(input).extension() == ".json") {
      std::ifstream in(input);
      try {
        worker_.replay(json::parse(in));
      } catch (const std::exception& e) {
        localError_ = input + ": " + e.what();
      }
      return;
    }
    json step = {{"op", "load"}, {"input", input}};
    if (options_.iso != 0.0) step["iso"] = options_.iso;
    if (fs::exists(input) && engine::isVolumePath(input) && options_.iso == 0.0) step["iso"] = nullptr;
    if (options_.isoAuto) step["iso"] = "auto";
    if (!options_.series.empty()) step["series"] = options_.series;
    if (step.contains("iso") && step["iso"].is_null()) {
      localError_ = "a CT volume needs --iso (the bone's value); opening the default skull instead";
      step = {{"op", "load"}, {"input", "skull"}};
    }
    worker_.post(step);
  }

  void restore(const std::string& path) {
    std::ifstream in(path);
    try {
      worker_.replay(json::parse(in));
      message_ = "restored the session from " + path;
    } catch (const std::exception& e) {
      localError_ = "could not restore " + path + ": " + e.what();
      openInput();
    }
  }

  // === One frame

  // The mouse proxy follows the cursor: on the bone under it, or with the grabbed point while dragging.
  void feedMouseDevice() {
    if (grabbing_) {
      const engine::Pose device = grab_.current * grab_.start.inverse() * engine::Pose::translationBy(grab_.hit);
      mouse_.setPose(device);
      mouse_.setButtons(1);
      return;
    }
    mouse_.setButtons(0);
    if (ImGui::GetIO().WantCaptureMouse) return;
    const auto [o, dir] = mouseRay();
    if (const auto hit = pick(*snapshot_, o, dir)) mouse_.setPose(engine::Pose::translationBy(hit->point - dir * 0.5));
  }

  void frame() {
    snapshot_ = channel_.acquire();
    status_ = worker_.status();
    if (status_.lastMessage != lastWorkerMessage_) {  // a newer message of the worker replaces ours
      lastWorkerMessage_ = status_.lastMessage;
      message_.clear();
    }
    // Scripts wait on the status file for the collision models, instead of sleeping a guessed time.
    if (snapshot_->version != collisionReadyNoted_ && models_.ready(*snapshot_)) {
      worker_.noteCollisionModelsReady(snapshot_->version);
      collisionReadyNoted_ = snapshot_->version;
    }
    if (!framed_ && !snapshot_->fragments.empty()) {
      camera_ = engine::Camera::framing(snapshot_->worldBounds(), engine::ViewPreset::Iso);
      planePoint_ = snapshot_->worldBounds().center();
      framed_ = true;
    }
    window_.framebufferSize(fbWidth_, fbHeight_);
    glfwGetWindowSize(window_.handle(), &winWidth_, &winHeight_);

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    handleKeys();
    handleViewportMouse();
    feedMouseDevice();
    drawPanels();
    drawGizmo();
    ImGui::Render();

    renderer_.draw(sceneToDraw(), camera_, overlay(), fbWidth_, fbHeight_, renderSettings());
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (screenshotWanted_) {
      screenshotWanted_ = false;
      const std::string path = options_.screenshotDir + "/screenshot-" + std::to_string(++screenshots_) + ".png";
      try {
        engine::writePng(path, renderer_.readPixels(fbWidth_, fbHeight_));
        message_ = "wrote " + path;
      } catch (const std::exception& e) {
        localError_ = e.what();
      }
    }
  }

  // Interactive detail (engine/interaction_detail.h): large fragments from their proxies while the camera
  // or a grabbed fragment or the plane moves, when the full frames are too slow; a screenshot is full.
  engine::RenderSettings renderSettings() {
    const double nowMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
    if (!(camera_ == drawnCamera_) || grabbing_ || planeDrag_ != PlaneDrag::None) detail_.moved(nowMs);
    drawnCamera_ = camera_;
    drewMoving_ = detail_.moving(nowMs);
    engine::RenderSettings s;
    s.selected = grabbing_ ? grab_.id : status_.selected;
    s.detail = screenshotWanted_ ? engine::MeshDetail::Full : engine::MeshDetail::Interactive;
    s.proxies = detail_.proxies(nowMs);
    return s;
  }

  // The published scene, with the grabbed fragment where the mouse has it now.
  engine::SceneSnapshot sceneToDraw() const {
    engine::SceneSnapshot s = *snapshot_;
    if (grabbing_)
      for (engine::FragmentState& f : s.fragments)
        if (f.id == grab_.id) f.pose = grab_.current;
    return s;
  }

  engine::Overlay overlay() const {
    engine::Overlay o;
    o.hudInsetBottom = int(34.0 * fbHeight_ / std::max(winHeight_, 1));
    if (tool_ == Tool::Plane && framed_) {
      engine::PlaneOverlay p;
      p.point = planePoint_;
      p.normal = planeNormal_;
      p.halfSize = 0.45 * glm::length(snapshot_->worldBounds().size());
      o.planes.push_back(p);
    }
    if (contact_) {
      o.contacts.push_back({contact_->point, contact_->force});  // the total, at the grabbed point
      for (const Vec3& p : contact_->points) o.contacts.push_back({p, Vec3(0.0)});  // where it touches
      o.newtonsToMm = 10.0;
    }
    if (tool_ == Tool::Blade) {
      o.tracedContour = trace_;
      if (bladeTip_) o.blade = engine::BladeOverlay{*bladeTip_, bladeDirection_, 30.0};
    }
    return o;
  }

  const engine::FragmentState* fragment(engine::FragmentId id) const { return snapshot_->find(id); }

  std::pair<Vec3, Vec3> mouseRay() const {
    const ImVec2 m = ImGui::GetIO().MousePos;
    return camera_.ray(m.x, m.y, std::max(winWidth_, 1), std::max(winHeight_, 1));
  }

  ImVec2 project(const Vec3& p) const {
    const glm::dvec4 c = camera_.projection(double(winWidth_) / std::max(winHeight_, 1)) * camera_.view() * glm::dvec4(p, 1.0);
    if (c.w <= 0.0) return ImVec2(-1e6f, -1e6f);
    return ImVec2(float((c.x / c.w * 0.5 + 0.5) * winWidth_), float((0.5 - c.y / c.w * 0.5) * winHeight_));
  }

  Vec3 cameraRight() const { return glm::normalize(glm::cross(camera_.forward(), camera_.up())); }

  // === Mouse in the 3D view

  void handleViewportMouse() {
    ImGuiIO& io = ImGui::GetIO();
    if (io.WantCaptureMouse && !dragging_) return;
    const ImVec2 m = io.MousePos, d = io.MouseDelta;
    if (io.MouseWheel != 0.0f) camera_.zoom(std::pow(1.15, io.MouseWheel));
    if (ImGui::IsMouseDown(ImGuiMouseButton_Right) && (d.x != 0 || d.y != 0)) {
      if (io.KeyShift) {
        camera_.pan(d.x / std::max(winHeight_, 1), d.y / std::max(winHeight_, 1));
      } else {
        camera_.orbit(-0.3 * d.x, 0.3 * d.y);
      }
    }
    if (ImGui::IsMouseDown(ImGuiMouseButton_Middle) && (d.x != 0 || d.y != 0))
      camera_.pan(d.x / std::max(winHeight_, 1), d.y / std::max(winHeight_, 1));

    if (ImGui::IsMouseClicked(ImGuiMouseButton_Left)) pressLeft(m);
    if (dragging_ && ImGui::IsMouseDown(ImGuiMouseButton_Left)) dragLeft(m, d);
    if (dragging_ && ImGui::IsMouseReleased(ImGuiMouseButton_Left)) releaseLeft(m);
    if (tool_ == Tool::Blade && !dragging_) {
      const auto [o, dir] = mouseRay();
      const auto hit = pick(*snapshot_, o, dir);
      bladeTip_ = hit ? std::optional<Vec3>(hit->point) : std::nullopt;
      bladeDirection_ = camera_.forward();
    }
  }

  void pressLeft(const ImVec2& m) {
    dragging_ = true;
    pressAt_ = m;
    moved_ = false;
    planeDrag_ = PlaneDrag::None;
    const auto [o, dir] = mouseRay();
    const auto hit = pick(*snapshot_, o, dir);
    if (tool_ == Tool::Plane) {
      const ImVec2 c = project(planePoint_);
      const float r = std::hypot(m.x - c.x, m.y - c.y);
      if (r < 12.0f) {
        planeDrag_ = PlaneDrag::Move;
      } else if (std::abs(r - kRingRadius) < 10.0f) {
        planeDrag_ = PlaneDrag::Turn;
      }
    } else if (tool_ == Tool::Grab && hit) {
      const engine::FragmentState* f = fragment(hit->id);
      grabbing_ = f != nullptr;
      if (grabbing_) {
        grab_ = Grab{hit->id, hit->point, f->pose, f->pose, glm::dot(hit->point - camera_.eye(), camera_.forward())};
        solver_.reset();
      }
    } else if (tool_ == Tool::Blade && hit) {
      blading_ = true;
      bladeFragment_ = hit->id;
      bladeDirection_ = camera_.forward();
      trace_.assign(1, hit->point);
    }
  }

  void dragLeft(const ImVec2& m, const ImVec2& d) {
    if (std::hypot(m.x - pressAt_.x, m.y - pressAt_.y) > 4.0f) moved_ = true;
    if (!moved_ || (d.x == 0 && d.y == 0)) return;
    if (planeDrag_ == PlaneDrag::Move) {
      const ImVec2 c = project(planePoint_), e = project(planePoint_ + planeNormal_ * 10.0);
      const double len = std::hypot(e.x - c.x, e.y - c.y);
      if (len > 1e-3) planePoint_ += planeNormal_ * ((d.x * (e.x - c.x) + d.y * (e.y - c.y)) / len / (len / 10.0));
    } else if (planeDrag_ == PlaneDrag::Turn) {
      const glm::dquat q = glm::angleAxis(0.01 * d.x, camera_.up()) * glm::angleAxis(0.01 * d.y, cameraRight());
      planeNormal_ = glm::normalize(q * planeNormal_);
    } else if (grabbing_) {
      moveGrabbed(m);
    } else if (blading_) {
      const auto [o, dir] = mouseRay();
      const auto hit = pick(*snapshot_, o, dir);
      if (hit && hit->id == bladeFragment_ && glm::length(hit->point - trace_.back()) > 0.5 * tau_) trace_.push_back(hit->point);
      bladeTip_ = hit ? std::optional<Vec3>(hit->point) : std::nullopt;
    } else {
      camera_.orbit(-0.3 * d.x, 0.3 * d.y);
    }
  }

  // The grabbed fragment follows the mouse; the collision forces against the other fragments (haptic/,
  // point penetration with torque about the grabbed point) are computed for the pose it would take.
  void moveGrabbed(const ImVec2& m) {
    const ImVec2 total(m.x - pressAt_.x, m.y - pressAt_.y);
    if (ImGui::GetIO().KeyShift) {
      const glm::dquat q = glm::angleAxis(0.01 * total.x, camera_.up()) * glm::angleAxis(0.01 * total.y, cameraRight());
      grab_.current = engine::Pose{q, grab_.hit - q * grab_.hit} * grab_.start;
    } else {
      const double mmPerPixel = 2.0 * grab_.depth * std::tan(glm::radians(0.5 * camera_.fovYDeg)) / std::max(winHeight_, 1);
      grab_.current = engine::Pose::translationBy((cameraRight() * double(total.x) - camera_.up() * double(total.y)) * mmPerPixel) * grab_.start;
    }
    collide();
  }

  void collide() {
    contact_.reset();
    const auto table = models_.table();
    const engine::FragmentState* moving = fragment(grab_.id);
    if (!table || !moving) return;
    const haptic::CollisionModel* model = table->find(moving->geometry.get());
    if (!model) return;  // still being built
    std::vector<haptic::PosedModel> obstacles;
    for (const engine::FragmentState& f : snapshot_->fragments)
      if (f.id != grab_.id && f.visible)
        if (const haptic::CollisionModel* m = table->find(f.geometry.get()))
          obstacles.push_back({m, f.geometry.get(), f.pose, f.id});
    const Vec3 at = grab_.current.apply(grab_.start.inverse().apply(grab_.hit));
    const haptic::CollisionResult r = solver_.step(*model, grab_.current, obstacles.data(), obstacles.size(), at);
    contact_ = Contact{at, r.force, r.torque, r.penetrating, r.maxDepth, {}};
    for (uint32_t i = 0; i < r.nContacts; ++i) contact_->points.push_back(r.contacts[i].point);
  }

  void releaseLeft(const ImVec2&) {
    dragging_ = false;
    if (!moved_) {
      // A click: select what is under the cursor; the plane tool also puts the plane there.
      const auto [o, dir] = mouseRay();
      const auto hit = pick(*snapshot_, o, dir);
      if (hit) planPanel_.click(*snapshot_, hit->id, hit->point, worker_);
      worker_.select(hit ? hit->id : 0);
      if (hit && tool_ == Tool::Plane) planePoint_ = hit->point;
      grabbing_ = blading_ = false;
      if (tool_ == Tool::Blade) trace_.clear();
      return;
    }
    if (grabbing_) {
      grabbing_ = false;
      contact_.reset();
      postMove();
    }
    if (blading_) {
      blading_ = false;
      postContourCut();
    }
    planeDrag_ = PlaneDrag::None;
  }

  void postMove() {
    const engine::FragmentState* f = fragment(grab_.id);
    if (!f) return;
    // The motion as a rotation about the grabbed point, then a translation: one move step.
    const engine::Pose delta = grab_.current * grab_.start.inverse();
    json step = {{"op", "move"}, {"fragment", f->name}};
    glm::dquat q = glm::normalize(delta.rotation);
    if (q.w < 0.0) q = -q;
    const double angle = 2.0 * std::acos(std::clamp(q.w, -1.0, 1.0));
    Vec3 translate = delta.translation;
    if (angle > 1e-9) {
      const Vec3 axis = glm::normalize(Vec3(q.x, q.y, q.z));
      step["rotate"] = {{"axis", toJson(axis)}, {"angle_deg", glm::degrees(angle)}, {"centre", toJson(grab_.hit)}};
      const engine::Pose turn = engine::Pose::rotationAbout(grab_.hit, axis, glm::degrees(angle));
      translate = delta.translation - turn.translation;
    }
    step["translate"] = toJson(translate);
    worker_.post(step);
  }

  void postContourCut() {
    const engine::FragmentState* f = fragment(bladeFragment_);
    if (!f || trace_.size() < 3) {
      trace_.clear();
      return;
    }
    json polyline = json::array();
    for (const Vec3& p : trace_) polyline.push_back(toJson(p));
    worker_.post({{"op", "cut-contour"}, {"fragment", f->name}, {"polyline", polyline}, {"tau", tau_},
                  {"solid", solid_}, {"direction", toJson(bladeDirection_)}});
    trace_.clear();
  }

  void postPlaneCut() {
    engine::FragmentId target = status_.selected;
    if (!fragment(target)) {
      // No selection: the largest visible fragment the plane passes through.
      double best = -1.0;
      for (const engine::FragmentState& f : snapshot_->fragments) {
        if (!f.visible) continue;
        engine::SceneSnapshot one;
        one.fragments.push_back(f);
        const engine::Aabb b = one.worldBounds();
        double lo = 1e300, hi = -1e300;
        for (int c = 0; c < 8; ++c) {
          const Vec3 p(c & 1 ? b.hi.x : b.lo.x, c & 2 ? b.hi.y : b.lo.y, c & 4 ? b.hi.z : b.lo.z);
          const double s = glm::dot(p - planePoint_, planeNormal_);
          lo = std::min(lo, s), hi = std::max(hi, s);
        }
        if (lo < 0.0 && hi > 0.0 && f.geometry->volume() > best) best = f.geometry->volume(), target = f.id;
      }
    }
    const engine::FragmentState* f = fragment(target);
    if (!f) {
      localError_ = "the plane meets no visible fragment";
      return;
    }
    worker_.post({{"op", "cut-plane"}, {"fragment", f->name}, {"point", toJson(planePoint_)},
                  {"normal", toJson(planeNormal_)}, {"rho", rho_}, {"grouping", bySide_ ? "by-side" : "separate"}});
  }

  // === Keys

  void handleKeys() {
    // Keys wait while a left click in the view is still undecided (pressed this frame, or pressed and
    // not moved, its release not handled yet): in a slow frame a click and the key after it (place
    // the plane, then Return to cut) arrive together, and the key must not act before the click.
    // Once the press moves it is a drag, and keys act at once (a screenshot while pressing).
    const bool clickPending = (dragging_ && !moved_) || ImGui::IsMouseClicked(ImGuiMouseButton_Left);
    if (!restoreOpen_ && !askRestore_ && clickPending) return;
    const std::vector<KeyPress> keys = std::move(keys_);
    keys_.clear();
    if (restoreOpen_ || askRestore_) {  // the restore question comes first
      for (const KeyPress& k : keys) {
        if (k.key == GLFW_KEY_ENTER || k.key == GLFW_KEY_KP_ENTER) restoreAnswer_ = 1;
        if (k.key == GLFW_KEY_ESCAPE) restoreAnswer_ = 2;
      }
      return;
    }
    if (ImGui::GetIO().WantCaptureKeyboard) return;
    for (const KeyPress& k : keys) handleKey(k.key, (k.mods & GLFW_MOD_CONTROL) != 0);
  }

  void handleKey(int key, bool ctrl) {
    auto pressed = [&](int k) { return key == k; };
    if (ctrl) {
      if (pressed(GLFW_KEY_Z)) worker_.undo();
      if (pressed(GLFW_KEY_Y)) worker_.redo();
      if (pressed(GLFW_KEY_S)) worker_.savePlan(planPath_);
      if (pressed(GLFW_KEY_E)) worker_.exportScene(exportPath_);
      if (pressed(GLFW_KEY_Q)) quit_ = true;
      return;
    }
    if (pressed(GLFW_KEY_G)) tool_ = Tool::Grab;
    if (pressed(GLFW_KEY_P)) tool_ = Tool::Plane;
    if (pressed(GLFW_KEY_B)) tool_ = Tool::Blade;
    if (pressed(GLFW_KEY_ENTER) || pressed(GLFW_KEY_KP_ENTER)) postPlaneCut();
    if (pressed(GLFW_KEY_L)) planPanel_.togglePlacing();
    if (pressed(GLFW_KEY_M)) planPanel_.measureLastTwo(worker_);
    if (pressed(GLFW_KEY_F1)) showHelp_ = !showHelp_;
    if (pressed(GLFW_KEY_F12)) screenshotWanted_ = true;
    if (pressed(GLFW_KEY_F)) camera_ = engine::Camera::framing(snapshot_->worldBounds(), engine::ViewPreset::Iso);
    const engine::ViewPreset views[] = {engine::ViewPreset::Front, engine::ViewPreset::Back, engine::ViewPreset::Left,
                                        engine::ViewPreset::Right, engine::ViewPreset::Top, engine::ViewPreset::Bottom,
                                        engine::ViewPreset::Iso};
    for (int i = 0; i < 7; ++i)
      if (pressed(GLFW_KEY_1 + i)) camera_ = engine::Camera::framing(snapshot_->worldBounds(), views[i]);
    if (const engine::FragmentState* f = fragment(status_.selected)) {
      if (pressed(GLFW_KEY_DELETE)) worker_.post({{"op", "delete"}, {"fragment", f->name}});
      if (pressed(GLFW_KEY_H)) worker_.post({{"op", f->visible ? "hide" : "show"}, {"fragment", f->name}});
    }
  }

  // === Panels

  void drawPanels() {
    if (askRestore_) {
      ImGui::OpenPopup("Restore the last session?");
      askRestore_ = false;
      restoreOpen_ = true;
    }
    if (ImGui::BeginPopupModal("Restore the last session?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
      ImGui::Text("An autosaved plan was found:\n%s", autosavePath(options_).c_str());
      if (ImGui::Button("Restore (Enter)") || restoreAnswer_ == 1) {
        restore(autosavePath(options_));
        ImGui::CloseCurrentPopup();
        restoreOpen_ = false;
      }
      ImGui::SameLine();
      if (ImGui::Button("Start fresh (Esc)") || restoreAnswer_ == 2) {
        openInput();
        ImGui::CloseCurrentPopup();
        restoreOpen_ = false;
      }
      restoreAnswer_ = 0;
      ImGui::EndPopup();
    }
    // Nothing else while the question is open (ImGui 1.86 asserts on windows appearing under a modal).
    if (restoreOpen_) return;

    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(300, 0), ImGuiCond_Always);
    ImGui::Begin("Tools", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize);
    int tool = int(tool_);
    ImGui::RadioButton("Grab (G)", &tool, int(Tool::Grab));
    ImGui::SameLine();
    ImGui::RadioButton("Plane (P)", &tool, int(Tool::Plane));
    ImGui::SameLine();
    ImGui::RadioButton("Blade (B)", &tool, int(Tool::Blade));
    tool_ = Tool(tool);
    ImGui::Separator();
    if (tool_ == Tool::Plane) {
      ImGui::InputDouble("rho [mm]", &rho_, 0.01, 0.1, "%.3f");
      rho_ = std::clamp(rho_, 1e-4, 10.0);
      ImGui::Checkbox("group pieces by side", &bySide_);
      double n[3] = {planeNormal_.x, planeNormal_.y, planeNormal_.z};
      if (ImGui::InputScalarN("normal", ImGuiDataType_Double, n, 3, nullptr, nullptr, "%.3f") && glm::length(Vec3(n[0], n[1], n[2])) > 1e-9)
        planeNormal_ = glm::normalize(Vec3(n[0], n[1], n[2]));
      double p[3] = {planePoint_.x, planePoint_.y, planePoint_.z};
      if (ImGui::InputScalarN("point [mm]", ImGuiDataType_Double, p, 3, nullptr, nullptr, "%.1f")) planePoint_ = Vec3(p[0], p[1], p[2]);
      if (ImGui::Button("Cut (Enter)")) postPlaneCut();
      ImGui::SameLine();
      if (ImGui::Button("Face the camera")) planeNormal_ = -camera_.forward();
    } else if (tool_ == Tool::Blade) {
      ImGui::InputDouble("tau [mm]", &tau_, 0.05, 0.5, "%.2f");
      tau_ = std::clamp(tau_, 0.01, 10.0);
      ImGui::Checkbox("solid (through the bone)", &solid_);
      ImGui::Text("blade direction: the view direction");
      ImGui::Text("traced points: %zu", trace_.size());
    } else {
      ImGui::TextWrapped("Drag a fragment to move it in the view plane; Shift+drag turns it about the point grabbed.");
    }
    ImGui::End();

    ImGui::SetNextWindowPos(ImVec2(8, 200), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(300, 260), ImGuiCond_Always);
    ImGui::Begin("Scene", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize);
    for (const engine::FragmentState& f : snapshot_->fragments) {
      ImGui::PushID(int(f.id));
      bool visible = f.visible;
      if (ImGui::Checkbox("##visible", &visible)) worker_.post({{"op", visible ? "show" : "hide"}, {"fragment", f.name}});
      ImGui::SameLine();
      // The colour being edited lives here until the edit ends; then it becomes one step.
      auto editing = editingColour_.find(f.id);
      glm::vec3& colour = editing != editingColour_.end() ? editing->second : (editingColour_[f.id] = f.colour);
      ImGui::ColorEdit3("##colour", &colour.x, ImGuiColorEditFlags_NoInputs);
      if (ImGui::IsItemDeactivatedAfterEdit()) {
        worker_.post({{"op", "colour"}, {"fragment", f.name}, {"rgb", {colour.x, colour.y, colour.z}}});
      } else if (!ImGui::IsItemActive() && !ImGui::IsPopupOpen("##colourpicker", ImGuiPopupFlags_AnyPopupId)) {
        colour = f.colour;
      }
      ImGui::SameLine();
      if (ImGui::Selectable(f.name.c_str(), f.id == status_.selected, 0, ImVec2(140, 0))) worker_.select(f.id);
      ImGui::SameLine();
      if (ImGui::SmallButton("x")) worker_.post({{"op", "delete"}, {"fragment", f.name}});
      ImGui::PopID();
    }
    if (const engine::FragmentState* f = fragment(status_.selected)) {
      ImGui::Separator();
      ImGui::Text("%s: %zu triangles, %.0f mm^3", f->name.c_str(), f->geometry->mesh().nTriangles(), f->geometry->volume());
      // A fragment that is not a closed solid cannot be cut as one: offer the repair.
      auto solid = isSolid_.find(f->geometry.get());
      if (solid == isSolid_.end()) {
        const engine::MeshAdjacency a(f->geometry->mesh());
        solid = isSolid_.emplace(f->geometry.get(), a.isClosed() && a.isManifold() && a.isConsistentlyOriented()).first;
      }
      if (!solid->second) {
        ImGui::TextColored(ImVec4(1.0f, 0.7f, 0.3f, 1.0f), "not a closed solid: plane cuts leave it open");
        if (ImGui::Button("Repair (closed, manifold)")) worker_.post({{"op", "repair"}, {"fragment", f->name}});
      }
      ImGui::InputText("rename", &rename_);
      if (ImGui::IsItemDeactivatedAfterEdit() && !rename_.empty()) {
        worker_.post({{"op", "rename"}, {"fragment", f->name}, {"to", rename_}});
        rename_.clear();
      }
    }
    ImGui::End();

    planPanel_.draw(*snapshot_, status_.selected, worker_, 8.0f, 468.0f, 300.0f, std::max(120.0f, float(winHeight_) - 506.0f));

    const float right = float(winWidth_) - 318.0f;
    ImGui::SetNextWindowPos(ImVec2(right, 8), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(310, 250), ImGuiCond_Always);
    ImGui::Begin("Last cut", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize);
    if (status_.lastCut.is_object() && status_.lastCut.contains("cut")) {
      const auto& c = status_.lastCut["cut"];
      auto num = [&](const char* key) { return c.contains(key) && c[key].is_number() ? c[key].get<double>() : 0.0; };
      ImGui::Text("rho %.3f mm", num("rho"));
      ImGui::Text("max border distance %.2e mm", num("max_border_distance"));
      ImGui::Text("shortest new edge %.3f mm", num("shortest_new_edge"));
      ImGui::Text("smallest new angle %.2f deg", num("smallest_new_angle_deg"));
      ImGui::Text("volume error %.1e (relative)", num("volume_relative_error"));
      if (c.contains("timings_ms") && c["timings_ms"].contains("cut")) ImGui::Text("cut %.1f ms", c["timings_ms"]["cut"].get<double>());
      for (const auto& f : status_.lastCut["fragments"])
        ImGui::BulletText("%s: %s, %.0f mm^3", f["name"].get<std::string>().c_str(), f["closed"].get<bool>() ? "closed" : "OPEN",
                          f["volume"].get<double>());
    } else {
      ImGui::TextDisabled("no cut yet");
    }
    ImGui::End();

    ImGui::SetNextWindowPos(ImVec2(right, 266), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(310, 168), ImGuiCond_Always);
    ImGui::Begin("Forces", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize);
    forceHistory_.push_back(contact_ ? float(glm::length(contact_->force)) : 0.0f);
    torqueHistory_.push_back(contact_ ? float(glm::length(contact_->torque)) : 0.0f);
    if (forceHistory_.size() > 240) forceHistory_.erase(forceHistory_.begin());
    if (torqueHistory_.size() > 240) torqueHistory_.erase(torqueHistory_.begin());
    ImGui::PlotLines("|F| [N]", forceHistory_.data(), int(forceHistory_.size()), 0, nullptr, 0.0f, 5.0f, ImVec2(0, 26));
    ImGui::PlotLines("|T| [N mm]", torqueHistory_.data(), int(torqueHistory_.size()), 0, nullptr, 0.0f, 200.0f, ImVec2(0, 26));
    if (contact_) {
      ImGui::Text("%u points in bone, %.2f mm deep", contact_->penetrating, contact_->depth);
    } else {
      ImGui::TextDisabled("collision forces show while a fragment moves");
    }
    const haptic::ServoOutput servo = servo_->output();
    const haptic::ServoStats::Summary stats = servoLoop_->stats().summary();
    const DevicePanelLines device = devicePanelLines(deviceName_, servo_->device().info());
    ImGui::Text("servo on %s, %s: |F| %.2f N", device.name.c_str(), haptic::toString(servo.status),
                glm::length(servo.force));
    ImGui::TextDisabled("%s", device.limits.c_str());
    // The servo's mode: spinning to its 1 kHz deadlines for a force device, sleeping for one without force.
    const haptic::ServoLoopParams& loop = servoLoop_->params();
    const bool sleeping = loop.wait == haptic::ServoLoopParams::Wait::Sleep;
    ImGui::Text("%s %.0f Hz: p99 error %.0f us, %llu overruns", sleeping ? "sleep" : "spin", loop.rateHz,
                stats.periodErrorP99Us, (unsigned long long)stats.overruns);
    ImGui::End();

    ImGui::SetNextWindowPos(ImVec2(right, 434), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(310, 230), ImGuiCond_Always);
    ImGui::Begin("History and files", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize);
    ImGui::BeginDisabled(status_.undoLabels.empty());
    if (ImGui::Button("Undo (Ctrl+Z)")) worker_.undo();
    ImGui::EndDisabled();
    ImGui::SameLine();
    ImGui::BeginDisabled(status_.redoLabels.empty());
    if (ImGui::Button("Redo (Ctrl+Y)")) worker_.redo();
    ImGui::EndDisabled();
    for (size_t i = status_.undoLabels.size() > 4 ? status_.undoLabels.size() - 4 : 0; i < status_.undoLabels.size(); ++i)
      ImGui::BulletText("%s", status_.undoLabels[i].c_str());
    ImGui::Separator();
    ImGui::InputText("plan", &planPath_);
    if (ImGui::Button("Save plan")) worker_.savePlan(planPath_);
    ImGui::SameLine();
    if (ImGui::Button("Open plan")) {
      std::ifstream in(planPath_);
      try {
        worker_.replay(json::parse(in));
      } catch (const std::exception& e) {
        localError_ = planPath_ + ": " + e.what();
      }
    }
    ImGui::InputText("export", &exportPath_);
    if (ImGui::Button("Export glTF")) worker_.exportScene(exportPath_);
    ImGui::SameLine();
    if (ImGui::Button("STL of selected"))
      if (const engine::FragmentState* f = fragment(status_.selected))
        worker_.post({{"op", "export"}, {"file", f->name + ".stl"}, {"fragment", f->name}});
    ImGui::SameLine();
    if (ImGui::Button("Screenshot")) screenshotWanted_ = true;
    ImGui::End();

    if (showHelp_) {
      ImGui::SetNextWindowPos(ImVec2(320, 8), ImGuiCond_FirstUseEver);
      ImGui::Begin("Help (F1)", &showHelp_, ImGuiWindowFlags_AlwaysAutoResize);
      ImGui::TextUnformatted(kHelp);
      ImGui::End();
    }

    // Status line: what runs, the last error or message, frame time.
    ImGui::SetNextWindowPos(ImVec2(0, float(winHeight_) - 30.0f), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(float(winWidth_), 30.0f), ImGuiCond_Always);
    ImGui::Begin("##status", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings);
    std::vector<float> sorted = recentMs_;
    std::sort(sorted.begin(), sorted.end());
    const float median = sorted.empty() ? 0.0f : sorted[sorted.size() / 2];
    if (status_.busy) {
      ImGui::Text("working: %s ...", status_.working.empty() ? "queued" : status_.working.c_str());
    } else if (!status_.lastError.empty() || !localError_.empty()) {
      ImGui::TextColored(ImVec4(1.0f, 0.45f, 0.35f, 1.0f), "%s", (!localError_.empty() ? localError_ : status_.lastError).c_str());
    } else {
      ImGui::Text("%s", (!message_.empty() ? message_ : status_.lastMessage).c_str());
    }
    ImGui::SameLine(float(winWidth_) - 330.0f);
    ImGui::Text("%zu fragments  %zu steps  %.1f ms/frame  F1 help", snapshot_->fragments.size(), status_.steps, median);
    ImGui::End();
    if (!status_.lastError.empty() && status_.lastError != lastShownError_) {
      lastShownError_ = status_.lastError;
      localError_.clear();
    }
  }

  // The plane's handles in screen space: the centre dot moves it, the ring turns it.
  void drawGizmo() {
    if (tool_ != Tool::Plane || !framed_) return;
    ImDrawList* dl = ImGui::GetBackgroundDrawList();
    const ImVec2 c = project(planePoint_);
    const ImU32 colour = IM_COL32(90, 170, 255, 230);
    dl->AddCircle(c, kRingRadius, colour, 64, planeDrag_ == PlaneDrag::Turn ? 4.0f : 2.5f);
    dl->AddCircleFilled(c, planeDrag_ == PlaneDrag::Move ? 8.0f : 6.0f, colour);
    const ImVec2 e = project(planePoint_ + planeNormal_ * 20.0);
    dl->AddLine(c, e, colour, 2.0f);
  }

  static constexpr float kRingRadius = 60.0f;

  WorkbenchOptions options_;
  Window window_;
  engine::Renderer renderer_;
  engine::SnapshotChannel channel_;
  SessionWorker worker_;
  std::shared_ptr<const engine::SceneSnapshot> snapshot_;
  SessionWorker::Status status_;
  engine::Camera camera_, drawnCamera_;
  engine::InteractionDetail detail_;
  bool drewMoving_ = false;
  bool framed_ = false, quit_ = false;
  int fbWidth_ = 0, fbHeight_ = 0, winWidth_ = 0, winHeight_ = 0;

  Tool tool_ = Tool::Plane;
  double rho_ = 0.05, tau_ = 0.5;
  bool bySide_ = false, solid_ = false;
  Vec3 planePoint_{0.0}, planeNormal_{0.0, 0.0, 1.0};
  enum class PlaneDrag { None, Move, Turn } planeDrag_ = PlaneDrag::None;

  bool dragging_ = false, moved_ = false;
  ImVec2 pressAt_;
  struct Grab {
    engine::FragmentId id = 0;
    Vec3 hit{0.0};
    engine::Pose start, current;
    double depth = 0.0;
  } grab_;
  bool grabbing_ = false;
  bool blading_ = false;
  engine::FragmentId bladeFragment_ = 0;
  std::vector<Vec3> trace_;
  std::optional<Vec3> bladeTip_;
  Vec3 bladeDirection_{0.0, 0.0, -1.0};

  bool askRestore_ = false, restoreOpen_ = false, showHelp_ = false, screenshotWanted_ = false;
  int screenshots_ = 0;
  std::string planPath_ = "plan.json", exportPath_ = "scene.glb";
  PlanPanel planPanel_;  // landmarks, measurements, moves in the patient's frame (panel_plan.cpp)
  std::string message_, localError_, lastShownError_, lastWorkerMessage_;
  uint64_t collisionReadyNoted_ = 0;  // the last snapshot version whose built collision models were noted
  std::vector<float> forceHistory_, torqueHistory_, recentMs_;
  haptic::ModelCache models_;
  haptic::CollisionSolver solver_;
  struct Contact {
    Vec3 point, force, torque;  // mm, N, N mm
    uint32_t penetrating;
    double depth;                // mm
    std::vector<Vec3> points;    // where the moved fragment is in bone (up to 64 shown)
  };
  std::optional<Contact> contact_;
  std::map<const engine::FragmentGeometry*, bool> isSolid_;  // closed, manifold, oriented; by geometry
  // Declared last, stopped first: the servo thread reads the channel and the models.
  haptic::MouseProxyDevice mouse_;
  std::unique_ptr<haptic::Device> device_;  // the --device one when it is not the mouse and was opened
  std::string deviceName_, deviceMessage_;  // the device the servo runs on; what the start said of it
  std::unique_ptr<haptic::ServoController> servo_;
  std::unique_ptr<haptic::ServoLoop> servoLoop_;
  std::map<engine::FragmentId, glm::vec3> editingColour_;
  struct KeyPress {
    int key, mods;
  };
  std::vector<KeyPress> keys_;
  int restoreAnswer_ = 0;  // 1 restore, 2 start fresh (from the keys)
  std::string rename_;
};

}  // namespace

int runWorkbench(const WorkbenchOptions& options) {
  Workbench workbench(options);
  return workbench.run();
}

}  // namespace app
