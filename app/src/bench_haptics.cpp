// skullcut bench haptics: the collision step of a moved bone piece against the 1M-triangle CT skull at
// 1,000, 2,000 and 5,000 points, and the servo loop's period error while the renderer draws the scene.
// Two placements:
//   fit  (collision_us) the skull cut by a plane (cut::cutByPlane, both sides closed); the calvaria is
//        put back into its place pressed 0.5 mm into the cut and tilted 1.5 degrees: the fitting a
//        surgeon feels, with the points of the cut faces and the rim near or inside the remainder
//   bed  (collision_us_bed) the worst case: a 30 mm patch of the vault against the uncut skull it was
//        taken from, 0.5 mm and 1.5 degrees off, so every point is near the surface

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "bench.h"
#include "cli.h"
#include "cut/plane_cut.h"
#include "engine/default_data.h"
#include "engine/isosurface.h"
#include "engine/mesh_topology.h"
#include "engine/offscreen_context.h"
#include "engine/renderer.h"
#include "haptic/collision.h"
#include "haptic/device_registry.h"
#include "haptic/force_limiter.h"
#include "haptic/mouse_device.h"
#include "haptic/servo_loop.h"

namespace app {
namespace {

struct FittingScene {
  std::shared_ptr<const engine::FragmentGeometry> skull, piece;
  std::shared_ptr<const haptic::CollisionModel> skullModel, pieceModel;
  engine::Pose piecePose;
  engine::Vec3 grabPoint{0.0}, tangent{0.0};
  double modelBuildMs = 0.0;
};

engine::Vec3 vaultTop(const engine::FragmentGeometry& skull) {
  const engine::Aabb box = skull.bounds();
  const engine::Vec3 from{box.center().x, box.center().y, box.hi.z + 20.0};
  const auto hit = skull.tree().rayCast(from, {0.0, 0.0, -1.0});
  return from + engine::Vec3(0.0, 0.0, -(hit ? hit->t : 20.0));
}

std::shared_ptr<const haptic::CollisionModel> timedModel(std::shared_ptr<const engine::FragmentGeometry> g,
                                                         double& ms) {
  const auto t0 = std::chrono::steady_clock::now();
  auto model = haptic::CollisionModel::build(std::move(g));
  ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return model;
}

FittingScene makeBed(const std::shared_ptr<const engine::FragmentGeometry>& skull,
                     const std::shared_ptr<const haptic::CollisionModel>& skullModel) {
  FittingScene s;
  s.skull = skull;
  s.skullModel = skullModel;
  const engine::Vec3 top = vaultTop(*skull);
  s.piece = engine::FragmentGeometry::make(engine::trianglesAround(skull->mesh(), top, 30.0));
  s.pieceModel = haptic::CollisionModel::build(s.piece);
  s.piecePose = engine::Pose::rotationAbout(top, {1.0, 0.3, 0.0}, 1.5) * engine::Pose::translationBy({0.0, 0.0, -0.5});
  s.grabPoint = top + engine::Vec3(0.0, 0.0, 5.0);
  s.tangent = glm::normalize(engine::Vec3(0.3, -1.0, 0.0));
  return s;
}

FittingScene makeFit(const engine::TriMesh& skull) {
  FittingScene s;
  const engine::Aabb box = skull.bounds();
  const cut::Plane plane{{box.center().x, box.center().y, box.hi.z - 0.15 * box.size().z}, {0.05, 0.1, 1.0}};
  const cut::PlaneCutResult r = cut::cutByPlane(skull, plane, {1e-4 * glm::length(box.size())});
  s.piece = engine::FragmentGeometry::make(cut::mergePieces(r, cut::Side::Above));
  s.skull = engine::FragmentGeometry::make(cut::mergePieces(r, cut::Side::Below));
  s.skullModel = timedModel(s.skull, s.modelBuildMs);
  s.pieceModel = haptic::CollisionModel::build(s.piece);
  const engine::Vec3 n = glm::normalize(plane.normal);
  s.piecePose = engine::Pose::rotationAbout(plane.point, glm::cross(n, engine::Vec3(1.0, 0.0, 0.0)), 1.5) *
                engine::Pose::translationBy(-0.5 * n);
  s.grabPoint = vaultTop(*s.piece);
  s.tangent = glm::normalize(glm::cross(n, engine::Vec3(0.0, 1.0, 0.0)));
  return s;
}

// The piece's pose at servo step k: the fitting pose plus a slow hand motion (5 mm/s, reversing).
engine::Pose poseAt(const FittingScene& s, int k) {
  return engine::Pose::translationBy(s.tangent * (0.5 * std::sin(0.01 * k))) * s.piecePose;
}

struct StepFigures {
  double medianUs = 0.0, p99Us = 0.0;
  haptic::CollisionResult last;
};

StepFigures timeSteps(const FittingScene& s, size_t points, int steps) {
  haptic::CollisionParams params;
  params.maxPoints = std::max<size_t>(points, params.maxPoints);
  haptic::CollisionSolver solver(params);
  const haptic::PosedModel skull{s.skullModel.get(), s.skull.get(), engine::Pose{}, 1};
  std::vector<double> us;
  StepFigures f;
  for (int k = 0; k < steps + 50; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    f.last = solver.step(*s.pieceModel, poseAt(s, k), &skull, 1, s.grabPoint, points);
    const double t = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    if (k >= 50) us.push_back(t);  // after the warm starts have settled
  }
  std::sort(us.begin(), us.end());
  f.medianUs = us[us.size() / 2];
  f.p99Us = us[us.size() * 99 / 100];
  return f;
}

// A servo client doing the real work of a grab: the adaptive collision step, the piece moving. With a
// device (--device) each period also reads it first and, last, writes the collision force through the
// device's limits (stiffness scale and ForceLimiter, as ServoController does), so that the device's
// calls are timed inside the period.
class CollisionClient final : public haptic::ServoClient {
 public:
  CollisionClient(const FittingScene& s, haptic::Device* device)
      : scene_(s),
        skull_{s.skullModel.get(), s.skull.get(), {}, 1},
        device_(device),
        limiter_(device ? device->info() : haptic::DeviceInfo{}) {}
  haptic::ServoStatus servoTick(double dt, bool overrun) noexcept override {
    const haptic::DeviceStatus read = device_ ? device_->read(state_) : haptic::DeviceStatus::Ok;
    const haptic::CollisionResult r =
        solver_.step(*scene_.pieceModel, poseAt(scene_, k_++), &skull_, 1, scene_.grabPoint);
    points_.store(r.tested, std::memory_order_relaxed);
    if (!device_) return haptic::ServoStatus::Ok;
    const double scale = r.stiffness > 0.0 ? limiter_.stiffness(r.stiffness) / r.stiffness : 1.0;
    const haptic::ForceLimiter::Output out =
        limiter_.apply(r.force * scale, r.torque * scale, dt, overrun || read != haptic::DeviceStatus::Ok);
    const haptic::DeviceStatus written = device_->write(out.force, out.torque);
    const bool ok = read == haptic::DeviceStatus::Ok && written == haptic::DeviceStatus::Ok;
    return ok ? haptic::ServoStatus::Ok : haptic::ServoStatus::DeviceError;
  }
  size_t points() const { return points_.load(std::memory_order_relaxed); }

 private:
  const FittingScene& scene_;
  haptic::PosedModel skull_;
  haptic::CollisionSolver solver_;
  haptic::Device* device_;
  haptic::ForceLimiter limiter_;
  haptic::DeviceState state_;
  int k_ = 0;
  std::atomic<size_t> points_{0};
};

// The device of --device, opened; a refusal gives the mouse proxy, as in the workbench, and says why.
struct BenchDevice {
  std::unique_ptr<haptic::Device> device;  // null: no --device, the collision step alone
  std::string name, refused;
};

BenchDevice openBenchDevice() {
  BenchDevice out;
  out.name = benchHapticDevice();
  if (out.name.empty()) return out;
  haptic::OpenedDevice opened = haptic::openDevice(out.name);
  if (opened.status == haptic::DeviceStatus::Ok) {
    out.device = std::move(opened.device);
  } else {
    out.refused = opened.message;
    out.name = "mouse";
    out.device = std::make_unique<haptic::MouseProxyDevice>();
    progress("bench", "haptics: device " + benchHapticDevice() + " not available (" + opened.message +
                          "): the servo runs on the mouse");
  }
  progress("bench", "haptics: servo device " + haptic::describeLimits(out.device->info()));
  return out;
}

struct Figures {
  nlohmann::ordered_json median = nlohmann::ordered_json::object(), p99 = nlohmann::ordered_json::object();
  nlohmann::ordered_json nearShare = nlohmann::ordered_json::object(), penetrating = nlohmann::ordered_json::object();
};

Figures measure(const FittingScene& s, int steps, const std::string& name) {
  Figures out;
  for (size_t points : {size_t(1000), size_t(2000), size_t(5000)}) {
    const StepFigures f = timeSteps(s, points, steps);
    const std::string key = std::to_string(points);
    out.median[key] = f.medianUs;
    out.p99[key] = f.p99Us;
    out.nearShare[key] = double(f.last.nearSurface) / double(std::max<uint32_t>(1, f.last.tested));
    out.penetrating[key] = double(f.last.penetrating) / double(std::max<uint32_t>(1, f.last.tested));
    progress("bench", "haptics " + name + ": " + key + " points: median " + std::to_string(f.medianUs) + " us, " +
                          std::to_string(f.last.nearSurface) + " near, " + std::to_string(f.last.penetrating) +
                          " penetrating");
  }
  return out;
}

// === The servo loop with the renderer busy

// Steal time per CPU [ms] from /proc/stat: how long the hypervisor ran something else on our vCPUs.
// Index 0 is the sum over all CPUs, 1 + c is CPU c.
std::vector<double> stealMs() {
  std::vector<double> out;
  std::ifstream in("/proc/stat");
  std::string line;
  const double msPerTick = 1000.0 / double(sysconf(_SC_CLK_TCK));
  while (std::getline(in, line) && line.rfind("cpu", 0) == 0) {
    std::istringstream fields(line);
    std::string name;
    unsigned long long v[8] = {};
    fields >> name;
    for (auto& x : v) fields >> x;
    out.push_back(double(v[7]) * msPerTick);  // user nice system idle iowait irq softirq steal
  }
  return out;
}

const char* envOr(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

// The servo settings measured: the recommended ones (those of the workbench) unless the environment
// asks otherwise, for experiments: SKULLCUT_SERVO_WAIT=spin|busy, SKULLCUT_SERVO_SPIN_US,
// SKULLCUT_SERVO_CPU (-1: not pinned), SKULLCUT_SERVO_PHASE_US (-1: deadlines from the start, at any
// phase), SKULLCUT_SERVO_PRIORITY, SKULLCUT_SERVO_MLOCK=1.
haptic::ServoLoopParams servoParams() {
  haptic::ServoLoopParams p = haptic::recommendedServoParams();
  if (std::string(envOr("SKULLCUT_SERVO_WAIT", "spin")) == "busy") p.wait = haptic::ServoLoopParams::Wait::BusyWait;
  p.spinUs = std::atof(envOr("SKULLCUT_SERVO_SPIN_US", std::to_string(p.spinUs).c_str()));
  p.cpu = std::atoi(envOr("SKULLCUT_SERVO_CPU", std::to_string(p.cpu).c_str()));
  p.phaseUs = std::atof(envOr("SKULLCUT_SERVO_PHASE_US", std::to_string(p.phaseUs).c_str()));
  p.realtimePriority = std::atoi(envOr("SKULLCUT_SERVO_PRIORITY", std::to_string(p.realtimePriority).c_str()));
  p.lockMemory = std::string(envOr("SKULLCUT_SERVO_MLOCK", "0")) == "1";
  return p;
}

// "The renderer busy": the real renderer drawing the fitting scene (1.2M triangles) through OSMesa
// (llvmpipe, which starts a worker thread per CPU) in a loop at 1280x960, the camera turning, on its own
// thread. Like the workbench's window thread it may run on every CPU, the servo's included (SCHED_FIFO
// preempts it there); SKULLCUT_SERVO_LOAD_OFF_CPU=1 keeps it and its workers off the servo's CPU (no gain
// measured, docs/haptics.md). Where OSMesa cannot make a context a thread streaming 64 MB stands in
// (load() says which); SKULLCUT_SERVO_LOAD=memory forces that.
class RenderLoad {
 public:
  RenderLoad(const FittingScene& s, int servoCpu) {
    scene_.fragments.resize(2);
    scene_.fragments[0].id = 1, scene_.fragments[0].name = "skull", scene_.fragments[0].geometry = s.skull;
    scene_.fragments[1].id = 2, scene_.fragments[1].name = "calvaria", scene_.fragments[1].geometry = s.piece;
    scene_.fragments[1].pose = s.piecePose;
    scene_.fragments[1].colour = {0.6f, 0.75f, 0.95f};
    const bool memory = std::string(envOr("SKULLCUT_SERVO_LOAD", "render")) == "memory";
    const bool offServo = std::string(envOr("SKULLCUT_SERVO_LOAD_OFF_CPU", "0")) == "1";
    thread_ = std::thread([this, servoCpu, memory, offServo] {
      if (offServo) offCpu_ = haptic::keepCurrentThreadOffCpu(servoCpu);
      if (!memory) {
        try {
          render();
          return;
        } catch (const std::exception& e) {
          progress("bench", std::string("haptics: no OSMesa renderer (") + e.what() + "), streaming memory instead");
        }
      }
      stream();
    });
    // Wait for the first frame (the upload of the meshes) before anything is measured.
    while (frames_.load() == 0 && !streaming_.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ~RenderLoad() {
    stop_ = true;
    thread_.join();
  }
  uint64_t frames() const { return frames_.load(); }
  std::string load() const {
    return streaming_.load() ? "memory-stream 64 MB"
                             : "osmesa-render " + std::to_string(kWidth) + "x" + std::to_string(kHeight);
  }
  bool keptOffServoCpu() const { return offCpu_.load(); }

 private:
  static constexpr int kWidth = 1280, kHeight = 960;

  void render() {
    engine::OffscreenContext context(kWidth, kHeight);
    engine::Renderer renderer(&engine::OffscreenContext::procAddress);
    engine::Camera camera = engine::Camera::framing(scene_.worldBounds(), engine::ViewPreset::Iso);
    while (!stop_.load()) {
      camera.orbit(3.0, 0.0);
      renderer.draw(scene_, camera, {}, kWidth, kHeight);
      renderer.readPixels(1, 1);  // waits for the frame
      frames_.fetch_add(1);
    }
  }

  void stream() {
    streaming_ = true;
    std::vector<float> frame(16 << 20, 1.0f);
    float sum = 0.0f;
    while (!stop_.load(std::memory_order_relaxed))
      for (size_t i = 0; i < frame.size(); i += 16) sum += frame[i] *= 1.0001f;
    frame[0] = sum;
  }

  engine::SceneSnapshot scene_;
  std::atomic<bool> stop_{false}, streaming_{false}, offCpu_{false};
  std::atomic<uint64_t> frames_{0};
  std::thread thread_;
};

double medianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// kServoRuns windows of kServoRunMs (3,100 periods each) of one running loop, after 500 ms of start-up.
constexpr int kServoRuns = 5;
constexpr int kServoRunMs = 3100;

nlohmann::ordered_json measureServo(const FittingScene& s) {
  const haptic::ServoLoopParams params = servoParams();
  RenderLoad load(s, params.cpu);
  BenchDevice device = openBenchDevice();
  CollisionClient client(s, device.device.get());
  haptic::ServoLoop loop(client, params);
  loop.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  nlohmann::ordered_json runs = nlohmann::ordered_json::array();
  std::vector<double> p99, wakeP99, spinGapP99, steal, stealServoCpu;
  uint64_t overruns = 0, cycles = 0, deviceErrors = 0;
  double maxError = 0.0, maxWake = 0.0;
  haptic::ServoStats::Summary last;
  const uint64_t frames0 = load.frames();
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < kServoRuns; ++r) {
    const std::vector<double> steal0 = stealMs();
    loop.stats().reset();
    std::this_thread::sleep_for(std::chrono::milliseconds(kServoRunMs));
    last = loop.stats().summary();
    const std::vector<double> steal1 = stealMs();
    const double stolen = steal1.empty() ? 0.0 : steal1[0] - steal0[0];
    const size_t c = size_t(params.cpu + 1);
    const double stolenServo = params.cpu >= 0 && c < steal1.size() ? steal1[c] - steal0[c] : stolen;
    p99.push_back(last.periodErrorP99Us);
    wakeP99.push_back(last.wakeLateP99Us);
    spinGapP99.push_back(last.spinGapP99Us);
    steal.push_back(stolen);
    stealServoCpu.push_back(stolenServo);
    overruns += last.overruns, cycles += last.cycles, deviceErrors += last.deviceErrors;
    maxError = std::max(maxError, last.periodErrorMaxUs), maxWake = std::max(maxWake, last.wakeLateMaxUs);
    runs.push_back({{"cycles", last.cycles},
                    {"period_error_p50_us", last.periodErrorP50Us},
                    {"period_error_p99_us", last.periodErrorP99Us},
                    {"period_error_max_us", last.periodErrorMaxUs},
                    {"overruns", last.overruns},
                    {"wake_latency_p50_us", last.wakeLateP50Us},
                    {"wake_latency_p99_us", last.wakeLateP99Us},
                    {"wake_latency_max_us", last.wakeLateMaxUs},
                    {"spin_gap_p99_us", last.spinGapP99Us},
                    {"spin_gap_max_us", last.spinGapMaxUs},
                    {"compute_mean_us", last.computeMeanUs},
                    {"steal_ms", stolen},
                    {"steal_ms_servo_cpu", stolenServo}});
    progress("bench", "haptics: servo run " + std::to_string(r + 1) + ": p99 period error " +
                          std::to_string(last.periodErrorP99Us) + " us, max " + std::to_string(last.periodErrorMaxUs) +
                          " us, " + std::to_string(last.overruns) + " overruns, wake-up p99 " +
                          std::to_string(last.wakeLateP99Us) + " us, spin gap p99 " +
                          std::to_string(last.spinGapP99Us) + " us, steal " + std::to_string(stolen) + " ms");
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double fps = double(load.frames() - frames0) / seconds;
  const size_t adaptivePoints = client.points();
  loop.stop();
  if (device.device) device.device->close();
  const double loadAverage = [] {
    double l = -1.0;
    std::ifstream("/proc/loadavg") >> l;
    return l;
  }();
  const double median = medianOf(p99);
  progress("bench", "haptics: servo p99 period error, median of " + std::to_string(kServoRuns) + " runs: " +
                        std::to_string(median) + " us (" + std::to_string(*std::min_element(p99.begin(), p99.end())) +
                        " to " + std::to_string(*std::max_element(p99.begin(), p99.end())) + "), " +
                        std::to_string(overruns) + " overruns, " + load.load() + " at " + std::to_string(fps) +
                        " frames/s" + (last.realtime ? ", SCHED_FIFO" : ", no SCHED_FIFO"));
  return {{"servo_period_error_p99_us", median},
          {"servo_period_error_p99_us_min", *std::min_element(p99.begin(), p99.end())},
          {"servo_period_error_p99_us_max", *std::max_element(p99.begin(), p99.end())},
          {"servo_period_error_max_us", maxError},
          {"servo_runs", kServoRuns},
          {"servo_cycles", cycles},
          {"servo_overruns", overruns},
          {"servo_wake_latency_p99_us", medianOf(wakeP99)},
          {"servo_wake_latency_max_us", maxWake},
          {"servo_spin_gap_p99_us", medianOf(spinGapP99)},
          {"servo_steal_ms", std::accumulate(steal.begin(), steal.end(), 0.0)},
          {"servo_steal_ms_servo_cpu", std::accumulate(stealServoCpu.begin(), stealServoCpu.end(), 0.0)},
          {"servo_compute_mean_us", last.computeMeanUs},
          {"servo_adaptive_points", adaptivePoints},
          {"servo_realtime", last.realtime},
          {"servo_settings",
           {{"wait", params.wait == haptic::ServoLoopParams::Wait::BusyWait ? "busy" : "sleep-then-spin"},
            {"spin_us", params.spinUs},
            {"phase_us", params.phaseUs},
            {"priority", params.realtimePriority},
            {"cpu", last.cpu},
            {"timer_slack_ns", params.timerSlack1ns ? 1 : -1},
            {"memory_locked", last.memoryLocked}}},
          {"servo_device", device.device ? device.name : "none"},
          {"servo_device_limits", device.device ? haptic::describeLimits(device.device->info()) : ""},
          {"servo_device_refused", device.refused},
          {"servo_device_errors", deviceErrors},
          {"servo_load", load.load()},
          {"servo_load_off_servo_cpu", load.keptOffServoCpu()},
          {"servo_load_frames_per_s", fps},
          {"servo_load_average", loadAverage},
          {"servo_runs_detail", runs}};
}

nlohmann::ordered_json benchHaptics(int repetitions) {
  progress("bench", "haptics: meshing the CT skull at 360^3 and 330^3, cutting and building the distance grids");
  // Fit: the skull meshed at 360^3 (1.2M triangles) so that the remainder the calvaria is fitted back
  // into keeps over 1M triangles after the cut. Bed: the uncut 330^3 skull (1.03M).
  const FittingScene s = makeFit(ctSkullMesh(360));
  nlohmann::ordered_json out = {{"bench", "haptics"},
                                {"repetitions", repetitions},
                                {"triangles", s.skull->mesh().nTriangles()},
                                {"moved_triangles", s.piece->mesh().nTriangles()}};
  // SKULLCUT_BENCH_SERVO_ONLY=1 skips the collision figures (for experiments on the servo settings).
  if (std::string(envOr("SKULLCUT_BENCH_SERVO_ONLY", "0")) != "1") {
    double uncutBuildMs = 0.0;
    const auto uncut = engine::FragmentGeometry::make(ctSkullMesh(330));
    const FittingScene bed = makeBed(uncut, timedModel(uncut, uncutBuildMs));
    const int steps = 400 * std::max(1, repetitions);
    const Figures fit = measure(s, steps, "fit"), worst = measure(bed, steps, "bed");
    out.update(nlohmann::ordered_json{{"collision_us", fit.median},
                                      {"collision_p99_us", fit.p99},
                                      {"near_share", fit.nearShare},
                                      {"penetrating_share", fit.penetrating},
                                      {"bed_triangles", bed.skull->mesh().nTriangles()},
                                      {"bed_moved_triangles", bed.piece->mesh().nTriangles()},
                                      {"collision_us_bed", worst.median},
                                      {"collision_p99_us_bed", worst.p99},
                                      {"near_share_bed", worst.nearShare},
                                      {"penetrating_share_bed", worst.penetrating},
                                      {"grid_voxel_mm", s.skullModel->grid().voxel()},
                                      {"grid_mb", double(s.skullModel->grid().bytes()) / 1e6},
                                      {"model_build_ms", s.modelBuildMs},
                                      {"model_build_ms_uncut", uncutBuildMs}});
  }
  // The servo loop with the adaptive step (the real work of a grab) while the renderer draws.
  out.update(measureServo(s));
  return out;
}

const RegisterBenchSuite kHaptics(
    {"haptics",
     "the collision step of the calvaria, cut off the 1M-triangle CT skull and put back\n"
     "         0.5 mm and 1.5 degrees off, at 1000, 2000 and 5000 points (median us; also the\n"
     "         worst case, a vault patch against the uncut skull), and the 1 kHz servo loop's\n"
     "         period error (p99 us, median of 5 runs of 3100 periods) with the adaptive step while\n"
     "         the OSMesa renderer draws the skull on another thread; --device NAME (null, mouse,\n"
     "         plugin:PATH.so, ...) reads and writes that device in every period",
     benchHaptics});

}  // namespace
}  // namespace app
