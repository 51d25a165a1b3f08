#pragma once
// Writing a volume as a DICOM CT series through GDCM, in any transfer syntax GDCM encodes, with the
// series fields a hospital export carries (number, description, kernel, ImageType) and, for phantoms of
// scanner quirks, slices placed anywhere (a tilted gantry, a missing slice). The tests build their
// multi-series, compressed and tilted folders with it; readDicomVolume reads them back.

#include <string>
#include <vector>

#include "engine/volume.h"

namespace engine {

enum class DicomTransferSyntax {
  ExplicitLittle,      // 1.2.840.10008.1.2.1, uncompressed (the default)
  ImplicitLittle,      // 1.2.840.10008.1.2
  ExplicitBig,         // 1.2.840.10008.1.2.2 (retired, still found on old CDs)
  Rle,                 // RLE Lossless
  JpegLossless,        // JPEG Lossless, process 14 selection value 1
  JpegLsLossless,      // JPEG-LS Lossless
  JpegLsNearLossless,  // JPEG-LS near-lossless: every stored value within nearLosslessError
  Jpeg2000Lossless,    // JPEG 2000 reversible
  Jpeg2000,            // JPEG 2000 irreversible, at jpeg2000Rate
};

struct DicomWriteOptions {
  // Stored values s = round((value - rescaleIntercept) / rescaleSlope), as int16.
  double rescaleSlope = 1.0;
  double rescaleIntercept = -1024.0;
  DicomTransferSyntax syntax = DicomTransferSyntax::ExplicitLittle;
  int nearLosslessError = 2;   // JPEG-LS near-lossless: the largest error of a stored value
  double jpeg2000Rate = 10.0;  // JPEG 2000 irreversible: compression ratio
  int seriesNumber = 1;
  std::string description;  // SeriesDescription
  std::string kernel;       // ConvolutionKernel
  std::string imageType = "ORIGINAL\\PRIMARY\\AXIAL";
  std::string modality = "CT";
  std::string studyUid;            // "" for a new one
  std::string seriesUid;           // "" for a new one
  std::string fileStem = "slice";  // files are STEM_NNNNN.dcm, NNNNN the InstanceNumber
  // Where slice k's first pixel lies (mm) and where rows and columns run; empty: v.position(0, 0, k) and
  // the identity orientation. Lets a phantom be sampled as a tilted gantry or a gappy series would be.
  std::vector<Vec3> slicePositions;
  Vec3 rowCosine{1, 0, 0}, columnCosine{0, 1, 0};
};

// Writes one file per slice k of v into folder (created if needed). InstanceNumber and file names are a
// fixed shuffle of the slice order (a reader must sort by position). Quantises every value first, so a value
// that does not fit int16 writes nothing. Throws IoError for that, for slope <= 0, for slicePositions of the
// wrong count, for a codec that fails, or when a file cannot be written.
void writeDicomSeries(const Volume& v, const std::string& folder, const DicomWriteOptions& options);

}  // namespace engine
