// The CT input of mesh, the load step and the workbench: volume files, named inputs, DICOM series; the iso value.

#include "ct_input.h"

#include <cctype>
#include <cstdio>
#include <filesystem>

#include "engine/default_data.h"
#include "engine/dicom_volume.h"
#include "engine/error.h"
#include "engine/volume_io.h"
#include "engine/volume_threshold.h"

namespace app {

namespace fs = std::filesystem;

bool isDicomInput(const std::string& input) {
  std::error_code ec;
  if (!fs::exists(input, ec)) return false;
  std::string ext = fs::path(input).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  for (const char* volume : {".inr", ".gz", ".nrrd", ".nhdr", ".mha", ".mhd"})
    if (ext == volume) return false;
  return engine::isDicomPath(input);
}

CtInput loadCtInput(const std::string& input, const std::string& series) {
  CtInput out;
  if (!isDicomInput(input)) {
    if (!series.empty())
      throw engine::IoError(input, "a series is chosen in DICOM input only (a folder, a DICOMDIR, a .dcm file)");
    out.volume = engine::loadVolumeInput(input);
    return out;
  }
  engine::DicomVolume d = engine::readDicomVolume(input, series);
  out.volume = std::move(d.volume);
  out.notes.push_back("read " + d.reason);
  for (const std::string& w : d.warnings) out.notes.push_back("warning: " + w);
  return out;
}

IsoChoice chooseIso(const std::string& text, double number, const engine::Volume& volume) {
  if (text != "auto") return {number, ""};
  const engine::BoneThreshold t = engine::otsuBoneThreshold(volume);
  char line[240];
  std::snprintf(line, sizeof line,
                "iso auto: %.6g (Otsu: background | body at %.6g, soft tissue | bone at %.6g; tissue mean %.4g, bone "
                "mean %.4g, %zu bone voxels)",
                t.iso, t.background, t.iso, t.tissueMean, t.boneMean, t.boneVoxels);
  return {t.iso, line};
}

}  // namespace app
