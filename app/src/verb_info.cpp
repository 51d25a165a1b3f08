// skullcut info MESH [--json]: counts, closedness, volume, area, edge lengths, angles.

#include <cstdio>

#include "cli.h"
#include "engine/default_data.h"
#include "engine/mesh_measures.h"

namespace app {
namespace {

const char* kUsage =
    "usage: skullcut info MESH [--json]\n"
    "  Prints what a mesh is: vertices, triangles, components, boundary_edges, non_manifold_edges,\n"
    "  closed, oriented, volume (mm^3), area (mm^2), min_edge, median_edge (mm), min_angle_deg, bbox (mm).\n"
    "  MESH     .stl .obj .ply .off .gltf .glb, or a named input: skull, phantom\n"
    "  --json   one JSON object on stdout instead of the table\n";

int run(const std::vector<std::string>& argv) {
  const Args args("info", argv, {}, {"--json"});
  const std::string input = args.positional(0, "MESH");
  if (args.positionals().size() > 1) throw UsageError("info: one MESH only");
  const engine::TriMesh mesh = engine::loadMeshInput(input);
  const engine::MeshInfo info = engine::meshInfo(mesh);
  if (args.flag("--json")) {
    std::printf("%s\n", engine::toJson(info).c_str());
    return 0;
  }
  std::printf("%s\n", input.c_str());
  std::printf("  vertices             %zu\n  triangles            %zu\n  components           %zu\n", info.vertices,
              info.triangles, info.components);
  std::printf("  boundary edges       %zu\n  non-manifold edges   %zu\n  non-manifold verts   %zu\n",
              info.boundaryEdges, info.nonManifoldEdges, info.nonManifoldVertices);
  std::printf("  degenerate triangles %zu\n  closed               %s\n  oriented             %s\n",
              info.degenerateTriangles, info.closed ? "yes" : "no", info.oriented ? "yes" : "no");
  std::printf("  volume               %.6g mm^3\n  area                 %.6g mm^2\n", info.volume, info.area);
  std::printf("  edge min/median/max  %.4g / %.4g / %.4g mm\n  min angle            %.3g deg\n", info.edges.min,
              info.edges.median, info.edges.max, info.minAngleDeg);
  const engine::Vec3 s = info.bbox.size();
  std::printf("  bbox                 %.1f x %.1f x %.1f mm\n", s.x, s.y, s.z);
  return 0;
}

const RegisterVerb kRegister({"info", "counts, closed, manifold, volume, area, edge lengths, angles", kUsage, run});

}  // namespace
}  // namespace app
