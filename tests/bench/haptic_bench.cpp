// Benchmarks of the haptic layer against the 1M-triangle CT skull (the real CT meshed on a 330^3
// grid): the collision step at 1000, 2000 and 5000 points, for the calvaria cut off by a plane and
// put back 0.5 mm into the cut (CollisionStepFit, as `skullcut bench haptics` reports it), and for
// the worst case, a vault patch against the uncut skull it came from, with and without the periodic
// tree check of the warm starts (CollisionStep); the pieces of a step alone (grid
// look-ups, cold tree queries, which is what a step would cost without the grid and warm starts);
// one god-object contact step; and the model build (distance grid, samples, pseudo-normals).
// Run: build/bin/haptic_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <unordered_map>

#include "cut/plane_cut.h"
#include "engine/isosurface.h"
#include "engine/mesh_topology.h"
#include "engine/volume_io.h"
#include "haptic/collision.h"
#include "haptic/god_object.h"
#include "test_support.h"

using namespace haptic;

namespace {

struct Fitting {
  std::shared_ptr<const engine::FragmentGeometry> skull, piece;
  std::shared_ptr<const CollisionModel> skullModel, pieceModel;
  Pose piecePose;
  Vec3 top{0.0}, tangent{0.0};
};


// The same situation as `skullcut bench haptics`: a 30 mm piece of the vault pressed 0.5 mm into its
// bed and tilted 1.5 degrees, so every point is near the surface and about half penetrate.
const Fitting& fitting() {
  static const Fitting f = [] {
    Fitting s;
    s.skull = engine::FragmentGeometry::make(engine::extractIsosurface(
        engine::resampleTrilinear(engine::readVolume(test::skullCtPath()), 330, 330, 330), {2.9, 2}));
    s.skullModel = CollisionModel::build(s.skull);
    const engine::Aabb box = s.skull->bounds();
    const Vec3 from{box.center().x, box.center().y, box.hi.z + 20.0};
    s.top = from + Vec3(0.0, 0.0, -s.skull->tree().rayCast(from, {0.0, 0.0, -1.0})->t);
    s.piece = engine::FragmentGeometry::make(engine::trianglesAround(s.skull->mesh(), s.top, 30.0));
    s.pieceModel = CollisionModel::build(s.piece);
    s.piecePose = Pose::rotationAbout(s.top, {1.0, 0.3, 0.0}, 1.5) * Pose::translationBy({0.0, 0.0, -0.5});
    s.tangent = glm::normalize(Vec3(0.3, -1.0, 0.0));
    return s;
  }();
  return f;
}

// The calvaria cut off the skull by a plane, pressed 0.5 mm back into the cut and tilted 1.5 degrees.
const Fitting& calvaria() {
  static const Fitting f = [] {
    Fitting s;
    const engine::TriMesh& skull = fitting().skull->mesh();
    const engine::Aabb box = skull.bounds();
    const cut::Plane plane{{box.center().x, box.center().y, box.hi.z - 0.15 * box.size().z}, {0.05, 0.1, 1.0}};
    const cut::PlaneCutResult r = cut::cutByPlane(skull, plane, {1e-4 * glm::length(box.size())});
    s.piece = engine::FragmentGeometry::make(cut::mergePieces(r, cut::Side::Above));
    s.skull = engine::FragmentGeometry::make(cut::mergePieces(r, cut::Side::Below));
    s.skullModel = CollisionModel::build(s.skull);
    s.pieceModel = CollisionModel::build(s.piece);
    const Vec3 n = glm::normalize(plane.normal);
    s.piecePose =
        Pose::rotationAbout(plane.point, glm::cross(n, Vec3(1.0, 0.0, 0.0)), 1.5) * Pose::translationBy(-0.5 * n);
    s.top = plane.point;
    s.tangent = glm::normalize(glm::cross(n, Vec3(0.0, 1.0, 0.0)));
    return s;
  }();
  return f;
}

Pose poseAt(const Fitting& s, int64_t k) {
  return Pose::translationBy(s.tangent * (0.5 * std::sin(0.01 * double(k)))) * s.piecePose;
}

// One collision step; args: points, verifyEvery.
void BM_CollisionStep(benchmark::State& state) {
  const Fitting& s = fitting();
  CollisionParams params;
  params.maxPoints = 8192;
  params.verifyEvery = int(state.range(1));
  CollisionSolver solver(params);
  const PosedModel skull{s.skullModel.get(), s.skull.get(), Pose{}, 1};
  int64_t k = 0;
  for (int i = 0; i < 50; ++i) solver.step(*s.pieceModel, poseAt(s, k++), &skull, 1, s.top, size_t(state.range(0)));
  CollisionResult r;
  for (auto _ : state) {
    r = solver.step(*s.pieceModel, poseAt(s, k++), &skull, 1, s.top, size_t(state.range(0)));
    benchmark::DoNotOptimize(r.force);
  }
  state.counters["near"] = r.nearSurface;
  state.counters["penetrating"] = r.penetrating;
  state.counters["triangles"] = double(s.skull->mesh().nTriangles());
}
BENCHMARK(BM_CollisionStep)
    ->ArgsProduct({{1000, 2000, 5000}, {256, 1 << 30}})
    ->ArgNames({"points", "verifyEvery"})
    ->Unit(benchmark::kMicrosecond);

void BM_CollisionStepFit(benchmark::State& state) {
  const Fitting& s = calvaria();
  CollisionSolver solver;
  const PosedModel skull{s.skullModel.get(), s.skull.get(), Pose{}, 1};
  int64_t k = 0;
  for (int i = 0; i < 50; ++i) solver.step(*s.pieceModel, poseAt(s, k++), &skull, 1, s.top, size_t(state.range(0)));
  CollisionResult r;
  for (auto _ : state) {
    r = solver.step(*s.pieceModel, poseAt(s, k++), &skull, 1, s.top, size_t(state.range(0)));
    benchmark::DoNotOptimize(r.force);
  }
  state.counters["near"] = r.nearSurface;
  state.counters["penetrating"] = r.penetrating;
  state.counters["triangles"] = double(s.skull->mesh().nTriangles());
}
BENCHMARK(BM_CollisionStepFit)->Arg(1000)->Arg(2000)->Arg(5000)->ArgName("points")->Unit(benchmark::kMicrosecond);

// The screen alone: 2000 trilinear look-ups in the distance grid.
void BM_GridLookups2000(benchmark::State& state) {
  const Fitting& s = fitting();
  const auto& samples = s.pieceModel->samples();
  for (auto _ : state) {
    double sum = 0.0;
    for (size_t i = 0; i < 2000; ++i) sum += s.skullModel->grid().value(s.piecePose.apply(samples[i].point));
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_GridLookups2000)->Unit(benchmark::kMicrosecond);

// What a step would cost with cold, unbounded tree queries for the same 2000 points.
void BM_TreeClosestCold2000(benchmark::State& state) {
  const Fitting& s = fitting();
  const auto& samples = s.pieceModel->samples();
  for (auto _ : state) {
    double sum = 0.0;
    for (size_t i = 0; i < 2000; ++i)
      sum += s.skull->tree().closestPoint(s.piecePose.apply(samples[i].point))->distance;
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_TreeClosestCold2000)->Unit(benchmark::kMicrosecond);

// One god-object step with the device 2 mm under the vault, sliding.
void BM_GodObjectStep(benchmark::State& state) {
  const Fitting& s = fitting();
  const PosedModel skull{s.skullModel.get(), s.skull.get(), Pose{}, 1};
  GodObject proxy;
  proxy.reset(s.top + Vec3(0.0, 0.0, 10.0));
  int64_t k = 0;
  for (auto _ : state) {
    const Vec3 device = s.top + Vec3(0.0, 0.0, -2.0) + s.tangent * (2.0 * std::sin(0.01 * double(k++)));
    benchmark::DoNotOptimize(proxy.update(device, &skull, 1));
  }
}
BENCHMARK(BM_GodObjectStep)->Unit(benchmark::kMicrosecond);

void BM_ModelBuild(benchmark::State& state) {
  const Fitting& s = fitting();
  for (auto _ : state) benchmark::DoNotOptimize(CollisionModel::build(s.skull));
}
BENCHMARK(BM_ModelBuild)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
