// Benchmarks of the foundation: reading a 1M-triangle binary STL, adjacency plus tree for 1M
// triangles, marching cubes of 256^3 and 512^3 volumes (the real CT upsampled trilinearly), and
// the tree's per-point queries that the haptic loop will make.
// Run: build/bin/engine_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <map>
#include <random>

#include "engine/aabb_tree.h"
#include "engine/isosurface.h"
#include "engine/mesh_io.h"
#include "engine/mesh_topology.h"
#include "engine/volume_io.h"
#include "test_support.h"

using namespace engine;

namespace {

const Volume& ct() {
  static const Volume v = readVolume(test::skullCtPath());
  return v;
}

const Volume& upsampled(int n) {
  static std::map<int, Volume> cache;
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, resampleTrilinear(ct(), n, n, n)).first;
  return it->second;
}

// About 1.03M triangles: the CT skull meshed on a 330^3 grid.
const TriMesh& millionTriangles() {
  static const TriMesh m = extractIsosurface(upsampled(330), {2.9, 2});
  return m;
}

const std::string& millionTriangleStl() {
  static const std::string path = [] {
    const std::string p = test::scratchDir("bench") + "/skull-1m.stl";
    writeMesh(millionTriangles(), p, MeshFormat::Stl);
    return p;
  }();
  return path;
}

void BM_ReadBinaryStl1M(benchmark::State& state) {
  const std::string& path = millionTriangleStl();
  size_t n = 0;
  for (auto _ : state) {
    TriMesh m = readMesh(path);
    n = m.nTriangles();
    benchmark::DoNotOptimize(m.positions.data());
  }
  state.counters["triangles"] = double(n);
}
BENCHMARK(BM_ReadBinaryStl1M)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_AdjacencyPlusTree1M(benchmark::State& state) {
  const TriMesh& m = millionTriangles();
  for (auto _ : state) {
    MeshAdjacency adjacency(m);
    AabbTree tree(m);
    benchmark::DoNotOptimize(adjacency.nEdges());
    benchmark::DoNotOptimize(tree.nNodes());
  }
  state.counters["triangles"] = double(m.nTriangles());
}
BENCHMARK(BM_AdjacencyPlusTree1M)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Adjacency1M(benchmark::State& state) {
  const TriMesh& m = millionTriangles();
  for (auto _ : state) benchmark::DoNotOptimize(MeshAdjacency(m).nEdges());
}
BENCHMARK(BM_Adjacency1M)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Tree1M(benchmark::State& state) {
  const TriMesh& m = millionTriangles();
  for (auto _ : state) benchmark::DoNotOptimize(AabbTree(m).nNodes());
}
BENCHMARK(BM_Tree1M)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Isosurface(benchmark::State& state) {
  const int n = int(state.range(0)), threads = int(state.range(1));
  const Volume& v = upsampled(n);
  size_t triangles = 0;
  for (auto _ : state) {
    TriMesh m = extractIsosurface(v, {2.9, threads});
    triangles = m.nTriangles();
    benchmark::DoNotOptimize(m.triangles.data());
  }
  state.counters["triangles"] = double(triangles);
}
BENCHMARK(BM_Isosurface)->Args({256, 2})->Args({512, 2})->Args({256, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

// 2,000 points near the skull's surface, as a moved fragment's collision points would be.
std::vector<Vec3> pointsNearSurface(const TriMesh& m, size_t n) {
  std::mt19937 rng(1);
  std::uniform_int_distribution<size_t> pick(0, m.nVertices() - 1);
  std::normal_distribution<double> jitter(0.0, 1.0);
  std::vector<Vec3> points(n);
  for (Vec3& p : points) p = m.positions[pick(rng)] + Vec3(jitter(rng), jitter(rng), jitter(rng));
  return points;
}

void BM_Inside2000Points1M(benchmark::State& state) {
  const TriMesh& m = millionTriangles();
  const AabbTree tree(m);
  const std::vector<Vec3> points = pointsNearSurface(m, 2000);
  for (auto _ : state) {
    int inside = 0;
    for (const Vec3& p : points) inside += tree.isInside(p);
    benchmark::DoNotOptimize(inside);
  }
}
BENCHMARK(BM_Inside2000Points1M)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ClosestPoint2000Points1M(benchmark::State& state) {
  const TriMesh& m = millionTriangles();
  const AabbTree tree(m);
  const std::vector<Vec3> points = pointsNearSurface(m, 2000);
  for (auto _ : state) {
    double sum = 0;
    for (const Vec3& p : points) sum += tree.closestPoint(p)->distance;
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_ClosestPoint2000Points1M)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
