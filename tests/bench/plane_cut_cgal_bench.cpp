// The planar cut against CGAL's clip, in one process, on the same meshes and planes:
//   ours  cut::cutByPlane: every piece on both sides, each closed and capped;
//   cgal  CGAL::Polygon_mesh_processing::clip(Surface_mesh, Plane_3, clip_volume(true)): one capped
//         side, the one on the negative side of the plane (opposite the normal), i.e. our "below";
//   cgal-both  two clips, by the plane and by its opposite, on two copies: both sides, as ours gives;
//   ours-rho1e-4  ours again with a ten times smaller rho (more triangles straddle the plane).
// CGAL works on a fresh copy of the mesh each iteration; the copy (and freeing the previous result, for
// both libraries) happens with the timer paused. Each case is checked once before it is timed: every
// output closed, CGAL's side and our below side of the same volume (within rho times the cap area);
// a failed check aborts, so a broken result cannot produce a fast number.
// Meshes: femur.off (7,798 triangles) and armadillo.off (52,000) refined by 1-to-4 midpoint subdivision
// (shared edge midpoints, so they stay closed), and the CT skull meshed on a 330^3 grid (~1.03M).
// Planes: through the middle of the bounding box, normal along its longest axis slightly tilted; and one
// 5% of that length from the high end, taking off a small piece (CGAL keeps the large remainder).
// rho = 1e-3 of the bounding-box diagonal (mm), the same for both planes of a mesh; CGAL has no rho.
// Run (about 4 minutes on 2 cores; results in docs/benchmarks.md):
//   XDG_CACHE_HOME=/tmp/bench-cache build/bin/plane_cut_cgal_bench --benchmark_repetitions=5
//     --benchmark_report_aggregates_only=true
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/clip.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <glm/geometric.hpp>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "cut/plane_cut.h"
#include "engine/aabb_tree.h"
#include "engine/isosurface.h"
#include "engine/mesh_io.h"
#include "engine/mesh_subdivide.h"
#include "engine/mesh_topology.h"
#include "engine/volume_io.h"
#include "test_support.h"

namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using engine::TriMesh;
using engine::Vec3;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "plane_cut_cgal_bench: %s\n", what.c_str());
  std::abort();
}

TriMesh subdividedMesh(const std::string& name, int levels) {
  TriMesh m = engine::readMesh(test::cgalDataDir() + "/meshes/" + name + ".off");
  return engine::subdivideMidpoint(m, levels);
}

SurfaceMesh toSurfaceMesh(const TriMesh& m) {
  SurfaceMesh s;
  s.reserve(SurfaceMesh::size_type(m.nVertices()), SurfaceMesh::size_type(3 * m.nTriangles() / 2),
            SurfaceMesh::size_type(m.nTriangles()));
  std::vector<SurfaceMesh::Vertex_index> v;
  v.reserve(m.nVertices());
  for (const Vec3& p : m.positions) v.push_back(s.add_vertex(Kernel::Point_3(p.x, p.y, p.z)));
  for (const engine::Tri& t : m.triangles)
    if (s.add_face(v[t[0]], v[t[1]], v[t[2]]) == SurfaceMesh::null_face()) fail("input is not a manifold surface");
  return s;
}

// === Cases: a mesh (built once, on first use) and a plane placed relative to its bounding box

struct MeshCase {
  MeshCase(std::string n, std::function<TriMesh()> b) : name(std::move(n)), build(std::move(b)) {}
  std::string name;
  std::function<TriMesh()> build;
  bool loaded = false;
  TriMesh mesh;
  SurfaceMesh surface;

  void load() {
    if (loaded) return;
    mesh = build();
    const engine::MeshAdjacency adjacency(mesh);
    if (!adjacency.isClosed() || !adjacency.isManifold()) fail(name + ": the input is not closed and manifold");
    surface = toSurfaceMesh(mesh);
    const engine::Aabb box = mesh.bounds();
    loaded = true;
    std::fprintf(stderr, "%s: %zu vertices, %zu triangles, %u components, bbox %.4g x %.4g x %.4g\n", name.c_str(),
                 mesh.nVertices(), mesh.nTriangles(), engine::connectedComponents(mesh, adjacency).count, box.size().x,
                 box.size().y, box.size().z);
  }
};

enum class PlaneKind { Middle, SmallPiece };

cut::Plane planeFor(const TriMesh& m, PlaneKind kind) {
  const auto [point, normal] = test::benchCutPlane(m, kind == PlaneKind::SmallPiece);
  return {point, normal};
}

Kernel::Plane_3 toCgal(const cut::Plane& p) {
  return {Kernel::Point_3(p.point.x, p.point.y, p.point.z), Kernel::Vector_3(p.normal.x, p.normal.y, p.normal.z)};
}

// rho (mm) as a fraction of the bounding-box diagonal: 1e-3 is the comparison's setting; 1e-4 (close to
// the default 0.05 mm on the 1M meshes) makes many more triangles straddle the plane instead of
// meeting it at a vertex within rho.
constexpr double kRhoFractions[] = {1e-3, 1e-4};

struct Case {
  Case(MeshCase* m, PlaneKind k) : mesh(m), kind(k) {}
  MeshCase* mesh;
  PlaneKind kind;
  bool checked = false;
  cut::Plane plane;
  cut::PlaneCutParams params[2];  // one per kRhoFractions

  std::string label() const { return mesh->name + (kind == PlaneKind::Middle ? "/middle" : "/small-piece"); }

  // Loads the mesh and checks both libraries' outputs once, outside any timing.
  void prepare() {
    if (checked) return;
    mesh->load();
    plane = planeFor(mesh->mesh, kind);
    SurfaceMesh below = mesh->surface, above = mesh->surface;
    const bool manifoldBelow = PMP::clip(below, toCgal(plane), CGAL::parameters::clip_volume(true));
    const bool manifoldAbove = PMP::clip(above, toCgal(plane).opposite(), CGAL::parameters::clip_volume(true));
    if (!manifoldBelow || !manifoldAbove) fail(label() + ": CGAL's clip reports a non-manifold output");
    if (!CGAL::is_closed(below) || !CGAL::is_closed(above)) fail(label() + ": CGAL's clip output is not closed");
    if (below.number_of_faces() == 0 || above.number_of_faces() == 0) fail(label() + ": CGAL's clip output is empty");
    const double cgalBelow = CGAL::to_double(PMP::volume(below)), cgalAbove = CGAL::to_double(PMP::volume(above));

    for (int r = 0; r < 2; ++r) {
      params[r].rho = kRhoFractions[r] * glm::length(mesh->mesh.bounds().size());
      cut::PlaneCutResult ours;
      try {
        ours = cut::cutByPlane(mesh->mesh, plane, params[r]);
      } catch (const std::exception& e) {
        fail(label() + ": cutByPlane refused the plane: " + e.what());
      }
      for (const cut::PlaneCutPiece& piece : ours.pieces)
        if (!engine::MeshAdjacency(piece.mesh()).isClosed()) fail(label() + ": a piece of cutByPlane is not closed");
      if (ours.report.piecesAbove == 0 || ours.report.piecesBelow == 0)
        fail(label() + ": cutByPlane left a side empty");
      // Our vertices within rho of the plane stay put, so our sides may differ from the exact ones by
      // at most rho times the section's area.
      const double bound = 1.5 * params[r].rho * ours.report.capArea + 1e-9 * ours.report.inputVolume;
      if (std::abs(cgalBelow - ours.report.volumeBelow) > bound ||
          std::abs(cgalAbove - ours.report.volumeAbove) > bound)
        fail(label() + ": the two libraries disagree on the volumes of the sides");
      std::fprintf(stderr,
                   "%s rho %.4g: checked: ours %zu above + %zu below pieces, all closed, %zu straddling; CGAL's "
                   "sides closed (%zu + %zu triangles); volume below ours %.7g, CGAL %.7g (bound %.3g)\n",
                   label().c_str(), params[r].rho, ours.report.piecesAbove, ours.report.piecesBelow,
                   ours.report.straddlingTriangles, size_t(below.number_of_faces()), size_t(above.number_of_faces()),
                   ours.report.volumeBelow, cgalBelow, bound);
    }
    checked = true;
  }
};

// prepared: the fragment's CutTarget (adjacency, components, with the fragment's AabbTree) is built
// once, outside the timing, as the scene keeps one per fragment (cut::cutTargetFor); otherwise each cut
// is one-shot from the bare mesh.
void runOurs(benchmark::State& state, Case* c, int rhoIndex, bool prepared) {
  c->prepare();
  const cut::PlaneCutParams& params = c->params[rhoIndex];
  std::optional<cut::PlaneCutResult> result;
  const std::optional<engine::AabbTree> tree = prepared ? std::optional<engine::AabbTree>(c->mesh->mesh) : std::nullopt;
  const std::optional<cut::CutTarget> target =
      prepared ? std::optional<cut::CutTarget>(std::in_place, c->mesh->mesh, &*tree) : std::nullopt;
  for (auto _ : state) {
    result = prepared ? cut::cutByPlane(*target, c->plane, params) : cut::cutByPlane(c->mesh->mesh, c->plane, params);
    benchmark::DoNotOptimize(result->pieces.data());
    state.PauseTiming();
    result.reset();
    state.ResumeTiming();
  }
  result = prepared ? cut::cutByPlane(*target, c->plane, params)
                    : cut::cutByPlane(c->mesh->mesh, c->plane, params);  // for the counters, untimed
  state.counters["triangles"] = double(c->mesh->mesh.nTriangles());
  state.counters["rho_mm"] = params.rho;
  state.counters["pieces"] = double(result->pieces.size());
  state.counters["straddling"] = double(result->report.straddlingTriangles);
  state.counters["searched"] = double(result->report.diagnostics.searchedTriangles);
  state.counters["attempts"] = double(result->report.diagnostics.attempts);
  for (const char* phase : {"find", "split", "cap", "cap_check", "retries", "separate", "pieces", "cavities"}) {
    auto it = result->report.timingsMs.find(phase);
    if (it != result->report.timingsMs.end()) state.counters[std::string(phase) + "_ms"] = it->second;
  }
  // What asking for the largest piece's mesh costs afterwards (a prepared cut leaves it as marks).
  const auto t0 = std::chrono::steady_clock::now();
  for (const cut::PlaneCutPiece& piece : result->pieces) piece.mesh();
  state.counters["compact_ms"] =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// sides 1: clip by the plane (the below side); sides 2: also by the opposite plane (the above side).
void runCgal(benchmark::State& state, Case* c, int sides) {
  c->prepare();
  const Kernel::Plane_3 plane = toCgal(c->plane);
  std::optional<SurfaceMesh> below, above;
  size_t faces = 0;
  for (auto _ : state) {
    state.PauseTiming();
    below.reset();
    above.reset();
    below.emplace(c->mesh->surface);
    if (sides == 2) above.emplace(c->mesh->surface);
    state.ResumeTiming();
    PMP::clip(*below, plane, CGAL::parameters::clip_volume(true));
    if (sides == 2) PMP::clip(*above, plane.opposite(), CGAL::parameters::clip_volume(true));
    faces = below->number_of_faces() + (sides == 2 ? above->number_of_faces() : 0);
    benchmark::DoNotOptimize(faces);
  }
  state.counters["triangles"] = double(c->mesh->mesh.nTriangles());
  state.counters["output_triangles"] = double(faces);
}

}  // namespace

int main(int argc, char** argv) {
  // As the skullcut binary does (app/src/main.cpp): freed working arrays stay in the process, so a
  // cut does not fault in again the pages the last one freed.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;

  static std::vector<std::unique_ptr<MeshCase>> meshes;
  meshes.push_back(std::make_unique<MeshCase>("femur-x16", [] { return subdividedMesh("femur", 2); }));
  meshes.push_back(std::make_unique<MeshCase>("armadillo-x16", [] { return subdividedMesh("armadillo", 2); }));
  meshes.push_back(std::make_unique<MeshCase>("ct-skull-330", test::benchSkullMesh));

  static std::vector<std::unique_ptr<Case>> cases;
  for (auto& m : meshes)
    for (PlaneKind kind : {PlaneKind::Middle, PlaneKind::SmallPiece})
      cases.push_back(std::make_unique<Case>(m.get(), kind));

  for (auto& c : cases) {
    const bool large = c->mesh->name != "femur-x16";
    Case* p = c.get();
    benchmark::RegisterBenchmark(("PlaneCut/ours/" + p->label()).c_str(), runOurs, p, 0, false)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("PlaneCut/ours-prepared/" + p->label()).c_str(), runOurs, p, 0, true)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    // CGAL's clip takes seconds at 1M triangles: a fixed count keeps the whole run to a few minutes.
    benchmark::RegisterBenchmark(("PlaneCut/cgal/" + p->label()).c_str(), runCgal, p, 1)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime()
        ->Iterations(large ? 1 : 3);
    benchmark::RegisterBenchmark(("PlaneCut/cgal-both/" + p->label()).c_str(), runCgal, p, 2)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime()
        ->Iterations(1);
    benchmark::RegisterBenchmark(("PlaneCut/ours-rho1e-4/" + p->label()).c_str(), runOurs, p, 1, false)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
