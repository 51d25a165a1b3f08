// DICOM CT series through GDCM: the only translation unit that includes GDCM headers.

#include <gdcmAttribute.h>
#include <gdcmDataElement.h>
#include <gdcmImage.h>
#include <gdcmImageReader.h>
#include <gdcmImageWriter.h>
#include <gdcmMediaStorage.h>
#include <gdcmTrace.h>
#include <gdcmUIDGenerator.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <numeric>
#include <random>
#include <string>
#include <system_error>
#include <vector>

#include "engine/error.h"
#include "engine/volume_io.h"

namespace engine {
namespace {

namespace fs = std::filesystem;

// Consecutive slices whose offset differs from the mean step by less than this fraction of it are uniform.
constexpr double kSliceGapTolerance = 0.01;

struct Slice {
  std::string file;  // file name within the folder, for messages
  std::string series;
  unsigned columns = 0, rows = 0;
  Vec3 position{0.0};       // ImagePositionPatient, mm
  Vec3 rowCosine{1, 0, 0};  // direction of increasing column index
  Vec3 columnCosine{0, 1, 0};
  double spacingX = 1.0, spacingY = 1.0;  // mm between columns, between rows
  std::vector<float> values;              // Hounsfield units, row by row
  double along = 0.0;                     // position projected on the slice normal
  double thickness = 0.0;                 // SliceThickness, mm (0 when absent)
};

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  size_t start = s.find_first_not_of(' ');
  return start == std::string::npos ? std::string() : s.substr(start);
}

std::string stringValue(const gdcm::DataSet& ds, const gdcm::Tag& tag) {
  if (!ds.FindDataElement(tag)) return {};
  const gdcm::DataElement& de = ds.GetDataElement(tag);
  const gdcm::ByteValue* bv = de.GetByteValue();
  if (!bv || bv->GetLength() == 0) return {};
  return trimmed(std::string(bv->GetPointer(), bv->GetLength()));
}

template <class T>
void rescaleTyped(const char* src, size_t n, double slope, double intercept, float* dst) {
  for (size_t i = 0; i < n; ++i) {
    T x;
    std::memcpy(&x, src + i * sizeof(T), sizeof(T));
    dst[i] = static_cast<float>(double(x) * slope + intercept);
  }
}

double length(const Vec3& v) { return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }

Vec3 cross(const Vec3& a, const Vec3& b) {
  return Vec3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}

double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// Reads one file as a CT slice; false for a file that is not a DICOM image (it is skipped). Throws
// IoError for an image that is one but cannot be used (multi-frame, colour, no position).
bool readSlice(const std::string& folder, const fs::path& path, Slice& slice) {
  gdcm::ImageReader reader;
  reader.SetFileName(path.string().c_str());
  if (!reader.Read()) return false;
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  if (!ds.FindDataElement(gdcm::Tag(0x7fe0, 0x0010))) return false;  // no pixel data: DICOMDIR, report...
  const gdcm::Image& image = reader.GetImage();
  slice.file = path.filename().string();
  const std::string where = "slice " + slice.file + ": ";
  if (image.GetNumberOfDimensions() == 3 && image.GetDimension(2) > 1) {
    throw IoError(folder, where + "multi-frame images are not read (give a folder of single-frame slices)");
  }
  const gdcm::PixelFormat& pf = image.GetPixelFormat();
  if (pf.GetSamplesPerPixel() != 1) throw IoError(folder, where + "not a greyscale image");
  if (!ds.FindDataElement(gdcm::Tag(0x0020, 0x0032))) throw IoError(folder, where + "no ImagePositionPatient");
  if (!ds.FindDataElement(gdcm::Tag(0x0020, 0x0037))) throw IoError(folder, where + "no ImageOrientationPatient");
  if (!ds.FindDataElement(gdcm::Tag(0x0028, 0x0030))) throw IoError(folder, where + "no PixelSpacing");
  slice.series = stringValue(ds, gdcm::Tag(0x0020, 0x000e));
  slice.thickness = std::atof(stringValue(ds, gdcm::Tag(0x0018, 0x0050)).c_str());
  slice.columns = image.GetDimension(0);
  slice.rows = image.GetDimension(1);
  if (slice.columns == 0 || slice.rows == 0) throw IoError(folder, where + "empty image");
  const double* o = image.GetOrigin();
  const double* c = image.GetDirectionCosines();
  slice.position = Vec3(o[0], o[1], o[2]);
  slice.rowCosine = Vec3(c[0], c[1], c[2]);
  slice.columnCosine = Vec3(c[3], c[4], c[5]);
  slice.spacingX = image.GetSpacing(0);
  slice.spacingY = image.GetSpacing(1);
  for (double s : {slice.spacingX, slice.spacingY}) {
    if (!std::isfinite(s) || s <= 0.0) throw IoError(folder, where + "PixelSpacing is not a positive length");
  }
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(slice.position[a])) throw IoError(folder, where + "ImagePositionPatient is not finite");
  }
  if (std::abs(length(slice.rowCosine) - 1.0) > 1e-3 || std::abs(length(slice.columnCosine) - 1.0) > 1e-3 ||
      std::abs(dot(slice.rowCosine, slice.columnCosine)) > 1e-3) {
    throw IoError(folder, where + "ImageOrientationPatient is not two orthonormal directions");
  }
  double slope = image.GetSlope(), intercept = image.GetIntercept();
  if (!std::isfinite(slope) || !std::isfinite(intercept) || slope == 0.0) {
    throw IoError(folder, where + "RescaleSlope/RescaleIntercept are not usable");
  }

  size_t n = size_t(slice.columns) * size_t(slice.rows);
  size_t bytesPerSample = 0;
  switch (pf.GetScalarType()) {
    case gdcm::PixelFormat::UINT8:
    case gdcm::PixelFormat::INT8: bytesPerSample = 1; break;
    case gdcm::PixelFormat::UINT16:
    case gdcm::PixelFormat::INT16: bytesPerSample = 2; break;
    case gdcm::PixelFormat::UINT32:
    case gdcm::PixelFormat::INT32:
    case gdcm::PixelFormat::FLOAT32: bytesPerSample = 4; break;
    case gdcm::PixelFormat::FLOAT64: bytesPerSample = 8; break;
    default: throw IoError(folder, where + "unsupported pixel type " + std::string(pf.GetScalarTypeAsString()));
  }
  std::vector<char> buffer(image.GetBufferLength());
  if (buffer.size() < n * bytesPerSample) throw IoError(folder, where + "pixel data shorter than the image size");
  if (!image.GetBuffer(buffer.data())) throw IoError(folder, where + "cannot decode the pixel data");
  slice.values.resize(n);
  float* dst = slice.values.data();
  switch (pf.GetScalarType()) {
    case gdcm::PixelFormat::UINT8: rescaleTyped<uint8_t>(buffer.data(), n, slope, intercept, dst); break;
    case gdcm::PixelFormat::INT8: rescaleTyped<int8_t>(buffer.data(), n, slope, intercept, dst); break;
    case gdcm::PixelFormat::UINT16: rescaleTyped<uint16_t>(buffer.data(), n, slope, intercept, dst); break;
    case gdcm::PixelFormat::INT16: rescaleTyped<int16_t>(buffer.data(), n, slope, intercept, dst); break;
    case gdcm::PixelFormat::UINT32: rescaleTyped<uint32_t>(buffer.data(), n, slope, intercept, dst); break;
    case gdcm::PixelFormat::INT32: rescaleTyped<int32_t>(buffer.data(), n, slope, intercept, dst); break;
    case gdcm::PixelFormat::FLOAT32: rescaleTyped<float>(buffer.data(), n, slope, intercept, dst); break;
    default: rescaleTyped<double>(buffer.data(), n, slope, intercept, dst); break;
  }
  return true;
}

void quietGdcm() {
  gdcm::Trace::DebugOff();
  gdcm::Trace::WarningOff();
  gdcm::Trace::ErrorOff();
}

template <uint16_t Group, uint16_t Element, class T>
void put(gdcm::DataSet& ds, const T& value) {
  gdcm::Attribute<Group, Element> a;
  a.SetValue(value);
  ds.Replace(a.GetAsDataElement());
}

}  // namespace

namespace detail {

Volume readDicomSeries(const std::string& folder) {
  quietGdcm();
  std::vector<fs::path> files;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code fileEc;
    if (it->is_regular_file(fileEc)) files.push_back(it->path());
  }
  if (ec) throw IoError(folder, "cannot list the folder: " + ec.message());
  std::sort(files.begin(), files.end());

  std::vector<Slice> slices;
  for (const fs::path& p : files) {
    Slice s;
    if (readSlice(folder, p, s)) slices.push_back(std::move(s));
  }
  if (slices.empty()) throw IoError(folder, "no DICOM image slices in the folder");

  const Slice& first = slices.front();
  for (const Slice& s : slices) {
    if (s.columns != first.columns || s.rows != first.rows) {
      throw IoError(folder, "mixed slice sizes: " + first.file + " is " + std::to_string(first.columns) + "x" +
                                std::to_string(first.rows) + ", " + s.file + " is " + std::to_string(s.columns) + "x" +
                                std::to_string(s.rows));
    }
    if (s.series != first.series) {
      throw IoError(
          folder, "holds more than one series (" + first.file + " and " + s.file + "); give a folder with one series");
    }
    if (length(s.rowCosine - first.rowCosine) > 1e-4 || length(s.columnCosine - first.columnCosine) > 1e-4) {
      throw IoError(folder, "mixed slice orientations (" + first.file + " and " + s.file + ")");
    }
    if (std::abs(s.spacingX - first.spacingX) > 1e-6 * first.spacingX ||
        std::abs(s.spacingY - first.spacingY) > 1e-6 * first.spacingY) {
      throw IoError(folder, "mixed pixel spacings (" + first.file + " and " + s.file + ")");
    }
  }

  // Sort by position along the slice normal; check the gaps are uniform (no missing or doubled slice).
  Vec3 normal = cross(first.rowCosine, first.columnCosine);
  for (Slice& s : slices) s.along = dot(s.position, normal);
  std::sort(slices.begin(), slices.end(), [](const Slice& a, const Slice& b) { return a.along < b.along; });
  // The slice step is the mean difference of consecutive positions: along the normal for an upright gantry,
  // tilted otherwise (orientToWorldAxes then keeps its length and drops the tilt).
  Vec3 step = normal * (std::isfinite(first.thickness) && first.thickness > 0.0 ? first.thickness : 1.0);
  if (slices.size() > 1) {
    step = (slices.back().position - slices.front().position) / double(slices.size() - 1);
    double stepLength = length(step);
    if (!(dot(step, normal) > 1e-6)) {
      throw IoError(folder, "all " + std::to_string(slices.size()) + " slices lie at the same position");
    }
    size_t worst = 1;  // the gap farthest from the mean step names the culprit
    for (size_t k = 1; k < slices.size(); ++k) {
      Vec3 gap = slices[k].position - slices[k - 1].position;
      if (length(gap - step) > length(slices[worst].position - slices[worst - 1].position - step)) worst = k;
    }
    Vec3 worstGap = slices[worst].position - slices[worst - 1].position;
    if (length(worstGap - step) > kSliceGapTolerance * stepLength) {
      throw IoError(folder, "irregular slice spacing: " + std::to_string(length(worstGap)) + " mm between " +
                                slices[worst - 1].file + " and " + slices[worst].file + " where the series averages " +
                                std::to_string(stepLength) + " mm (missing or duplicate slices?)");
    }
  }

  size_t perSlice = size_t(first.columns) * size_t(first.rows);
  if (perSlice * slices.size() > kMaxVolumeVoxels) throw IoError(folder, "series exceeds 2^31 voxels");
  std::vector<float> values;
  values.reserve(perSlice * slices.size());
  for (const Slice& s : slices) values.insert(values.end(), s.values.begin(), s.values.end());
  std::array<Vec3, 3> axes = {first.rowCosine * first.spacingX, first.columnCosine * first.spacingY, step};
  return orientToWorldAxes(folder, {int(first.columns), int(first.rows), int(slices.size())}, axes,
                           slices.front().position, std::move(values));
}

}  // namespace detail

void writeDicomSeries(const Volume& v, const std::string& folder, double rescaleSlope, double rescaleIntercept) {
  quietGdcm();
  if (v.nx <= 0 || v.ny <= 0 || v.nz <= 0 || v.values.size() != v.nVoxels()) {
    throw IoError(folder, "cannot write an empty or inconsistent volume");
  }
  if (v.nx > 65535 || v.ny > 65535) throw IoError(folder, "slices larger than 65535 pixels cannot be written");
  if (!std::isfinite(rescaleSlope) || rescaleSlope <= 0.0 || !std::isfinite(rescaleIntercept)) {
    throw IoError(folder, "RescaleSlope must be positive and RescaleIntercept finite");
  }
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
  const std::string study = uids.Generate();
  const std::string series = uids.Generate();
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
    Vec3 p = v.position(0, 0, k);
    // Per index: SetOrigin(const double*) copies only as many values as the image has dimensions (2).
    image.SetOrigin(0, p.x);
    image.SetOrigin(1, p.y);
    image.SetOrigin(2, p.z);
    const double cosines[6] = {1, 0, 0, 0, 1, 0};
    image.SetDirectionCosines(cosines);
    image.SetSlope(rescaleSlope);
    image.SetIntercept(rescaleIntercept);
    gdcm::DataElement pixels(gdcm::Tag(0x7fe0, 0x0010));
    pixels.SetByteValue(reinterpret_cast<const char*>(stored.data() + perSlice * size_t(k)),
                        uint32_t(perSlice * sizeof(int16_t)));
    image.SetDataElement(pixels);

    gdcm::DataSet& ds = writer.GetFile().GetDataSet();
    gdcm::DataElement sopClass(gdcm::Tag(0x0008, 0x0016));
    const char* sopClassUid = gdcm::MediaStorage::GetMSString(ct);
    sopClass.SetByteValue(sopClassUid, uint32_t(std::strlen(sopClassUid)));
    ds.Replace(sopClass);
    put<0x0008, 0x0018>(ds, uids.Generate());
    put<0x0008, 0x0060>(ds, "CT");
    put<0x0010, 0x0010>(ds, "skullcut^volume");
    put<0x0010, 0x0020>(ds, "skullcut");
    put<0x0020, 0x000d>(ds, study.c_str());
    put<0x0020, 0x000e>(ds, series.c_str());
    put<0x0020, 0x0052>(ds, frameOfReference.c_str());
    put<0x0020, 0x0013>(ds, instance[size_t(k)]);
    put<0x0018, 0x0050>(ds, v.spacing.z);
    put<0x0028, 0x1054>(ds, "HU");

    char name[32];
    std::snprintf(name, sizeof(name), "slice_%05d.dcm", instance[size_t(k)]);
    std::string path = (fs::path(folder) / name).string();
    writer.SetFileName(path.c_str());
    if (!writer.Write()) throw IoError(path, "GDCM could not write the slice");
  }
}

}  // namespace engine
