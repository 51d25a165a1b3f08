#pragma once
// The CT a verb or a plan's load step meshes: a named volume, a volume file, or a DICOM folder, DICOMDIR
// or file with the series to read; and its iso value, a number or "auto" (Otsu's bone threshold, for
// cone-beam CT whose grey values are not Hounsfield units).

#include <string>
#include <vector>

#include "engine/volume.h"

namespace app {

struct CtInput {
  engine::Volume volume;
  std::vector<std::string> notes;  // one line each: the series read and why, what was repaired
};

// Reads input. series: a DICOM SeriesNumber or SeriesInstanceUID, "" to pick the bone CT series (see
// engine/dicom_series.h); a series for an input that is not DICOM throws engine::IoError.
CtInput loadCtInput(const std::string& input, const std::string& series);

struct IsoChoice {
  double iso = 0.0;
  std::string note;  // for "auto": the threshold and how it was found; "" for a number given
};

// "auto": Otsu's bone threshold of volume (engine/volume_threshold.h); otherwise iso itself.
IsoChoice chooseIso(const std::string& text, double number, const engine::Volume& volume);

// Whether input names DICOM (a folder, a DICOMDIR, a .dcm file, a file with the DICOM preamble) rather than a
// volume file or a named input.
bool isDicomInput(const std::string& input);

}  // namespace app
