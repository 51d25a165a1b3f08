// skullcut info MESH|DICOM [--json]: what a mesh is (counts, closedness, volume, area, edge lengths, angles),
// or the series a DICOM folder, DICOMDIR or file holds and which one mesh would read.

#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "ct_input.h"
#include "engine/default_data.h"
#include "engine/dicom_series.h"
#include "engine/error.h"
#include "engine/mesh_measures.h"

namespace app {
namespace {

const char* kUsage =
    "usage: skullcut info MESH|DICOM [--json]\n"
    "  Prints what a mesh is: vertices, triangles, components, boundary_edges, non_manifold_edges,\n"
    "  closed, oriented, volume (mm^3), area (mm^2), min_edge, median_edge (mm), min_angle_deg, bbox (mm).\n"
    "  For DICOM (a folder, a DICOMDIR or a .dcm file) lists its series: number, UID, modality, description,\n"
    "  kernel, slice count, spacing (mm), size, orientation, localizers; and the one mesh reads without --series.\n"
    "  MESH     .stl .obj .ply .off .gltf .glb, or a named input: skull, phantom\n"
    "  --json   one JSON object on stdout instead of the table\n";

nlohmann::ordered_json seriesJson(const engine::DicomSeries& s) {
  return {{"number", s.number},
          {"uid", s.uid},
          {"modality", s.modality},
          {"description", s.description},
          {"kernel", s.kernel},
          {"image_type", s.imageType},
          {"slices", s.slices.size()},
          {"spacing", {s.spacingX, s.spacingY, s.sliceSpacing}},
          {"size", {s.columns, s.rows}},
          {"orientation", s.orientation},
          {"tilt_deg", s.tiltDeg},
          {"transfer_syntax", s.transferSyntax},
          {"localizer", s.isLocalizer() ? nlohmann::ordered_json(s.localizer) : nlohmann::ordered_json(nullptr)}};
}

int listSeries(const std::string& input, bool json) {
  const std::vector<engine::DicomSeries> all = engine::scanDicomSeries(input);
  std::string picked, refusal;
  size_t pickedIndex = all.size();
  try {
    const engine::DicomSeriesChoice choice = engine::chooseDicomSeries(all, "", input);
    picked = choice.reason;
    pickedIndex = choice.index;
  } catch (const engine::IoError& e) {
    refusal = e.what();
  }
  if (json) {
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const engine::DicomSeries& s : all) list.push_back(seriesJson(s));
    nlohmann::ordered_json out = {{"input", input}, {"series", list}};
    if (pickedIndex < all.size())
      out["picked"] = {{"number", all[pickedIndex].number}, {"uid", all[pickedIndex].uid}, {"reason", picked}};
    else
      out["picked"] = {{"error", refusal}};
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("%s: %zu series\n", input.c_str(), all.size());
  std::printf("  %-6s %-4s %-26s %-10s %6s  %-22s %-9s %-9s %s\n", "number", "mod", "description", "kernel", "slices",
              "spacing (mm)", "size", "orient", "uid");
  for (const engine::DicomSeries& s : all) {
    char spacing[64];
    if (s.orientation == "none")
      std::snprintf(spacing, sizeof spacing, "-");
    else if (s.slices.size() > 1 && s.orientation != "mixed")
      std::snprintf(spacing, sizeof spacing, "%.3g x %.3g x %.3g", s.spacingX, s.spacingY, s.sliceSpacing);
    else
      std::snprintf(spacing, sizeof spacing, "%.3g x %.3g", s.spacingX, s.spacingY);
    const std::string size = std::to_string(s.columns) + "x" + std::to_string(s.rows);
    std::printf("  %-6s %-4s %-26.26s %-10.10s %6zu  %-22s %-9s %-9s %s\n",
                s.number >= 0 ? std::to_string(s.number).c_str() : "-", s.modality.c_str(), s.description.c_str(),
                s.kernel.c_str(), s.slices.size(), spacing, size.c_str(), s.orientation.c_str(), s.uid.c_str());
    if (s.isLocalizer()) std::printf("         localizer: %s\n", s.localizer.c_str());
    if (s.tiltDeg > 0.01) std::printf("         gantry tilt %.3g degrees (resampled when read)\n", s.tiltDeg);
  }
  if (pickedIndex < all.size())
    std::printf("without --series, mesh reads %s\n", picked.c_str());
  else
    std::printf("without --series, nothing is read: %s\n", refusal.c_str());
  return 0;
}

int run(const std::vector<std::string>& argv) {
  const Args args("info", argv, {}, {"--json"});
  const std::string input = args.positional(0, "MESH");
  if (args.positionals().size() > 1) throw UsageError("info: one MESH only");
  if (isDicomInput(input)) return listSeries(input, args.flag("--json"));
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

const RegisterVerb kRegister({"info", "counts, closed, manifold, volume, area, edge lengths, angles; DICOM series",
                              kUsage, run});

}  // namespace
}  // namespace app
