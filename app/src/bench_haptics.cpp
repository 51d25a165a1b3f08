// skullcut bench haptics: the collision step of a moved bone piece against the 1M-triangle CT skull at
// 1,000, 2,000 and 5,000 points, and the servo loop's period error with a busy renderer-like thread.
// Two placements:
//   fit  (collision_us) the skull cut by a plane (cut::cutByPlane, both sides closed); the calvaria is
//        put back into its place pressed 0.5 mm into the cut and tilted 1.5 degrees: the fitting a
//        surgeon feels, with the points of the cut faces and the rim near or inside the remainder
//   bed  (collision_us_bed) the worst case: a 30 mm patch of the vault against the uncut skull it was
//        taken from, 0.5 mm and 1.5 degrees off, so every point is near the surface

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>
#include <thread>
#include <unordered_map>
#include <vector>

#include "bench.h"
#include "cli.h"
#include "cut/plane_cut.h"
#include "engine/default_data.h"
#include "engine/isosurface.h"
#include "engine/mesh_topology.h"
#include "haptic/collision.h"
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

// A servo client doing the real work of a grab: the adaptive collision step, the piece moving.
class CollisionClient final : public haptic::ServoClient {
 public:
  explicit CollisionClient(const FittingScene& s) : scene_(s), skull_{s.skullModel.get(), s.skull.get(), {}, 1} {}
  haptic::ServoStatus servoTick(double, bool) noexcept override {
    const haptic::CollisionResult r =
        solver_.step(*scene_.pieceModel, poseAt(scene_, k_++), &skull_, 1, scene_.grabPoint);
    points_.store(r.tested, std::memory_order_relaxed);
    return haptic::ServoStatus::Ok;
  }
  size_t points() const { return points_.load(std::memory_order_relaxed); }

 private:
  const FittingScene& scene_;
  haptic::PosedModel skull_;
  haptic::CollisionSolver solver_;
  int k_ = 0;
  std::atomic<size_t> points_{0};
};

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

nlohmann::ordered_json benchHaptics(int repetitions) {
  progress("bench", "haptics: meshing the CT skull at 360^3 and 330^3, cutting and building the distance grids");
  // Fit: the skull meshed at 360^3 (1.2M triangles) so that the remainder the calvaria is fitted back
  // into keeps over 1M triangles after the cut. Bed: the uncut 330^3 skull (1.03M).
  const FittingScene s = makeFit(ctSkullMesh(360));
  double uncutBuildMs = 0.0;
  const auto uncut = engine::FragmentGeometry::make(ctSkullMesh(330));
  const FittingScene bed = makeBed(uncut, timedModel(uncut, uncutBuildMs));
  const int steps = 400 * std::max(1, repetitions);
  const Figures fit = measure(s, steps, "fit"), worst = measure(bed, steps, "bed");

  // The servo loop with the adaptive step, while another thread works like a renderer (streams memory).
  CollisionClient client(s);
  haptic::ServoLoop loop(client);
  std::atomic<bool> stopBusy{false};
  std::thread busy([&] {
    std::vector<float> frame(16 << 20, 1.0f);
    float sum = 0.0f;
    while (!stopBusy.load(std::memory_order_relaxed))
      for (size_t i = 0; i < frame.size(); i += 16) sum += frame[i] *= 1.0001f;
    frame[0] = sum;
  });
  loop.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  loop.stats().reset();  // forget the start-up periods
  std::this_thread::sleep_for(std::chrono::milliseconds(1000 * std::clamp(repetitions, 2, 10)));
  const haptic::ServoStats::Summary servo = loop.stats().summary();
  const size_t adaptivePoints = client.points();
  loop.stop();
  stopBusy = true;
  busy.join();
  progress("bench", "haptics: servo p99 period error " + std::to_string(servo.periodErrorP99Us) + " us over " +
                        std::to_string(servo.cycles) + " cycles, " + std::to_string(servo.overruns) + " overruns" +
                        (servo.realtime ? ", SCHED_FIFO" : ", no SCHED_FIFO"));
  return {{"bench", "haptics"},
          {"repetitions", repetitions},
          {"triangles", s.skull->mesh().nTriangles()},
          {"moved_triangles", s.piece->mesh().nTriangles()},
          {"collision_us", fit.median},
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
          {"model_build_ms_uncut", uncutBuildMs},
          {"servo_period_error_p50_us", servo.periodErrorP50Us},
          {"servo_period_error_p99_us", servo.periodErrorP99Us},
          {"servo_period_error_max_us", servo.periodErrorMaxUs},
          {"servo_cycles", servo.cycles},
          {"servo_overruns", servo.overruns},
          {"servo_compute_mean_us", servo.computeMeanUs},
          {"servo_adaptive_points", adaptivePoints},
          {"servo_realtime", servo.realtime}};
}

const RegisterBenchSuite kHaptics(
    {"haptics",
     "the collision step of the calvaria, cut off the 1M-triangle CT skull and put back\n"
     "         0.5 mm and 1.5 degrees off, at 1000, 2000 and 5000 points (median us; also the\n"
     "         worst case, a vault patch against the uncut skull), and the 1 kHz servo loop's\n"
     "         period error (p99 us) with the adaptive step and a busy renderer-like thread",
     benchHaptics});

}  // namespace
}  // namespace app
