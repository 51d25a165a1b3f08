// skullcut bench contour: the blade on the CT skull meshed at 1M triangles. A 60 mm closed contour on
// the cranial vault, traced a point every tau/2 and fed one point at a time to a ContourCutSession (the
// blade tool's path); figures: the cost of each point (refine + intersect), and of finish() after the
// blade lifts (sampling, insertion, separation, gap, parts), for a surface and a solid cut. CGAL's clip of
// the same mesh, timed in the same process, is the machine's yardstick: the figures come from a
// machine where it takes about 1.9 s, and each finish is also given scaled to that machine.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "bench.h"
#include "cli.h"
#include "cut/contour_cut.h"
#include "cut/reference_clip.h"
#include "engine/aabb_tree.h"
#include "engine/default_data.h"
#include "engine/isosurface.h"

namespace app {
namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

nlohmann::ordered_json benchContour(int repetitions) {
  auto t0 = std::chrono::steady_clock::now();
  const engine::TriMesh mesh = engine::extractIsosurface(
      engine::resampleTrilinear(engine::loadVolumeInput("skull-ct"), 330, 330, 330), {engine::kDefaultSkullIso, 2});
  const double meshMs = msSince(t0);
  t0 = std::chrono::steady_clock::now();
  const cut::CutTarget target(mesh);
  const engine::AabbTree tree(mesh);
  const double prepareMs = msSince(t0);
  progress("bench", "contour: CT skull at 330^3, " + std::to_string(mesh.nTriangles()) + " triangles");

  // The blade path: a circle of 60 mm round on the top of the vault, projected on the surface.
  const double tau = 0.25, radius = 60.0 / (2 * M_PI);
  const engine::Aabb box = mesh.bounds();
  const engine::Vec3 top = tree.closestPoint(engine::Vec3(box.center().x, box.center().y, box.hi.z + 10))->point;
  engine::Vec3 n(0.0);
  tree.visit(
      [&](const engine::Vec3& lo, const engine::Vec3& hi) {
        return glm::all(glm::lessThanEqual(lo, top + radius)) && glm::all(glm::greaterThanEqual(hi, top - radius));
      },
      [&](uint32_t t) {
        const engine::Vec3 a = mesh.positions[mesh.triangles[t][0]], b = mesh.positions[mesh.triangles[t][1]],
                           c = mesh.positions[mesh.triangles[t][2]];
        if (glm::length((a + b + c) / 3.0 - top) < radius) n += glm::cross(b - a, c - a);
      });
  n = glm::normalize(n);
  const engine::Vec3 u = glm::normalize(glm::cross(n, engine::Vec3(1, 0, 0))), v = glm::cross(n, u);
  const int count = int(std::ceil(2 * M_PI * radius / (0.5 * tau)));
  std::vector<engine::Vec3> path;
  for (int i = 0; i < count; ++i) {
    const double a = 2 * M_PI * i / count;
    path.push_back(tree.closestPoint(top + radius * (std::cos(a) * u + std::sin(a) * v))->point);
  }

  nlohmann::ordered_json cases = nlohmann::ordered_json::array();
  for (const bool solid : {false, true}) {
    cut::ContourCutParams params;
    params.tau = tau;
    params.solid = solid;
    params.direction = -n;
    std::vector<double> startMs, finishMs, finishReported, perPointMedian, perPointMax, perPointMean;
    cut::ContourCutResult result;
    for (int r = 0; r < repetitions; ++r) {
      t0 = std::chrono::steady_clock::now();
      cut::ContourCutSession session(target, tree, params);
      startMs.push_back(msSince(t0));
      std::vector<double> points;
      for (const engine::Vec3& p : path) {
        const auto tp = std::chrono::steady_clock::now();
        session.addPoint(p);
        points.push_back(msSince(tp));
      }
      perPointMedian.push_back(median(points));
      perPointMax.push_back(*std::max_element(points.begin(), points.end()));
      double sum = 0;
      for (double x : points) sum += x;
      perPointMean.push_back(sum / double(points.size()));
      result = {};  // free the last run's parts outside the timing
      t0 = std::chrono::steady_clock::now();
      result = session.finish();
      finishMs.push_back(msSince(t0));
      finishReported.push_back(result.report.timingsMs.at("finish"));
    }
    const cut::ContourCutReport& rep = result.report;
    nlohmann::ordered_json phases;
    for (const char* k : {"sample", "insert", "separate", "gap", "measure", "assemble"})
      phases[k] = rep.timingsMs.at(k);
    cases.push_back({{"cut", solid ? "solid" : "surface"},
                     {"contour_mm", 60.0},
                     {"traced_points", path.size()},
                     {"tau", tau},
                     {"session_start_ms", median(startMs)},
                     {"per_point_median_ms", median(perPointMedian)},
                     {"per_point_mean_ms", median(perPointMean)},
                     {"per_point_max_ms", median(perPointMax)},
                     {"finish_after_lift_ms", median(finishMs)},
                     {"finish_in_cut_ms", median(finishReported)},
                     {"finish_phases_ms_last_run", phases},
                     {"refinement_splits", rep.refinementSplits},
                     {"vertex_contour_points", rep.vertexContourPoints},
                     {"fragment_triangles", rep.fragmentTriangles},
                     {"strip_triangles", rep.stripTriangles},
                     {"fragment_closed", rep.fragmentClosed},
                     {"remainder_closed", rep.remainderClosed},
                     {"hausdorff", rep.hausdorff},
                     {"volume_relative_error", std::abs(rep.fragmentVolume + rep.remainderVolume - rep.inputVolume) /
                                                   std::abs(rep.inputVolume)}});
    progress("bench", std::string("contour ") + (solid ? "solid" : "surface") + ": " +
                          std::to_string(median(perPointMean)) + " ms a point (max " +
                          std::to_string(median(perPointMax)) + "), finish " + std::to_string(median(finishMs)) +
                          " ms after the blade lifts");
  }
  // The yardstick: one capped side of the skull by the plane bench's middle plane (at most 3 runs).
  constexpr double kReferenceCgalMs = 1900.0;
  const cut::Plane middle = benchCutPlane(mesh, false);
  const double cgalMs = medianMs(std::min(repetitions, 3), [&] { cut::clipWithCgal(mesh, middle); });
  for (auto& c : cases)
    c["finish_scaled_to_reference_ms"] = c["finish_after_lift_ms"].get<double>() * kReferenceCgalMs / cgalMs;
  progress("bench", "contour: CGAL's clip of the same mesh " + std::to_string(cgalMs) + " ms here (" +
                        std::to_string(kReferenceCgalMs) + " on the reference machine)");
  return {{"bench", "contour"},
          {"repetitions", repetitions},
          {"mesh", "ct-skull-330"},
          {"triangles", mesh.nTriangles()},
          {"mesh_ms", meshMs},
          {"prepare_target_and_tree_ms", prepareMs},
          {"cgal_clip_one_side_ms", cgalMs},
          {"reference_cgal_clip_ms", kReferenceCgalMs},
          {"cases", cases}};
}

const RegisterBenchSuite kContour(
    {"contour",
     "the blade on the CT skull meshed at 330^3 (1M triangles): a 60 mm closed contour\n"
     "         on the vault fed a point at a time (cost per point), then finish() after\n"
     "         the blade lifts, as a surface and as a solid cut; CGAL's clip of the same\n"
     "         mesh in this process as the machine's yardstick (finishes also scaled to a\n"
     "         machine where it takes 1.9 s, the issues' reference)",
     benchContour});

}  // namespace
}  // namespace app
