// skullcut cut-plane MESH --point X,Y,Z --normal X,Y,Z [--rho R] [--open] -o DIR

#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "cli.h"
#include "reports.h"
#include "cut/plane_cut.h"
#include "engine/default_data.h"
#include "engine/file_write.h"
#include "engine/mesh_io.h"
#include "engine/mesh_topology.h"

namespace app {
namespace {

namespace fs = std::filesystem;

const char* kUsage =
    "usage: skullcut cut-plane MESH --point X,Y,Z --normal X,Y,Z [--rho R] [--open] -o DIR\n"
    "  Cuts MESH with the plane through --point (mm) with --normal. Writes DIR/above.EXT (the side the\n"
    "  normal points to), DIR/below.EXT and DIR/report.json. A closed mesh gives closed, capped parts;\n"
    "  each side may hold several pieces (listed in the report).\n"
    "  MESH       a mesh file or a named input (skull, phantom); EXT is the input's format\n"
    "  --rho R    tolerance in mm: border vertices lie within R of the plane; default 0.05\n"
    "  --open     cut a closed mesh as a surface, without caps\n"
    "  --format F output format (stl ply obj off glb ...), default the input's (ply for named inputs)\n";

int run(const std::vector<std::string>& argv) {
  const Args args("cut-plane", argv, {"--point", "--normal", "--rho", "-o", "--format"}, {"--open"});
  const std::string input = args.positional(0, "MESH");
  const std::string dir = args.required("-o");
  cut::Plane plane{args.vec3("--point"), args.vec3("--normal")};
  cut::PlaneCutParams params;
  params.rho = args.number("--rho", params.rho);
  params.open = args.flag("--open");
  if (!(params.rho > 0)) throw UsageError("cut-plane: --rho must be positive");
  const engine::MeshFormat format = outputFormat(args, input);
  Stopwatch clock;
  const engine::TriMesh mesh = engine::loadMeshInput(input);
  const double readMs = clock.ms();
  progress("cut-plane", "read " + input + ": " + std::to_string(mesh.nTriangles()) + " triangles");
  const cut::PlaneCutResult result = cut::cutByPlane(mesh, plane, params);
  char line[256];
  std::snprintf(line, sizeof line, "%zu pieces above, %zu below, %zu new vertices (%.1f ms)", result.report.piecesAbove,
                result.report.piecesBelow, result.report.splitEdges, result.report.timingsMs.at("cut"));
  progress("cut-plane", line);
  const bool openInput = !result.report.capped && !params.open;
  if (openInput) progress("cut-plane", std::string("warning: ") + kOpenInputWarning);

  // Write everything to temporary names first, then rename: nothing half-written on failure.
  clock.restart();
  fs::create_directories(dir);
  const std::string ext = engine::meshFormatExtension(format);
  const engine::TriMesh above = cut::mergePieces(result, cut::Side::Above);
  const engine::TriMesh below = cut::mergePieces(result, cut::Side::Below);
  const std::vector<std::pair<std::string, const engine::TriMesh*>> outputs = {{dir + "/above" + ext, &above},
                                                                             {dir + "/below" + ext, &below}};
  writeMeshesAsOne(outputs, format);
  nlohmann::ordered_json report;
  report["verb"] = "cut-plane";
  report["input"] = input;
  report["parameters"] = {{"point", {plane.point.x, plane.point.y, plane.point.z}},
                          {"normal", {plane.normal.x, plane.normal.y, plane.normal.z}},
                          {"rho", params.rho},
                          {"open", params.open}};
  report["input_triangles"] = mesh.nTriangles();
  report["warnings"] = openInput ? nlohmann::ordered_json::array({kOpenInputWarning}) : nlohmann::ordered_json::array();
  report["result"] = planeCutReportJson(result.report, result.pieces);
  nlohmann::ordered_json timings = result.report.timingsMs;
  timings["read"] = readMs;
  timings["write"] = clock.ms();
  report["timings_ms"] = timings;
  engine::writeFileAtomically(dir + "/report.json", report.dump(2) + "\n");
  progress("cut-plane", "wrote " + outputs[0].first + ", " + outputs[1].first + ", " + dir + "/report.json");
  return 0;
}

const RegisterVerb kRegister({"cut-plane", "cut a mesh with a plane into closed, capped parts", kUsage, run});

}  // namespace
}  // namespace app
