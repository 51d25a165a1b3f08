#pragma once
// The series a hospital's DICOM export holds (a folder, searched recursively, a DICOMDIR, or one file),
// described from the headers alone, and the choice of the series to mesh: the one asked for by number or
// UID, or else the CT series best for bone. Localizers (scouts) are never picked.
//
// A folder from a CD or a PACS holds several series: a scout, bone and soft-tissue reconstructions of one
// acquisition, perhaps a dental cone-beam CT. scanDicomSeries lists them; chooseDicomSeries says which
// one is read and why, in words a surgeon can check against the scanner's protocol.

#include <string>
#include <vector>

#include "engine/dicom_file.h"

namespace engine {

struct DicomSeries {
  std::string uid;  // SeriesInstanceUID ("" when the files have none)
  int number = -1;  // SeriesNumber, -1 when absent
  std::string modality, description, kernel, imageType, transferSyntax;  // of the first slice
  std::vector<DicomHeader> slices;  // sorted along the slice normal (file order when without geometry)
  unsigned columns = 0, rows = 0;   // of the first slice
  bool mixedSizes = false, mixedOrientations = false;
  double spacingX = 0.0, spacingY = 0.0;  // mm between columns, rows (0 without geometry)
  double sliceSpacing = 0.0;              // median distance between consecutive slice planes, mm (0 for one slice)
  double tiltDeg = 0.0;                   // angle between the slice-to-slice step and the slice normal (gantry tilt)
  std::string orientation;                // axial, coronal, sagittal, oblique, mixed, or none (no geometry)
  std::string localizer;                  // why it is a localizer ("" when it is not): never picked automatically

  bool isLocalizer() const { return !localizer.empty(); }
  // "series 3 (CT, 'Head 1.0 H70h', kernel H70h)": how messages name it.
  std::string label() const;
};

// The series of path: a DICOMDIR file, a folder with a DICOMDIR (its records are followed), any other
// folder (every file in it and its subfolders, 8 levels deep at most), or a single DICOM file. Files that
// are not DICOM images are skipped. Series come sorted by SeriesNumber, then UID. Throws IoError when the
// path cannot be listed or holds no DICOM image.
std::vector<DicomSeries> scanDicomSeries(const std::string& path);

struct DicomSeriesChoice {
  size_t index = 0;    // into the scanned series
  std::string reason;  // one line: which series and why ("asked for", or the ranking and who lost)
};

// Picks a series. selector: a SeriesNumber ("3"), a SeriesInstanceUID, or "" for the automatic choice:
// among the series that are not localizers, CT before any other modality, then axial, then the most
// slices, then the thinnest slice spacing, then a bone kernel over a soft-tissue one (by ConvolutionKernel,
// or by SeriesDescription when the kernel says neither), then the lowest number. Throws IoError(name, ...) when the selector matches nothing (listing what there is), when a
// number names several series (give the UID), or when there is nothing but localizers.
DicomSeriesChoice chooseDicomSeries(const std::vector<DicomSeries>& series, const std::string& selector,
                                    const std::string& name);

// +1 for a kernel or description that names a sharp (bone) reconstruction, -1 for a soft-tissue one, 0
// when it says neither: BONE, SHARP, EDGE, DETAIL, LUNG, H60-H90/B60-B90 against SOFT, STANDARD, BRAIN,
// SMOOTH, H10-H49/B10-B49 (the Siemens-style names, with an optional r or f after the letter).
int boneKernelScore(const std::string& kernelOrDescription);

}  // namespace engine
