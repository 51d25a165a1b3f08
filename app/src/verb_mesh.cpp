// skullcut mesh VOLUME --iso V|auto [--series N|UID] -o OUT: a CT volume to a closed bone mesh.

#include <cstdio>
#include <filesystem>

#include "cli.h"
#include "ct_input.h"
#include "engine/default_data.h"
#include "engine/error.h"
#include "engine/isosurface.h"
#include "engine/mesh_decimate.h"
#include "engine/mesh_io.h"
#include "engine/mesh_measures.h"
#include "engine/mesh_smooth.h"
#include "engine/mesh_topology.h"

namespace app {
namespace {

const char* kUsage =
    "usage: skullcut mesh VOLUME --iso V|auto -o OUT [options]\n"
    "  Extracts the bone surface {value >= V} of a CT volume as a closed, manifold, outward mesh in mm.\n"
    "  VOLUME   .inr, .inr.gz, .nrrd, .nhdr, .mha, .mhd, DICOM (values in HU): a folder (with its\n"
    "           subfolders), a DICOMDIR or a .dcm file; or a named input: skull-ct (iso 2.9 by default),\n"
    "           phantom (iso 0 by default)\n"
    "  --iso V          iso value in the volume's units (HU for DICOM; bone is about 300 to 400 HU);\n"
    "                   auto: Otsu's threshold between soft tissue and bone, from the histogram (cone-beam CT)\n"
    "  --series N|UID   the DICOM series to read, by SeriesNumber or SeriesInstanceUID (skullcut info FOLDER\n"
    "                   lists them); default: the CT series best for bone (axial, most slices, thinnest,\n"
    "                   bone kernel), never a localizer; the choice and its reasons are printed\n"
    "  -o OUT           output mesh; its extension picks the format (stl ply obj off gltf glb)\n"
    "  --format F       stl | stl-ascii | ply | ply-ascii | obj | off | gltf | glb (overrides the extension)\n"
    "  --upsample N     resample the volume N times finer (trilinear) before meshing; default 1\n"
    "  --smooth N       N Taubin lambda|mu iterations (no shrinkage); default 0\n"
    "  --decimate N     decimate to at most N triangles, keeping the mesh closed; default off\n"
    "  --threads N      threads for the isosurface; default 2\n";

int run(const std::vector<std::string>& argv) {
  const Args args("mesh", argv,
                  {"--iso", "-o", "--format", "--upsample", "--smooth", "--decimate", "--threads", "--series"}, {});
  const std::string input = args.positional(0, "VOLUME");
  if (args.positionals().size() > 1) throw UsageError("mesh: one VOLUME only, got '" + args.positionals()[1] + "' too");
  const std::string out = args.required("-o");
  const engine::MeshFormat format =
      args.value("--format") ? engine::parseMeshFormat(*args.value("--format")) : engine::meshFormatFromPath(out);
  const std::string isoText = args.value("--iso").value_or("");
  const bool isoAuto = isoText == "auto";  // found from the histogram once the volume is read
  double iso = 0.0;
  if (args.value("--iso")) {
    if (!isoAuto) iso = args.number("--iso", 0.0);
  } else if (input == "skull-ct" && !std::filesystem::exists(input)) {
    iso = engine::kDefaultSkullIso;
  } else if (input == "phantom" && !std::filesystem::exists(input)) {
    iso = 0.0;
  } else {
    throw UsageError("mesh: --iso is required for " + input + " (a value in its units, or auto)");
  }
  const int upsample = args.integer("--upsample", 1), smooth = args.integer("--smooth", 0);
  const int threads = args.integer("--threads", 2);
  const int decimateTo = args.integer("--decimate", 0);
  if (upsample < 1 || upsample > 16) throw UsageError("mesh: --upsample wants 1 to 16");
  if (smooth < 0 || smooth > 1000) throw UsageError("mesh: --smooth wants 0 to 1000");
  if (threads < 1 || threads > 64) throw UsageError("mesh: --threads wants 1 to 64");
  if (decimateTo < 0) throw UsageError("mesh: --decimate wants a triangle count");

  Stopwatch clock;
  progress("mesh", "reading " + input);
  CtInput ct = loadCtInput(input, args.value("--series").value_or(""));
  engine::Volume volume = std::move(ct.volume);
  for (const std::string& note : ct.notes) progress("mesh", note);
  char line[256];
  std::snprintf(line, sizeof line, "%dx%dx%d voxels of %.3gx%.3gx%.3g mm (%.0f ms)", volume.nx, volume.ny, volume.nz,
                volume.spacing.x, volume.spacing.y, volume.spacing.z, clock.ms());
  progress("mesh", line);
  if (isoAuto) {
    const IsoChoice choice = chooseIso(isoText, iso, volume);
    iso = choice.iso;
    progress("mesh", choice.note);
  }
  if (upsample > 1) {
    clock.restart();
    volume = engine::resampleTrilinear(volume, (volume.nx - 1) * upsample + 1, (volume.ny - 1) * upsample + 1,
                                       (volume.nz - 1) * upsample + 1);
    std::snprintf(line, sizeof line, "upsampled to %dx%dx%d (%.0f ms)", volume.nx, volume.ny, volume.nz, clock.ms());
    progress("mesh", line);
  }
  clock.restart();
  engine::TriMesh mesh = engine::extractIsosurface(volume, {iso, threads});
  std::snprintf(line, sizeof line, "isosurface at %g: %zu triangles (%.0f ms)", iso, mesh.nTriangles(), clock.ms());
  progress("mesh", line);
  if (mesh.empty())
    throw engine::GeometryError("no voxel reaches iso value " + std::to_string(iso) + ": nothing to mesh");
  if (smooth > 0) {
    clock.restart();
    engine::smoothTaubin(mesh, {smooth});
    std::snprintf(line, sizeof line, "Taubin smoothing, %d iterations (%.0f ms)", smooth, clock.ms());
    progress("mesh", line);
  }
  if (decimateTo > 0 && size_t(decimateTo) < mesh.nTriangles()) {
    clock.restart();
    const engine::DecimateResult r = engine::decimate(mesh, {.targetTriangles = size_t(decimateTo)});
    std::snprintf(line, sizeof line, "decimated to %zu triangles, max quadric error %.3g mm (%.0f ms)",
                  r.trianglesAfter, r.maxQuadricError, clock.ms());
    progress("mesh", line);
  }
  const engine::MeshAdjacency adjacency(mesh);
  if (!adjacency.isClosed() || !adjacency.isManifold() || !adjacency.isConsistentlyOriented())
    throw engine::GeometryError("the mesh came out open or non-manifold; this is a bug in skullcut, please report it");
  clock.restart();
  engine::writeMesh(mesh, out, format);
  std::snprintf(line, sizeof line, "wrote %s: %zu vertices, %zu triangles, closed, %.6g mm^3 (%.0f ms)", out.c_str(),
                mesh.nVertices(), mesh.nTriangles(), engine::signedVolume(mesh), clock.ms());
  progress("mesh", line);
  return 0;
}

const RegisterVerb kRegister({"mesh", "CT volume to a closed bone mesh", kUsage, run});

}  // namespace
}  // namespace app
