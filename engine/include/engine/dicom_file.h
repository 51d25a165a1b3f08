#pragma once
// One DICOM file as a CT series sees it: the header fields that group, order and place a slice, and its
// pixels decoded through GDCM's codecs (every transfer syntax GDCM reads: implicit and explicit VR, big
// endian, deflate, RLE, JPEG baseline/extended/lossless, JPEG-LS, JPEG 2000) and rescaled to the
// modality's units (Hounsfield units for CT). GDCM stays inside dicom_file.cpp and dicom_write.cpp.
//
// Sections: the header / the pixels / DICOMDIR.

#include <optional>
#include <string>
#include <vector>

#include "engine/mesh.h"

namespace engine {

// === The header

struct DicomHeader {
  std::string file;            // the path as given
  std::string seriesUid;       // SeriesInstanceUID (0020,000E)
  int seriesNumber = -1;       // SeriesNumber (0020,0011); -1 when absent
  int instanceNumber = -1;     // InstanceNumber (0020,0013); -1 when absent
  std::string modality;        // CT, MR, CR... (0008,0060)
  std::string description;     // SeriesDescription (0008,103E)
  std::string kernel;          // ConvolutionKernel (0018,1210), values joined by '\'
  std::string imageType;       // ImageType (0008,0008), values joined by '\', e.g. ORIGINAL\PRIMARY\AXIAL
  std::string transferSyntax;  // its name, e.g. "JPEG 2000 Image Compression (Lossless Only)"
  unsigned columns = 0, rows = 0, frames = 1, samplesPerPixel = 1;
  bool hasGeometry = false;               // ImagePositionPatient, ImageOrientationPatient and PixelSpacing all present
  Vec3 position{0.0};                     // ImagePositionPatient: centre of the first pixel, mm
  Vec3 rowCosine{1, 0, 0};                // direction of increasing column index
  Vec3 columnCosine{0, 1, 0};             // direction of increasing row index
  double spacingX = 1.0, spacingY = 1.0;  // mm between columns, between rows (PixelSpacing)
  double thickness = 0.0;                 // SliceThickness, mm (0 when absent)
  double gantryTiltDeg = 0.0;  // GantryDetectorTilt as written (informative; the geometry comes from the positions)

  bool isLocalizer() const;  // ImageType holds LOCALIZER (a scout, topogram, surview)
  Vec3 normal() const;       // rowCosine x columnCosine
};

// Reads the header of file (not its pixels). nullopt for a file that is not a DICOM image: not DICOM at
// all, a DICOMDIR, a report or another object without Rows and Columns. Never throws for such a file.
std::optional<DicomHeader> readDicomHeader(const std::string& file);

// === The pixels

// Decodes the pixels of a single-frame greyscale image, row by row (columns fastest), as
// stored * RescaleSlope + RescaleIntercept. Bits above BitsStored are ignored and signed values are sign
// extended from BitsStored, as the standard says. Throws IoError naming the file: several frames, colour,
// a codec that fails, pixel data shorter than the image.
std::vector<float> readDicomPixels(const std::string& file);

// === DICOMDIR

// The image files a DICOMDIR lists (its IMAGE records' ReferencedFileID), as paths beside the DICOMDIR,
// in the order of the records. Throws IoError when the file is not a readable DICOMDIR.
std::vector<std::string> readDicomDir(const std::string& dicomdir);

// True when path is a file whose DICOM header says it is a DICOMDIR (Media Storage Directory Storage).
bool isDicomDir(const std::string& path);

}  // namespace engine
