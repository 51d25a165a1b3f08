// skullcut bench [SUITE...] [--json] [--repetitions N]: the benchmarks, figures as JSON. The suites
// plane and ct live here; others register from their own bench_*.cpp (bench.h).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "bench.h"
#include "cli.h"
#include "cut/plane_cut.h"
#include "cut/reference_clip.h"
#include "engine/aabb_tree.h"
#include "engine/default_data.h"
#include "engine/isosurface.h"
#include "engine/mesh_io.h"
#include "engine/mesh_subdivide.h"
#include "engine/volume_io.h"
#include "haptic/device_registry.h"

namespace app {
namespace {

engine::Volume ctAt(int n) { return engine::resampleTrilinear(engine::loadVolumeInput("skull-ct"), n, n, n); }

nlohmann::ordered_json benchPlane(int repetitions) {
  struct Named {
    std::string name;
    engine::TriMesh mesh;
  };
  std::vector<Named> meshes;
  const std::string femur = engine::readTarGzMember(SKULLCUT_CGAL_DATA_TARBALL_PATH, "data/meshes/femur.off");
  meshes.push_back({"femur-x16", engine::subdivideMidpoint(engine::readMeshFromMemory(femur, engine::MeshFormat::Off,
                                                                                      "femur.off"), 2)});
  meshes.push_back({"ct-skull-330", ctSkullMesh(330)});
  nlohmann::ordered_json cases = nlohmann::ordered_json::array();
  for (const Named& m : meshes) {
    const double rho = 1e-4 * glm::length(m.mesh.bounds().size());
    const engine::AabbTree tree(m.mesh);  // the fragment's tree, as the scene keeps one
    const cut::CutTarget target(m.mesh, &tree);
    for (const char* kind : {"middle", "small-piece"}) {
      const cut::Plane plane = benchCutPlane(m.mesh, std::string(kind) == "small-piece");
      cut::PlaneCutResult result;
      const double oneShot = medianMs(repetitions, [&] { result = cut::cutByPlane(m.mesh, plane, {rho}); });
      const double prepared = medianMs(repetitions, [&] { result = cut::cutByPlane(target, plane, {rho}); });
      // The same with every piece's mesh asked for at once (the largest compacted from its marks).
      const double compacted = medianMs(repetitions, [&] {
        result = cut::cutByPlane(target, plane, {rho});
        for (const cut::PlaneCutPiece& piece : result.pieces) piece.mesh();
      });
      engine::TriMesh clipped;
      const int cgalRuns = m.mesh.nTriangles() > 500000 ? std::min(repetitions, 3) : repetitions;
      const double cgal = medianMs(cgalRuns, [&] { clipped = cut::clipWithCgal(m.mesh, plane); });
      cases.push_back({{"mesh", m.name},
                       {"triangles", m.mesh.nTriangles()},
                       {"plane", kind},
                       {"rho", rho},
                       {"pieces", result.pieces.size()},
                       {"ours_both_sides_ms", oneShot},
                       {"ours_prepared_both_sides_ms", prepared},
                       {"ours_prepared_compacted_ms", compacted},
                       {"cgal_clip_one_side_ms", cgal},
                       {"cgal_over_ours", cgal / oneShot},
                       {"cgal_over_ours_prepared", cgal / prepared},
                       {"ours_prepared_phases_ms", result.report.timingsMs},
                       {"attempts", result.report.diagnostics.attempts},
                       {"straddling", result.report.straddlingTriangles},
                       {"volume_below_ours", result.report.volumeBelow},
                       {"cgal_triangles", clipped.nTriangles()}});
      progress("bench", m.name + " " + kind + ": ours " + std::to_string(oneShot) + " ms (prepared " +
                            std::to_string(prepared) + " ms), CGAL " + std::to_string(cgal) + " ms");
    }
  }
  return {{"bench", "plane"}, {"repetitions", repetitions}, {"cases", cases}};
}

nlohmann::ordered_json benchCt(int repetitions) {
  nlohmann::ordered_json cases = nlohmann::ordered_json::array();
  for (int n : {256, 512}) {
    const engine::Volume v = ctAt(n);
    size_t triangles = 0;
    const double ms = medianMs(repetitions, [&] {
      triangles = engine::extractIsosurface(v, {engine::kDefaultSkullIso, 2}).nTriangles();
    });
    cases.push_back({{"grid", n}, {"threads", 2}, {"triangles", triangles}, {"isosurface_ms", ms}});
    progress("bench", std::to_string(n) + "^3: " + std::to_string(ms) + " ms, " + std::to_string(triangles) +
                          " triangles");
  }
  return {{"bench", "ct"}, {"repetitions", repetitions}, {"cases", cases}};
}

const RegisterBenchSuite kPlane({"plane",
                                 "the planar cut against CGAL's clip (clip_volume), in this process, on the same meshes\n"
                                 "         and planes: libcgal-demo's femur subdivided to 125k triangles and the CT skull\n"
                                 "         meshed on a 330^3 grid (1M); a plane through the middle and one taking off a\n"
                                 "         small piece. Ours gives both closed sides, one-shot and with the fragment\n"
                                 "         prepared (adjacency kept); CGAL gives one (at most 3 runs at 1M triangles).",
                                 benchPlane});
const RegisterBenchSuite kCt({"ct", "marching cubes of the CT upsampled to 256^3 and 512^3, on 2 threads", benchCt});

std::vector<BenchSuite> sortedSuites() {
  std::vector<BenchSuite> suites = benchSuites();
  std::sort(suites.begin(), suites.end(), [](const BenchSuite& a, const BenchSuite& b) { return a.name < b.name; });
  return suites;
}

std::string usage() {
  std::string text = "usage: skullcut bench [SUITE...] [--json] [--repetitions N] [--device NAME]\n";
  for (const BenchSuite& s : sortedSuites()) text += "  " + s.name + std::string(s.name.size() < 7 ? 7 - s.name.size() : 1, ' ') + s.summary + "\n";
  text += "  With no suite, all of them run. Figures are medians of N runs (default 5).\n"
          "  --json  one JSON object on stdout (an array of them for several suites) instead of the table\n"
          "  --device NAME  haptics only: the servo loop reads and writes this device every period (null, mouse,\n"
          "          spacemouse, plugin:PATH.so; one that is not there falls back to the mouse and says so)\n";
  return text;
}

int run(const std::vector<std::string>& argv) {
  const Args args("bench", argv, {"--repetitions", "--device"}, {"--json"});
  const int repetitions = args.integer("--repetitions", 5);
  if (repetitions < 1 || repetitions > 100) throw UsageError("bench: --repetitions wants 1 to 100");
  benchHapticDevice() = args.value("--device").value_or("");
  if (!benchHapticDevice().empty() && !haptic::isDeviceName(benchHapticDevice()))
    throw UsageError("bench: unknown --device '" + benchHapticDevice() + "' (null, mouse, spacemouse, touch, falcon, "
                     "plugin:PATH.so)");
  const std::vector<BenchSuite> suites = sortedSuites();
  std::vector<const BenchSuite*> chosen;
  for (const std::string& name : args.positionals()) {
    const auto it = std::find_if(suites.begin(), suites.end(), [&](const BenchSuite& s) { return s.name == name; });
    if (it == suites.end()) {
      std::string known;
      for (const BenchSuite& s : suites) known += (known.empty() ? "" : ", ") + s.name;
      throw UsageError("bench: unknown benchmark '" + name + "' (" + known + ")");
    }
    chosen.push_back(&*it);
  }
  if (chosen.empty())
    for (const BenchSuite& s : suites) chosen.push_back(&s);
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const BenchSuite* s : chosen) out.push_back(s->run(repetitions));
  if (args.flag("--json")) {
    std::printf("%s\n", (out.size() == 1 ? out[0] : out).dump(2).c_str());
  } else {
    for (const auto& b : out) {
      if (!b.contains("cases")) {
        std::printf("%s %s\n", b["bench"].get<std::string>().c_str(), b.dump().c_str());
        continue;
      }
      for (const auto& c : b["cases"]) std::printf("%s %s\n", b["bench"].get<std::string>().c_str(), c.dump().c_str());
    }
  }
  return 0;
}

const RegisterVerb kRegister({"bench", "the benchmarks (plane, contour, haptics, ct, render), as JSON", "", run, usage});

}  // namespace

engine::TriMesh ctSkullMesh(int grid) { return engine::extractIsosurface(ctAt(grid), {engine::kDefaultSkullIso, 2}); }

cut::Plane benchCutPlane(const engine::TriMesh& mesh, bool smallPiece) {
  const engine::Aabb box = mesh.bounds();
  const engine::Vec3 size = box.size();
  const int axis = size.x >= size.y && size.x >= size.z ? 0 : (size.y >= size.z ? 1 : 2);
  engine::Vec3 normal(0.0);
  normal[axis] = 1.0, normal[(axis + 1) % 3] = 0.1, normal[(axis + 2) % 3] = 0.05;
  engine::Vec3 point = box.center();
  if (smallPiece) point[axis] = box.hi[axis] - 0.05 * size[axis];
  return {point, normal};
}

std::string& benchHapticDevice() {
  static std::string device;
  return device;
}

std::vector<BenchSuite>& benchSuites() {
  static std::vector<BenchSuite> suites;
  return suites;
}

double medianMs(int repetitions, const std::function<void()>& run) {
  std::vector<double> ms;
  for (int i = 0; i < repetitions; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    run();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
  return ms[ms.size() / 2];
}

}  // namespace app
