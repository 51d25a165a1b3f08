#pragma once
// Reading one series of a DICOM folder, DICOMDIR or file as a Volume in patient space (mm, values in the
// modality's units: Hounsfield units for CT), saying which series was read, why, and what was repaired
// (interpolated missing slices, a removed gantry tilt). See dicom_series.h for the choice and
// slice_stack.h for the geometry.

#include <string>
#include <vector>

#include "engine/dicom_series.h"
#include "engine/volume.h"

namespace engine {

struct DicomVolume {
  Volume volume;
  DicomSeries series;                 // the series read
  std::string reason;                 // why it was picked (chooseDicomSeries)
  std::vector<std::string> warnings;  // one line each: interpolated gaps, the tilt removed
};

// Reads the series selector names ("" picks automatically; see chooseDicomSeries) from path (a folder, a
// DICOMDIR, or one DICOM file). Throws IoError naming the path or the slice: nothing readable, a series of
// mixed sizes or orientations, slices without position, a refused gap, a pixel codec failure.
DicomVolume readDicomVolume(const std::string& path, const std::string& selector = "");

// True for a path readDicomVolume may read: a folder, a DICOMDIR, a .dcm file, or a file that starts with
// the DICOM preamble ("DICM" at byte 128).
bool isDicomPath(const std::string& path);

}  // namespace engine
