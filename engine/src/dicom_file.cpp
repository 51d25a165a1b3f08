// One DICOM file through GDCM: header fields, pixels decoded by GDCM's codecs, DICOMDIR records.

#include "engine/dicom_file.h"

#include <gdcmAttribute.h>
#include <gdcmDataElement.h>
#include <gdcmImage.h>
#include <gdcmImageReader.h>
#include <gdcmMediaStorage.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmTrace.h>
#include <gdcmUIDs.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>
#include <type_traits>

#include "engine/error.h"
#include "gdcm_quiet.h"

namespace engine {

void detail::quietGdcm() {
  gdcm::Trace::DebugOff();
  gdcm::Trace::WarningOff();
  gdcm::Trace::ErrorOff();
}

namespace {

namespace fs = std::filesystem;

using detail::quietGdcm;

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  size_t start = s.find_first_not_of(' ');
  return start == std::string::npos ? std::string() : s.substr(start);
}

std::string stringValue(const gdcm::DataSet& ds, uint16_t group, uint16_t element) {
  const gdcm::Tag tag(group, element);
  if (!ds.FindDataElement(tag)) return {};
  const gdcm::ByteValue* bv = ds.GetDataElement(tag).GetByteValue();
  if (!bv || bv->GetLength() == 0) return {};
  return trimmed(std::string(bv->GetPointer(), bv->GetLength()));
}

// The numbers of a DS or IS value ("1.5\-2\3"); empty when absent or when one is not a finite number.
std::vector<double> numbers(const gdcm::DataSet& ds, uint16_t group, uint16_t element) {
  std::vector<double> out;
  const std::string s = stringValue(ds, group, element);
  size_t start = 0;
  while (start <= s.size() && !s.empty()) {
    size_t end = s.find('\\', start);
    if (end == std::string::npos) end = s.size();
    const std::string item = trimmed(s.substr(start, end - start));
    char* stop = nullptr;
    const double v = std::strtod(item.c_str(), &stop);
    if (item.empty() || stop == item.c_str() || !std::isfinite(v)) return {};
    out.push_back(v);
    start = end + 1;
  }
  return out;
}

template <uint16_t Group, uint16_t Element>
unsigned unsignedShort(const gdcm::DataSet& ds, unsigned fallback) {
  if (!ds.FindDataElement(gdcm::Tag(Group, Element))) return fallback;
  gdcm::Attribute<Group, Element> a;
  a.SetFromDataSet(ds);
  return unsigned(a.GetValue());
}

std::string transferSyntaxName(const gdcm::TransferSyntax& ts) {
  const char* uid = ts.GetString();
  if (!uid) return "unknown transfer syntax";
  gdcm::UIDs uids;
  if (uids.SetFromUID(uid) && uids.GetName()) return uids.GetName();
  return uid;
}

bool isDirectory(const gdcm::File& file) {
  gdcm::MediaStorage ms;
  ms.SetFromFile(file);
  return ms == gdcm::MediaStorage::MediaStorageDirectoryStorage;
}

// Stored samples to modality values: bits above the high bit dropped, sign extended from BitsStored.
template <class T>
void rescale(const char* src, size_t n, const gdcm::PixelFormat& pf, double slope, double intercept, float* dst) {
  constexpr unsigned kBits = unsigned(sizeof(T) * 8);
  const unsigned stored = pf.GetBitsStored(), high = pf.GetHighBit();
  const bool mask = std::is_integral_v<T> && stored > 0 && stored < kBits && high < kBits && high + 1 >= stored;
  for (size_t i = 0; i < n; ++i) {
    T x;
    std::memcpy(&x, src + i * sizeof(T), sizeof(T));
    double value = double(x);
    if constexpr (std::is_integral_v<T>) {
      if (mask) {
        using U = std::make_unsigned_t<T>;
        const uint64_t bits = (uint64_t(U(x)) >> (high + 1 - stored)) & ((uint64_t(1) << stored) - 1);
        const bool negative = std::is_signed_v<T> && (bits >> (stored - 1)) != 0;
        value = negative ? double(int64_t(bits) - (int64_t(1) << stored)) : double(bits);
      }
    }
    dst[i] = float(value * slope + intercept);
  }
}

// The bytes from the start of the pixel data's value to the end of the file, for uncompressed transfer
// syntaxes (SIZE_MAX for compressed, deflated or unreadable ones, whose length the codecs check).
size_t uncompressedPixelBytesInFile(const std::string& file) {
  gdcm::Reader reader;
  reader.SetFileName(file.c_str());
  const gdcm::Tag pixels(0x7fe0, 0x0010);
  if (!reader.ReadUpToTag(pixels, std::set<gdcm::Tag>{pixels})) return SIZE_MAX;
  const gdcm::TransferSyntax& ts = reader.GetFile().GetHeader().GetDataSetTransferSyntax();
  if (ts.IsEncapsulated() || ts == gdcm::TransferSyntax::DeflatedExplicitVRLittleEndian) return SIZE_MAX;
  std::error_code ec;
  const uintmax_t size = fs::file_size(file, ec);
  const size_t at = reader.GetStreamCurrentPosition();
  return ec || at > size ? SIZE_MAX : size_t(size - at);
}

}  // namespace

bool DicomHeader::isLocalizer() const {
  std::string upper = imageType;
  for (char& c : upper) c = char(std::toupper(static_cast<unsigned char>(c)));
  return upper.find("LOCALIZER") != std::string::npos;
}

Vec3 DicomHeader::normal() const {
  const Vec3& a = rowCosine;
  const Vec3& b = columnCosine;
  return Vec3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}

std::optional<DicomHeader> readDicomHeader(const std::string& file) {
  quietGdcm();
  gdcm::Reader reader;
  reader.SetFileName(file.c_str());
  try {
    if (!reader.ReadUpToTag(gdcm::Tag(0x7fe0, 0x0010), std::set<gdcm::Tag>{gdcm::Tag(0x7fe0, 0x0010)})) return {};
  } catch (const std::exception&) {
    return {};
  }
  if (isDirectory(reader.GetFile())) return {};
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  DicomHeader h;
  h.file = file;
  h.columns = unsignedShort<0x0028, 0x0011>(ds, 0);
  h.rows = unsignedShort<0x0028, 0x0010>(ds, 0);
  if (h.columns == 0 || h.rows == 0) return {};
  h.samplesPerPixel = unsignedShort<0x0028, 0x0002>(ds, 1);
  const std::vector<double> frames = numbers(ds, 0x0028, 0x0008);
  if (frames.size() == 1 && frames[0] >= 1.0) h.frames = unsigned(frames[0]);
  h.seriesUid = stringValue(ds, 0x0020, 0x000e);
  const std::vector<double> series = numbers(ds, 0x0020, 0x0011), instance = numbers(ds, 0x0020, 0x0013);
  if (series.size() == 1) h.seriesNumber = int(series[0]);
  if (instance.size() == 1) h.instanceNumber = int(instance[0]);
  h.modality = stringValue(ds, 0x0008, 0x0060);
  h.description = stringValue(ds, 0x0008, 0x103e);
  h.kernel = stringValue(ds, 0x0018, 0x1210);
  h.imageType = stringValue(ds, 0x0008, 0x0008);
  h.transferSyntax = transferSyntaxName(reader.GetFile().GetHeader().GetDataSetTransferSyntax());
  const std::vector<double> ipp = numbers(ds, 0x0020, 0x0032), iop = numbers(ds, 0x0020, 0x0037);
  const std::vector<double> spacing = numbers(ds, 0x0028, 0x0030), thickness = numbers(ds, 0x0018, 0x0050);
  const std::vector<double> tilt = numbers(ds, 0x0018, 0x1120);
  if (thickness.size() == 1) h.thickness = thickness[0];
  if (tilt.size() == 1) h.gantryTiltDeg = tilt[0];
  h.hasGeometry = ipp.size() == 3 && iop.size() == 6 && spacing.size() == 2;
  if (h.hasGeometry) {
    h.position = Vec3(ipp[0], ipp[1], ipp[2]);
    h.rowCosine = Vec3(iop[0], iop[1], iop[2]);
    h.columnCosine = Vec3(iop[3], iop[4], iop[5]);
    // PixelSpacing is row spacing (between rows, along the column direction) first, then column spacing.
    h.spacingY = spacing[0];
    h.spacingX = spacing[1];
  }
  return h;
}

std::vector<float> readDicomPixels(const std::string& file) {
  quietGdcm();
  gdcm::ImageReader reader;
  reader.SetFileName(file.c_str());
  if (!reader.Read()) throw IoError(file, "GDCM cannot read this file as a DICOM image");
  const gdcm::Image& image = reader.GetImage();
  if (image.GetNumberOfDimensions() == 3 && image.GetDimension(2) > 1)
    throw IoError(file, "multi-frame images are not read (give a series of single-frame slices)");
  const gdcm::PixelFormat& pf = image.GetPixelFormat();
  if (pf.GetSamplesPerPixel() != 1) throw IoError(file, "not a greyscale image");
  const size_t n = size_t(image.GetDimension(0)) * size_t(image.GetDimension(1));
  if (n == 0) throw IoError(file, "empty image");
  const double slope = image.GetSlope(), intercept = image.GetIntercept();
  if (!std::isfinite(slope) || !std::isfinite(intercept) || slope == 0.0)
    throw IoError(file, "RescaleSlope/RescaleIntercept are not usable");
  size_t bytes = 0;
  switch (pf.GetScalarType()) {
    case gdcm::PixelFormat::UINT8:
    case gdcm::PixelFormat::INT8:
      bytes = 1;
      break;
    case gdcm::PixelFormat::UINT16:
    case gdcm::PixelFormat::INT16:
      bytes = 2;
      break;
    case gdcm::PixelFormat::UINT32:
    case gdcm::PixelFormat::INT32:
    case gdcm::PixelFormat::FLOAT32:
      bytes = 4;
      break;
    case gdcm::PixelFormat::FLOAT64:
      bytes = 8;
      break;
    default:
      throw IoError(file, "unsupported pixel type " + std::string(pf.GetScalarTypeAsString()));
  }
  std::vector<char> buffer(image.GetBufferLength());
  if (buffer.size() < n * bytes) throw IoError(file, "pixel data shorter than the image size");
  // GDCM pads uncompressed pixel data cut short by the end of the file: refuse it rather than decode the padding.
  if (const size_t held = uncompressedPixelBytesInFile(file); held < n * bytes)
    throw IoError(file, "pixel data shorter than the image size (" + std::to_string(held) + " of " +
                            std::to_string(n * bytes) + " bytes: a truncated file)");
  if (!image.GetBuffer(buffer.data()))
    throw IoError(file, "cannot decode the pixel data (" +
                            transferSyntaxName(reader.GetFile().GetHeader().GetDataSetTransferSyntax()) + ")");
  std::vector<float> values(n);
  const char* src = buffer.data();
  float* dst = values.data();
  switch (pf.GetScalarType()) {
    case gdcm::PixelFormat::UINT8:
      rescale<uint8_t>(src, n, pf, slope, intercept, dst);
      break;
    case gdcm::PixelFormat::INT8:
      rescale<int8_t>(src, n, pf, slope, intercept, dst);
      break;
    case gdcm::PixelFormat::UINT16:
      rescale<uint16_t>(src, n, pf, slope, intercept, dst);
      break;
    case gdcm::PixelFormat::INT16:
      rescale<int16_t>(src, n, pf, slope, intercept, dst);
      break;
    case gdcm::PixelFormat::UINT32:
      rescale<uint32_t>(src, n, pf, slope, intercept, dst);
      break;
    case gdcm::PixelFormat::INT32:
      rescale<int32_t>(src, n, pf, slope, intercept, dst);
      break;
    case gdcm::PixelFormat::FLOAT32:
      rescale<float>(src, n, pf, slope, intercept, dst);
      break;
    default:
      rescale<double>(src, n, pf, slope, intercept, dst);
      break;
  }
  return values;
}

bool isDicomDir(const std::string& path) {
  quietGdcm();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  gdcm::Reader reader;
  reader.SetFileName(path.c_str());
  try {
    if (!reader.ReadUpToTag(gdcm::Tag(0x0004, 0x1220), std::set<gdcm::Tag>{gdcm::Tag(0x0004, 0x1220)})) return false;
  } catch (const std::exception&) {
    return false;
  }
  return isDirectory(reader.GetFile());
}

std::vector<std::string> readDicomDir(const std::string& dicomdir) {
  quietGdcm();
  gdcm::Reader reader;
  reader.SetFileName(dicomdir.c_str());
  if (!reader.Read() || !isDirectory(reader.GetFile())) throw IoError(dicomdir, "not a readable DICOMDIR");
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  const gdcm::Tag records(0x0004, 0x1220);
  if (!ds.FindDataElement(records)) throw IoError(dicomdir, "DICOMDIR without a DirectoryRecordSequence");
  gdcm::SmartPointer<gdcm::SequenceOfItems> sq = ds.GetDataElement(records).GetValueAsSQ();
  if (!sq) throw IoError(dicomdir, "DICOMDIR whose DirectoryRecordSequence cannot be read");
  const fs::path base = fs::path(dicomdir).parent_path();
  std::vector<std::string> files;
  for (gdcm::SequenceOfItems::SizeType i = 1; i <= sq->GetNumberOfItems(); ++i) {
    const gdcm::DataSet& item = sq->GetItem(i).GetNestedDataSet();
    const std::string id = stringValue(item, 0x0004, 0x1500);  // ReferencedFileID: components split by '\'
    if (id.empty()) continue;
    fs::path p = base;
    size_t start = 0;
    while (start <= id.size()) {
      size_t end = id.find('\\', start);
      if (end == std::string::npos) end = id.size();
      const std::string part = trimmed(id.substr(start, end - start));
      if (!part.empty() && part != "." && part != "..") p /= part;
      start = end + 1;
    }
    files.push_back(p.string());
  }
  return files;
}

}  // namespace engine
