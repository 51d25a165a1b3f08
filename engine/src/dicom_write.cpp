// Writing a DICOM CT series through GDCM, in any transfer syntax its codecs encode.

#include "engine/dicom_write.h"

#include <gdcmAttribute.h>
#include <gdcmDataElement.h>
#include <gdcmImage.h>
#include <gdcmImageChangeTransferSyntax.h>
#include <gdcmImageWriter.h>
#include <gdcmJPEG2000Codec.h>
#include <gdcmJPEGLSCodec.h>
#include <gdcmMediaStorage.h>
#include <gdcmUIDGenerator.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <numeric>
#include <random>
#include <string>
#include <system_error>
#include <vector>

#include "engine/error.h"
#include "engine/volume_io.h"
#include "gdcm_quiet.h"

namespace engine {
namespace {

namespace fs = std::filesystem;

using detail::quietGdcm;

template <uint16_t Group, uint16_t Element, class T>
void put(gdcm::DataSet& ds, const T& value) {
  gdcm::Attribute<Group, Element> a;
  a.SetValue(value);
  ds.Replace(a.GetAsDataElement());
}

void putString(gdcm::DataSet& ds, uint16_t group, uint16_t element, const std::string& value) {
  if (value.empty()) return;
  gdcm::DataElement de(gdcm::Tag(group, element));
  std::string padded = value;
  if (padded.size() % 2) padded += ' ';
  de.SetByteValue(padded.data(), uint32_t(padded.size()));
  ds.Replace(de);
}

gdcm::TransferSyntax::TSType gdcmSyntax(DicomTransferSyntax s) {
  switch (s) {
    case DicomTransferSyntax::ExplicitLittle:
      return gdcm::TransferSyntax::ExplicitVRLittleEndian;
    case DicomTransferSyntax::ImplicitLittle:
      return gdcm::TransferSyntax::ImplicitVRLittleEndian;
    case DicomTransferSyntax::ExplicitBig:
      return gdcm::TransferSyntax::ExplicitVRBigEndian;
    case DicomTransferSyntax::Rle:
      return gdcm::TransferSyntax::RLELossless;
    case DicomTransferSyntax::JpegLossless:
      return gdcm::TransferSyntax::JPEGLosslessProcess14_1;
    case DicomTransferSyntax::JpegLsLossless:
      return gdcm::TransferSyntax::JPEGLSLossless;
    case DicomTransferSyntax::JpegLsNearLossless:
      return gdcm::TransferSyntax::JPEGLSNearLossless;
    case DicomTransferSyntax::Jpeg2000Lossless:
      return gdcm::TransferSyntax::JPEG2000Lossless;
    case DicomTransferSyntax::Jpeg2000:
      return gdcm::TransferSyntax::JPEG2000;
  }
  return gdcm::TransferSyntax::ExplicitVRLittleEndian;
}

// GDCM's filter and codecs for one slice; they live until the slice is written.
struct Encoder {
  gdcm::ImageChangeTransferSyntax change;
  gdcm::JPEGLSCodec jpegLs;
  gdcm::JPEG2000Codec jpeg2000;
};

// Encodes image in the options' transfer syntax (GDCM's codecs; uncompressed images pass unchanged).
void encode(gdcm::ImageWriter& writer, const gdcm::Image& image, const DicomWriteOptions& o, const std::string& path,
            Encoder& e) {
  if (o.syntax == DicomTransferSyntax::ExplicitLittle) return;
  gdcm::ImageChangeTransferSyntax& change = e.change;
  change.SetTransferSyntax(gdcm::TransferSyntax(gdcmSyntax(o.syntax)));
  change.SetInput(image);
  gdcm::JPEGLSCodec& jpegLs = e.jpegLs;
  gdcm::JPEG2000Codec& jpeg2000 = e.jpeg2000;
  if (o.syntax == DicomTransferSyntax::JpegLsNearLossless) {
    jpegLs.SetLossless(false);
    jpegLs.SetLossyError(o.nearLosslessError);
    change.SetUserCodec(&jpegLs);
  } else if (o.syntax == DicomTransferSyntax::Jpeg2000) {
    jpeg2000.SetRate(0, o.jpeg2000Rate);
    jpeg2000.SetReversible(false);
    change.SetUserCodec(&jpeg2000);
  }
  if (!change.Change()) throw IoError(path, "GDCM could not encode the slice in the requested transfer syntax");
  writer.SetImage(change.GetOutput());
}

}  // namespace

void writeDicomSeries(const Volume& v, const std::string& folder, double rescaleSlope, double rescaleIntercept) {
  DicomWriteOptions options;
  options.rescaleSlope = rescaleSlope;
  options.rescaleIntercept = rescaleIntercept;
  writeDicomSeries(v, folder, options);
}

void writeDicomSeries(const Volume& v, const std::string& folder, const DicomWriteOptions& o) {
  quietGdcm();
  const double rescaleSlope = o.rescaleSlope, rescaleIntercept = o.rescaleIntercept;
  if (v.nx <= 0 || v.ny <= 0 || v.nz <= 0 || v.values.size() != v.nVoxels()) {
    throw IoError(folder, "cannot write an empty or inconsistent volume");
  }
  if (v.nx > 65535 || v.ny > 65535) throw IoError(folder, "slices larger than 65535 pixels cannot be written");
  if (!std::isfinite(rescaleSlope) || rescaleSlope <= 0.0 || !std::isfinite(rescaleIntercept)) {
    throw IoError(folder, "RescaleSlope must be positive and RescaleIntercept finite");
  }
  if (!o.slicePositions.empty() && o.slicePositions.size() != size_t(v.nz))
    throw IoError(folder, "slicePositions must give one position per slice");
  // Quantise everything first, so that a value out of range writes nothing.
  std::vector<int16_t> stored(v.values.size());
  for (size_t i = 0; i < v.values.size(); ++i) {
    double s = std::round((double(v.values[i]) - rescaleIntercept) / rescaleSlope);
    if (!std::isfinite(s) || s < -32768.0 || s > 32767.0) {
      throw IoError(folder, "value " + std::to_string(v.values[i]) + " does not fit int16 with RescaleSlope " +
                                std::to_string(rescaleSlope) + " and RescaleIntercept " +
                                std::to_string(rescaleIntercept));
    }
    stored[i] = int16_t(s);
  }
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw IoError(folder, "cannot create the folder: " + ec.message());

  gdcm::UIDGenerator uids;
  const std::string study = o.studyUid.empty() ? std::string(uids.Generate()) : o.studyUid;
  const std::string series = o.seriesUid.empty() ? std::string(uids.Generate()) : o.seriesUid;
  const std::string frameOfReference = uids.Generate();
  // InstanceNumber (and so the file name) is a fixed permutation of the slice order.
  std::vector<int> instance(size_t(v.nz));
  std::iota(instance.begin(), instance.end(), 1);
  std::shuffle(instance.begin(), instance.end(), std::mt19937(20240607u));

  const size_t perSlice = size_t(v.nx) * size_t(v.ny);
  const gdcm::MediaStorage ct(gdcm::MediaStorage::CTImageStorage);
  for (int k = 0; k < v.nz; ++k) {
    gdcm::ImageWriter writer;
    gdcm::Image& image = writer.GetImage();
    image.SetNumberOfDimensions(2);
    image.SetDimension(0, unsigned(v.nx));
    image.SetDimension(1, unsigned(v.ny));
    image.SetPixelFormat(gdcm::PixelFormat::INT16);
    image.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
    image.SetSpacing(0, v.spacing.x);
    image.SetSpacing(1, v.spacing.y);
    image.SetSpacing(2, v.spacing.z);
    const Vec3 p = o.slicePositions.empty() ? v.position(0, 0, k) : o.slicePositions[size_t(k)];
    // Per index: SetOrigin(const double*) copies only as many values as the image has dimensions (2).
    image.SetOrigin(0, p.x);
    image.SetOrigin(1, p.y);
    image.SetOrigin(2, p.z);
    const double cosines[6] = {o.rowCosine.x,    o.rowCosine.y,    o.rowCosine.z,
                               o.columnCosine.x, o.columnCosine.y, o.columnCosine.z};
    image.SetDirectionCosines(cosines);
    image.SetSlope(rescaleSlope);
    image.SetIntercept(rescaleIntercept);
    gdcm::DataElement pixels(gdcm::Tag(0x7fe0, 0x0010));
    pixels.SetByteValue(reinterpret_cast<const char*>(stored.data() + perSlice * size_t(k)),
                        uint32_t(perSlice * sizeof(int16_t)));
    image.SetDataElement(pixels);
    image.SetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);  // GDCM's default would be implicit

    char name[300];
    std::snprintf(name, sizeof(name), "%s_%05d.dcm", o.fileStem.c_str(), instance[size_t(k)]);
    const std::string path = (fs::path(folder) / name).string();
    Encoder encoder;
    encode(writer, image, o, path, encoder);

    gdcm::DataSet& ds = writer.GetFile().GetDataSet();
    gdcm::DataElement sopClass(gdcm::Tag(0x0008, 0x0016));
    const char* sopClassUid = gdcm::MediaStorage::GetMSString(ct);
    sopClass.SetByteValue(sopClassUid, uint32_t(std::strlen(sopClassUid)));
    ds.Replace(sopClass);
    put<0x0008, 0x0018>(ds, uids.Generate());
    putString(ds, 0x0008, 0x0060, o.modality);
    putString(ds, 0x0008, 0x0008, o.imageType);
    putString(ds, 0x0008, 0x103e, o.description);
    putString(ds, 0x0018, 0x1210, o.kernel);
    put<0x0010, 0x0010>(ds, "skullcut^volume");
    put<0x0010, 0x0020>(ds, "skullcut");
    put<0x0020, 0x000d>(ds, study.c_str());
    put<0x0020, 0x000e>(ds, series.c_str());
    put<0x0020, 0x0052>(ds, frameOfReference.c_str());
    put<0x0020, 0x0011>(ds, o.seriesNumber);
    put<0x0020, 0x0013>(ds, instance[size_t(k)]);
    put<0x0018, 0x0050>(ds, v.spacing.z);
    put<0x0028, 0x1054>(ds, "HU");

    writer.SetFileName(path.c_str());
    if (!writer.Write()) throw IoError(path, "GDCM could not write the slice");
  }
}

}  // namespace engine
