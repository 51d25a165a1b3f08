// skullcut cut-contour MESH --polyline FILE [--tau T] [--solid --direction X,Y,Z] -o DIR

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli.h"
#include "reports.h"
#include "cut/contour_cut.h"
#include "engine/default_data.h"
#include "engine/error.h"
#include "engine/file_write.h"
#include "engine/mesh_io.h"
#include "engine/mesh_topology.h"

namespace app {
namespace {

namespace fs = std::filesystem;

const char* kUsage =
    "usage: skullcut cut-contour MESH --polyline FILE [--tau T] [--solid --direction X,Y,Z] -o DIR\n"
    "  Cuts MESH along the blade path in FILE (one point \"x y z\" a line, mm, on or near the surface).\n"
    "  Writes DIR/fragment.EXT (the smaller region the contour cuts off), DIR/remainder.EXT and\n"
    "  DIR/report.json. A contour whose ends come within --close mm of each other is closed; an open one\n"
    "  separates only from border to border, else it is kept as an incision (remainder only, reported).\n"
    "  MESH         a mesh file or a named input (skull, phantom); EXT is the input's format\n"
    "  --tau T      accuracy in mm (upsilon = tau, delta = 5 tau^2); default 0.25\n"
    "  --solid      cut through the bone wall: the inner contour is cast along --direction, the gap closed\n"
    "  --direction  the blade's direction, into the bone (solid cuts)\n"
    "  --close D    mm; default 2\n"
    "  --max-off D  mm a point may lie off the surface; default 1\n"
    "  --format F   output format (stl ply obj off glb ...), default the input's (ply for named inputs)\n";

std::vector<engine::Vec3> readPolyline(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw engine::IoError(path, "cannot open the polyline file");
  std::vector<engine::Vec3> points;
  std::string line;
  size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream s(line);
    engine::Vec3 p;
    if (!(s >> p.x)) continue;  // blank line
    std::string rest;
    if (!(s >> p.y >> p.z) || (s >> rest) || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw engine::IoError(path, "line " + std::to_string(number) + " is not three numbers \"x y z\"");
    points.push_back(p);
  }
  if (points.size() < 2) throw engine::IoError(path, "a contour needs two points at least");
  return points;
}

int run(const std::vector<std::string>& argv) {
  const Args args("cut-contour", argv, {"--polyline", "--tau", "--direction", "--close", "--max-off", "-o", "--format"},
                  {"--solid"});
  const std::string input = args.positional(0, "MESH");
  const std::string polylinePath = args.required("--polyline");
  const std::string dir = args.required("-o");
  cut::ContourCutParams params;
  params.tau = args.number("--tau", params.tau);
  params.closeDistance = args.number("--close", params.closeDistance);
  params.maxOffSurface = args.number("--max-off", params.maxOffSurface);
  params.solid = args.flag("--solid");
  if (!(params.tau > 0) || !std::isfinite(params.tau)) throw UsageError("cut-contour: --tau must be positive");
  if (params.solid) {
    params.direction = args.vec3("--direction");
  } else if (args.value("--direction")) {
    throw UsageError("cut-contour: --direction goes with --solid");
  }
  const engine::MeshFormat format = outputFormat(args, input);
  Stopwatch clock;
  const std::vector<engine::Vec3> polyline = readPolyline(polylinePath);
  const engine::TriMesh mesh = engine::loadMeshInput(input);
  const double readMs = clock.ms();
  progress("cut-contour", "read " + input + ": " + std::to_string(mesh.nTriangles()) + " triangles, " +
                              std::to_string(polyline.size()) + " contour points");
  cut::ContourCutResult result = cut::cutByContour(mesh, polyline, params);
  const cut::ContourCutReport& rep = result.report;
  char line[256];
  std::snprintf(line, sizeof line, "%s, %zu vertex-contour points, fragment %zu triangles (%.1f ms)",
                rep.separated ? "separated" : "not separated: kept as an incision", rep.vertexContourPoints,
                rep.fragmentTriangles, rep.timingsMs.at("cut"));
  progress("cut-contour", line);

  // Write everything to temporary names first, then rename: nothing half-written on failure.
  clock.restart();
  fs::create_directories(dir);
  const std::string ext = engine::meshFormatExtension(format);
  cut::compactMesh(result.remainder);
  std::vector<std::pair<std::string, const engine::TriMesh*>> outputs;
  if (rep.separated) outputs.push_back({dir + "/fragment" + ext, &result.fragment});
  outputs.push_back({dir + "/remainder" + ext, &result.remainder});
  writeMeshesAsOne(outputs, format);
  nlohmann::ordered_json report;
  report["verb"] = "cut-contour";
  report["input"] = input;
  report["polyline"] = polylinePath;
  nlohmann::ordered_json parameters = {{"tau", params.tau},
                                       {"close", params.closeDistance},
                                       {"max_off_surface", params.maxOffSurface},
                                       {"solid", params.solid}};
  if (params.solid) parameters["direction"] = {params.direction.x, params.direction.y, params.direction.z};
  report["parameters"] = parameters;
  report["input_triangles"] = mesh.nTriangles();
  report["result"] = contourCutReportJson(rep);
  nlohmann::ordered_json timings = rep.timingsMs;
  timings["read"] = readMs;
  timings["write"] = clock.ms();
  report["timings_ms"] = timings;
  engine::writeFileAtomically(dir + "/report.json", report.dump(2) + "\n");
  progress("cut-contour", "wrote " + (rep.separated ? outputs[0].first + ", " : std::string()) + outputs.back().first +
                              ", " + dir + "/report.json");
  return 0;
}

const RegisterVerb kRegister({"cut-contour", "cut a mesh along a traced blade contour (surface or solid)", kUsage,
                              run});

}  // namespace
}  // namespace app
