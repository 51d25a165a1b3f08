// skullcut check MESH [--json]: what is wrong with a mesh, in words, and which tools can work on it.

#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "cut/mesh_check.h"
#include "engine/default_data.h"

namespace app {
namespace {

const char* kUsage =
    "usage: skullcut check MESH [--json]\n"
    "  Says what is wrong with a mesh, where (a count and a bounding box per problem, mm) and which\n"
    "  tools can work on it: plane cut as a solid or as a surface, contour cut, haptics, 3D printing.\n"
    "  Looks for open borders (small holes, large openings), non-manifold edges and vertices,\n"
    "  inconsistent or inward orientation, duplicate and degenerate triangles, unwelded vertices,\n"
    "  tiny islands and self-intersections. `skullcut repair` fixes them.\n"
    "  MESH     .stl .obj .ply .off .gltf .glb, or a named input: skull, phantom\n"
    "  --json   one JSON object on stdout: problems [{kind, count, at_least, bbox, words}], tools, ms\n"
    "  Exit 0 whether or not the mesh has problems; 1 when it cannot be read.\n";

nlohmann::ordered_json boxJson(const engine::Aabb& b) {
  if (b.empty()) return nullptr;
  return {{"min", {b.lo.x, b.lo.y, b.lo.z}}, {"max", {b.hi.x, b.hi.y, b.hi.z}}};
}

std::string boxWords(const engine::Aabb& b) {
  char line[200];
  std::snprintf(line, sizeof line, "(%.4g, %.4g, %.4g) to (%.4g, %.4g, %.4g) mm", b.lo.x, b.lo.y, b.lo.z, b.hi.x,
                b.hi.y, b.hi.z);
  return line;
}

int run(const std::vector<std::string>& argv) {
  const Args args("check", argv, {}, {"--json"});
  const std::string input = args.positional(0, "MESH");
  if (args.positionals().size() > 1) throw UsageError("check: one MESH only");
  const engine::TriMesh mesh = engine::loadMeshInput(input);
  const cut::MeshDiagnosis d = cut::checkMesh(mesh);
  if (args.flag("--json")) {
    nlohmann::ordered_json j;
    j["input"] = input;
    j["vertices"] = d.vertices;
    j["triangles"] = d.triangles;
    j["components"] = d.components;
    j["bbox"] = boxJson(d.bbox);
    j["clean"] = d.clean();
    j["problems"] = nlohmann::ordered_json::array();
    for (const cut::MeshProblem& p : d.problems)
      j["problems"].push_back({{"kind", cut::problemKindName(p.kind)},
                               {"count", p.count},
                               {"at_least", p.atLeast},
                               {"bbox", boxJson(p.bbox)},
                               {"words", p.words}});
    nlohmann::ordered_json tools;
    for (const cut::ToolVerdict& v : d.tools)
      tools[cut::toolName(v.tool)] = {{"usable", v.usable}, {"reason", v.reason}};
    j["tools"] = tools;
    j["ms"] = d.ms;
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("%s: %zu vertices, %zu triangles, %zu part%s\n", input.c_str(), d.vertices, d.triangles, d.components,
              d.components == 1 ? "" : "s");
  if (d.clean()) {
    std::printf("  no problems found: closed, manifold, oriented outward, no self-intersections\n");
  } else {
    std::printf("  %zu problem%s:\n", d.problems.size(), d.problems.size() == 1 ? "" : "s");
    for (const cut::MeshProblem& p : d.problems) {
      std::printf("  - %s\n", p.words.c_str());
      if (!p.bbox.empty()) std::printf("    where: %s\n", boxWords(p.bbox).c_str());
    }
  }
  const char* labels[] = {"plane cut (solid)  ", "plane cut (surface)", "contour cut        ", "haptics            ",
                          "3D printing        "};
  std::printf("  tools:\n");
  for (const cut::ToolVerdict& v : d.tools)
    std::printf("    %s %s%s\n", labels[size_t(v.tool)], v.usable ? "yes" : "no: ", v.reason.c_str());
  if (!d.clean()) std::printf("  `skullcut repair %s -o OUT` makes it closed and manifold\n", input.c_str());
  return 0;
}

const RegisterVerb kRegister({"check", "what is wrong with a mesh, in words, and which tools can work on it", kUsage,
                              run});

}  // namespace
}  // namespace app
