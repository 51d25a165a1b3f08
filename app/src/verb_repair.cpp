// skullcut repair MESH -o OUT [--wrap ALPHA,OFFSET] [--json] [--format F]: a dirty segmentation made closed,
// manifold, oriented outward and free of self-intersections.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <tuple>

#include "cli.h"
#include "cut/mesh_repair.h"
#include "engine/default_data.h"
#include "engine/mesh_io.h"

namespace app {
namespace {

const char* kUsage =
    "usage: skullcut repair MESH -o OUT [--wrap ALPHA,OFFSET] [--json] [--format F]\n"
    "  Makes MESH closed, manifold, oriented outward and free of self-intersections, and says what changed:\n"
    "  welds coincident vertices, removes degenerate and duplicate triangles, removes the triangles of\n"
    "  non-manifold edges and splits non-manifold vertices, removes tiny islands, orients outward, stitches\n"
    "  borders and fills small holes (CGAL), removes self-intersections (CGAL). When that is not enough\n"
    "  (overlapping parts, large openings) it wraps the input instead (CGAL alpha wrap): a new closed surface\n"
    "  at about OFFSET outside the input, which closes gaps narrower than ALPHA.\n"
    "  OUT       the repaired mesh, written atomically; format from its extension unless --format\n"
    "  --wrap A,O  wrap straight away with alpha A and offset O (mm); default, when wrapping is needed:\n"
    "            A = 1/100 of the bounding-box diagonal, O = A/30\n"
    "  --json    the report as one JSON object on stdout (steps, distances, problems before and after)\n"
    "  Exit 1 with one line when the mesh cannot be read, is empty, or cannot be repaired.\n";

std::pair<double, double> parseWrap(const std::string& text) {
  const size_t comma = text.find(',');
  char* end = nullptr;
  const std::string a = text.substr(0, comma), o = comma == std::string::npos ? "" : text.substr(comma + 1);
  const double alpha = std::strtod(a.c_str(), &end);
  const bool alphaOk = !a.empty() && *end == '\0';
  const double offset = std::strtod(o.c_str(), &end);
  const bool offsetOk = !o.empty() && *end == '\0';
  if (!alphaOk || !offsetOk || !(alpha > 0) || !(offset > 0) || !std::isfinite(alpha) || !std::isfinite(offset))
    throw UsageError("repair: --wrap wants two positive numbers of mm, ALPHA,OFFSET (got '" + text + "')");
  return {alpha, offset};
}

nlohmann::ordered_json problemsJson(const cut::MeshDiagnosis& d) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const cut::MeshProblem& p : d.problems)
    a.push_back({{"kind", cut::problemKindName(p.kind)}, {"count", p.count}, {"words", p.words}});
  return a;
}

int run(const std::vector<std::string>& argv) {
  const Args args("repair", argv, {"-o", "--wrap", "--format"}, {"--json"});
  const std::string input = args.positional(0, "MESH");
  if (args.positionals().size() > 1) throw UsageError("repair: one MESH only");
  const std::string out = args.required("-o");
  const engine::MeshFormat format =
      args.value("--format") ? engine::parseMeshFormat(*args.value("--format")) : engine::meshFormatFromPath(out);
  cut::RepairParams params;
  if (args.value("--wrap")) {
    std::tie(params.alpha, params.offset) = parseWrap(*args.value("--wrap"));
    params.forceWrap = true;
  }
  Stopwatch clock;
  const engine::TriMesh mesh = engine::loadMeshInput(input);
  const double readMs = clock.ms();
  progress("repair", "read " + input + ": " + std::to_string(mesh.nTriangles()) + " triangles");
  const cut::RepairResult result = cut::repairMesh(mesh, params);
  const cut::RepairReport& r = result.report;
  clock.restart();
  engine::writeMesh(result.mesh, out, format);
  const double writeMs = clock.ms();
  progress("repair", "wrote " + out + ": " + std::to_string(result.mesh.nTriangles()) + " triangles");

  if (args.flag("--json")) {
    nlohmann::ordered_json j;
    j["verb"] = "repair";
    j["input"] = input;
    j["output"] = out;
    j["parameters"] = {{"wrap_forced", params.forceWrap},
                       {"small_hole_fraction", params.check.smallHoleFraction},
                       {"island_triangle_fraction", params.check.islandTriangleFraction},
                       {"island_volume_fraction", params.check.islandVolumeFraction}};
    j["input_triangles"] = mesh.nTriangles();
    j["output_triangles"] = result.mesh.nTriangles();
    j["problems_before"] = problemsJson(r.before);
    j["steps"] = nlohmann::ordered_json::array();
    for (const cut::RepairStep& s : r.steps)
      j["steps"].push_back({{"step", s.name}, {"count", s.count}, {"words", s.words}});
    j["wrapped"] = r.wrapped;
    if (r.wrapped) j["wrap"] = {{"alpha", r.alpha}, {"offset", r.offset}};
    j["distance"] = {
        {"output_to_input", r.outputToInput}, {"input_to_output", r.inputToOutput}, {"stated", r.statedDistance}};
    j["problems_after"] = problemsJson(r.after);
    j["closed_manifold_outward_no_self_intersections"] = true;  // repairMesh throws otherwise
    nlohmann::ordered_json timings(r.timingsMs);
    timings["read"] = readMs;
    timings["write"] = writeMs;
    j["timings_ms"] = timings;
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("%s -> %s: %zu -> %zu triangles%s\n", input.c_str(), out.c_str(), mesh.nTriangles(),
              result.mesh.nTriangles(), r.wrapped ? " (wrapped)" : "");
  std::printf("  problems before: %zu\n", r.before.problems.size());
  for (const cut::MeshProblem& p : r.before.problems) std::printf("    - %s\n", p.words.c_str());
  std::printf("  steps:\n");
  for (const cut::RepairStep& s : r.steps)
    if (s.count > 0 || s.name == "wrap") std::printf("    %-22s %s\n", s.name.c_str(), s.words.c_str());
  std::printf(
      "  distance: output vertices within %.4g mm of the input (promised %.4g), input within %.4g mm of the "
      "output\n",
      r.outputToInput, r.statedDistance, r.inputToOutput);
  std::printf("  result: closed, manifold, oriented outward, no self-intersections (%.0f ms)\n",
              r.timingsMs.at("total"));
  return 0;
}

const RegisterVerb kRegister({"repair", "make a dirty segmentation closed and manifold", kUsage, run});

}  // namespace
}  // namespace app
