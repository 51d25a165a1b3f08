#include "engine/volume_io.h"

#include "engine/file_write.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <system_error>
#include <vector>

#include "engine/error.h"

namespace engine {
namespace {

namespace fs = std::filesystem;

// Deflate cannot expand data by more than about 1032:1; a compressed stream that claims more is a bomb or
// a lie, refused before anything is inflated.
constexpr size_t kMaxDeflateRatio = 1032;
constexpr size_t kMaxHeaderBytes = size_t(1) << 20;  // NRRD and MetaImage headers are a few hundred bytes
constexpr size_t kMaxInrHeaderBytes = 256 * 256;     // INR headers are 256 bytes, rarely 512

// === Strings and numbers

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = char(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool endsWith(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> splitWords(std::string_view s) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && isSpace(s[i])) ++i;
    size_t start = i;
    while (i < s.size() && !isSpace(s[i])) ++i;
    if (i > start) words.push_back(s.substr(start, i - start));
  }
  return words;
}

// A printable excerpt of untrusted text for an error message: at most 40 characters, no control bytes.
std::string excerpt(std::string_view s) {
  std::string out = "\"";
  for (size_t i = 0; i < s.size() && i < 40; ++i) {
    unsigned char c = static_cast<unsigned char>(s[i]);
    out += (c >= 32 && c < 127) ? char(c) : '?';
  }
  if (s.size() > 40) out += "...";
  return out + "\"";
}

std::optional<long long> parseInt(std::string_view s) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  long long v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

// A finite double, the whole of s (after trimming).
std::optional<double> parseDouble(std::string_view s) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0.0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::vector<double> parseDoubles(const std::string& name, std::string_view key, std::string_view value, size_t count) {
  std::vector<std::string_view> words = splitWords(value);
  if (words.size() != count) {
    throw IoError(
        name, std::string(key) + " has " + std::to_string(words.size()) + " values, expected " + std::to_string(count));
  }
  std::vector<double> out;
  for (std::string_view w : words) {
    std::optional<double> d = parseDouble(w);
    if (!d) throw IoError(name, std::string(key) + " value " + excerpt(w) + " is not a finite number");
    out.push_back(*d);
  }
  return out;
}

long long requireInt(const std::string& name, std::string_view key, std::string_view value) {
  std::optional<long long> v = parseInt(value);
  if (!v) throw IoError(name, std::string(key) + " value " + excerpt(value) + " is not an integer");
  return *v;
}

double requireDouble(const std::string& name, std::string_view key, std::string_view value) {
  std::optional<double> v = parseDouble(value);
  if (!v) throw IoError(name, std::string(key) + " value " + excerpt(value) + " is not a finite number");
  return *v;
}

// === Grid checks

// Voxel count of a declared grid; refuses non-positive sizes and products above kMaxVolumeVoxels
// (each factor is bounded first, so the product cannot overflow).
size_t checkedVoxelCount(const std::string& name, long long nx, long long ny, long long nz) {
  for (long long n : {nx, ny, nz}) {
    if (n <= 0) throw IoError(name, "size " + std::to_string(n) + " is not positive");
    if (n > std::numeric_limits<int>::max()) throw IoError(name, "size " + std::to_string(n) + " is too large");
  }
  unsigned __int128 count = (unsigned __int128)nx * (unsigned __int128)ny * (unsigned __int128)nz;
  if (count > kMaxVolumeVoxels) {
    throw IoError(name, "declared sizes " + std::to_string(nx) + "x" + std::to_string(ny) + "x" + std::to_string(nz) +
                            " exceed the limit of 2^31 voxels");
  }
  return size_t(count);
}

void checkSpacing(const std::string& name, const Vec3& s) {
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(s[a]) || s[a] <= 0.0) {
      throw IoError(name, "spacing " + std::to_string(s[a]) + " along axis " + std::to_string(a) +
                              " is not a positive finite length");
    }
  }
}

void checkOrigin(const std::string& name, const Vec3& o) {
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(o[a])) throw IoError(name, "origin is not finite");
  }
}

// === Samples

enum class Scalar { Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };

size_t scalarSize(Scalar t) {
  switch (t) {
    case Scalar::Int8:
    case Scalar::UInt8: return 1;
    case Scalar::Int16:
    case Scalar::UInt16: return 2;
    case Scalar::Int32:
    case Scalar::UInt32:
    case Scalar::Float32: return 4;
    case Scalar::Int64:
    case Scalar::UInt64:
    case Scalar::Float64: return 8;
  }
  return 1;
}

template <class T>
void convertTyped(const unsigned char* src, size_t n, bool swap, float* dst) {
  unsigned char b[sizeof(T)];
  for (size_t i = 0; i < n; ++i) {
    std::memcpy(b, src + i * sizeof(T), sizeof(T));
    if (swap) std::reverse(b, b + sizeof(T));
    T x;
    std::memcpy(&x, b, sizeof(T));
    dst[i] = static_cast<float>(x);
  }
}

// Converts n samples of type t stored with the given byte order to float.
std::vector<float> convertSamples(const unsigned char* src, size_t n, Scalar t, bool bigEndian) {
  std::vector<float> out(n);
  bool swap = bigEndian != (std::endian::native == std::endian::big);
  switch (t) {
    case Scalar::Int8: convertTyped<int8_t>(src, n, swap, out.data()); break;
    case Scalar::UInt8: convertTyped<uint8_t>(src, n, swap, out.data()); break;
    case Scalar::Int16: convertTyped<int16_t>(src, n, swap, out.data()); break;
    case Scalar::UInt16: convertTyped<uint16_t>(src, n, swap, out.data()); break;
    case Scalar::Int32: convertTyped<int32_t>(src, n, swap, out.data()); break;
    case Scalar::UInt32: convertTyped<uint32_t>(src, n, swap, out.data()); break;
    case Scalar::Int64: convertTyped<int64_t>(src, n, swap, out.data()); break;
    case Scalar::UInt64: convertTyped<uint64_t>(src, n, swap, out.data()); break;
    case Scalar::Float32: convertTyped<float>(src, n, swap, out.data()); break;
    case Scalar::Float64: convertTyped<double>(src, n, swap, out.data()); break;
  }
  return out;
}

// Incremental zlib/gzip inflation (the header kind is detected) of an in-memory stream. Output is
// requested in bounded amounts, so a bomb never inflates past what the caller asked for.
class Inflater {
 public:
  Inflater(const std::string& name, std::string_view input) : name_(name), input_(input) {
    std::memset(&z_, 0, sizeof(z_));
    if (inflateInit2(&z_, 15 + 32) != Z_OK) throw IoError(name_, "cannot initialise zlib");
  }
  ~Inflater() { inflateEnd(&z_); }
  Inflater(const Inflater&) = delete;
  Inflater& operator=(const Inflater&) = delete;

  // Appends up to n inflated bytes to out and returns how many; fewer than n only at the end of the stream.
  // Throws IoError on corrupt data.
  size_t read(std::vector<unsigned char>& out, size_t n) {
    size_t got = 0;
    while (got < n && !ended_) {
      if (z_.avail_in == 0) {
        if (fed_ == input_.size()) break;  // truncated stream
        size_t chunk = std::min<size_t>(input_.size() - fed_, size_t(1) << 30);
        z_.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(input_.data() + fed_));
        z_.avail_in = uInt(chunk);
        fed_ += chunk;
      }
      size_t want = std::min<size_t>(n - got, size_t(1) << 20);
      size_t old = out.size();
      out.resize(old + want);
      z_.next_out = out.data() + old;
      z_.avail_out = uInt(want);
      int rc = inflate(&z_, Z_NO_FLUSH);
      size_t produced = want - z_.avail_out;
      out.resize(old + produced);
      got += produced;
      if (rc == Z_STREAM_END) {
        ended_ = true;
      } else if (rc == Z_BUF_ERROR) {
        if (z_.avail_in != 0) throw IoError(name_, "corrupt compressed data (zlib made no progress)");
      } else if (rc != Z_OK) {
        throw IoError(name_, std::string("corrupt compressed data (zlib: ") + (z_.msg ? z_.msg : "error") + ")");
      }
    }
    return got;
  }

  // After the declared data: refuses a stream that stops before its end marker (its checksum unverified).
  // Data beyond the declared size is tolerated and not inflated.
  void expectEnd() {
    std::vector<unsigned char> extra;
    if (read(extra, 1) == 0 && !ended_) throw IoError(name_, "truncated compressed data (no end of stream)");
  }

 private:
  std::string name_;
  std::string_view input_;
  size_t fed_ = 0;
  bool ended_ = false;
  z_stream z_;
};

struct SampleLayout {
  size_t nVoxels = 0;
  Scalar type = Scalar::Float32;
  bool bigEndian = false;
};

// Refuses a compressed stream that cannot possibly inflate to need bytes.
void checkCompressedCanHold(const std::string& name, size_t compressedBytes, size_t need) {
  if (need / kMaxDeflateRatio > compressedBytes + 1024) {
    throw IoError(name, "compressed data of " + std::to_string(compressedBytes) + " bytes cannot hold the declared " +
                            std::to_string(need) + " bytes");
  }
}

std::vector<float> decodeRaw(const std::string& name, std::string_view data, const SampleLayout& layout) {
  size_t need = layout.nVoxels * scalarSize(layout.type);
  if (data.size() < need) {
    throw IoError(name, "truncated data: " + std::to_string(data.size()) + " bytes where the header declares " +
                            std::to_string(need));
  }
  return convertSamples(reinterpret_cast<const unsigned char*>(data.data()), layout.nVoxels, layout.type,
                        layout.bigEndian);
}

// Inflates data (skipping skipBytes of inflated output first) and decodes the samples.
std::vector<float> decodeCompressed(const std::string& name, std::string_view data, size_t skipBytes,
                                    const SampleLayout& layout) {
  size_t need = layout.nVoxels * scalarSize(layout.type);
  if (skipBytes > kMaxVolumeVoxels * 8) throw IoError(name, "byte skip " + std::to_string(skipBytes) + " too large");
  checkCompressedCanHold(name, data.size(), need + skipBytes);
  Inflater inflater(name, data);
  std::vector<unsigned char> bytes;
  if (skipBytes > 0) {
    if (inflater.read(bytes, skipBytes) != skipBytes) throw IoError(name, "truncated compressed data in byte skip");
    bytes.clear();
  }
  bytes.reserve(std::min<size_t>(need, size_t(64) << 20));
  size_t got = inflater.read(bytes, need);
  if (got < need) {
    throw IoError(name, "truncated compressed data: " + std::to_string(got) + " bytes where the header declares " +
                            std::to_string(need));
  }
  inflater.expectEnd();
  return convertSamples(bytes.data(), layout.nVoxels, layout.type, layout.bigEndian);
}

// Whitespace-separated numbers (NRRD ascii encoding, MetaImage BinaryData = False).
std::vector<float> decodeAscii(const std::string& name, std::string_view data, size_t nVoxels) {
  // Each value needs at least one character and one separator: refuse before allocating.
  if (nVoxels > data.size() / 2 + 1) {
    throw IoError(name, "truncated data: " + std::to_string(data.size()) + " bytes of text cannot hold " +
                            std::to_string(nVoxels) + " values");
  }
  std::vector<float> out;
  out.reserve(nVoxels);
  size_t i = 0;
  while (out.size() < nVoxels) {
    while (i < data.size() && (isSpace(data[i]) || data[i] == ',')) ++i;
    size_t start = i;
    while (i < data.size() && !isSpace(data[i]) && data[i] != ',') ++i;
    if (i == start) {
      throw IoError(name, "truncated data: " + std::to_string(out.size()) + " values where the header declares " +
                              std::to_string(nVoxels));
    }
    std::string_view word = data.substr(start, i - start);
    std::optional<double> v = parseDouble(word);
    if (!v) throw IoError(name, "data value " + excerpt(word) + " is not a finite number");
    out.push_back(static_cast<float>(*v));
  }
  return out;
}

// === Files

std::string readFileBytes(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError(path, "no such file");
  if (fs::is_directory(path, ec)) throw IoError(path, "is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "cannot open file");
  in.seekg(0, std::ios::end);
  std::streamoff size = in.tellg();
  if (size < 0) throw IoError(path, "cannot determine the file size");
  in.seekg(0, std::ios::beg);
  std::string bytes(size_t(size), '\0');
  if (size > 0 && !in.read(bytes.data(), size)) throw IoError(path, "cannot read file");
  return bytes;
}

// The detached data file named in a header, relative to the header's folder; none when reading from memory.
std::string resolveDataFile(const std::string& name, const std::optional<fs::path>& headerDir,
                            std::string_view dataFile) {
  if (!headerDir) throw IoError(name, "names a detached data file, which cannot be read from memory");
  fs::path p(std::string(trim(dataFile)));
  if (p.empty()) throw IoError(name, "data file name is empty");
  if (p.is_relative()) p = *headerDir / p;
  return p.string();
}

// === INR

bool hasGzipMagic(std::string_view bytes) {
  return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
         static_cast<unsigned char>(bytes[1]) == 0x8b;
}

constexpr std::string_view kInrMagic = "#INRIMAGE-4#{";

struct InrHeader {
  long long nx = 0, ny = 0, nz = 1;
  SampleLayout layout;
  Vec3 spacing{1.0, 1.0, 1.0};
  Vec3 origin{0.0, 0.0, 0.0};
};

// Parses the header text before "##}\n" (the magic line included).
InrHeader parseInrHeader(const std::string& name, std::string_view text) {
  InrHeader h;
  std::optional<long long> nx, ny, nz;
  std::optional<std::string> type;
  long long pixsize = -1;
  std::optional<double> tx, ty, tz, xo, yo, zo;
  bool first = true;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    std::string_view line = trim(text.substr(pos, nl - pos));
    pos = nl + 1;
    if (first) {
      if (line != "#INRIMAGE-4#{") throw IoError(name, "not an INR file (no #INRIMAGE-4#{ magic)");
      first = false;
      continue;
    }
    if (line.empty() || line.front() == '#') continue;
    size_t eq = line.find('=');
    if (eq == std::string_view::npos) throw IoError(name, "INR header line " + excerpt(line) + " is not KEY=VALUE");
    std::string_view key = trim(line.substr(0, eq));
    std::string_view value = trim(line.substr(eq + 1));
    if (key == "XDIM") nx = requireInt(name, key, value);
    else if (key == "YDIM") ny = requireInt(name, key, value);
    else if (key == "ZDIM") nz = requireInt(name, key, value);
    else if (key == "VDIM") {
      long long vdim = requireInt(name, key, value);
      if (vdim != 1) throw IoError(name, "VDIM=" + std::to_string(vdim) + ": only scalar volumes (VDIM=1) are read");
    } else if (key == "TYPE") type = lower(value);
    else if (key == "PIXSIZE") {
      std::vector<std::string_view> words = splitWords(value);
      if (words.empty()) throw IoError(name, "PIXSIZE is empty");
      pixsize = requireInt(name, key, words[0]);
    } else if (key == "CPU") {
      std::string cpu = lower(value);
      if (cpu == "decm" || cpu == "pc" || cpu == "alpha") h.layout.bigEndian = false;
      else if (cpu == "sun" || cpu == "sgi") h.layout.bigEndian = true;
      else throw IoError(name, "unknown CPU " + excerpt(value) + " (expected decm, pc, alpha, sun or sgi)");
    } else if (key == "VX") h.spacing.x = requireDouble(name, key, value);
    else if (key == "VY") h.spacing.y = requireDouble(name, key, value);
    else if (key == "VZ") h.spacing.z = requireDouble(name, key, value);
    else if (key == "TX") tx = requireDouble(name, key, value);
    else if (key == "TY") ty = requireDouble(name, key, value);
    else if (key == "TZ") tz = requireDouble(name, key, value);
    else if (key == "XO") xo = requireDouble(name, key, value);
    else if (key == "YO") yo = requireDouble(name, key, value);
    else if (key == "ZO") zo = requireDouble(name, key, value);
    // SCALE, RX/RY/RZ and unknown keys are ignored.
  }
  if (first) throw IoError(name, "not an INR file (empty header)");
  if (!nx) throw IoError(name, "INR header has no XDIM");
  if (!ny) throw IoError(name, "INR header has no YDIM");
  h.nx = *nx;
  h.ny = *ny;
  h.nz = nz.value_or(1);
  if (!type) throw IoError(name, "INR header has no TYPE");
  if (pixsize < 0) throw IoError(name, "INR header has no PIXSIZE");
  if (*type == "float") {
    if (pixsize == 32) h.layout.type = Scalar::Float32;
    else if (pixsize == 64) h.layout.type = Scalar::Float64;
    else throw IoError(name, "TYPE=float with PIXSIZE=" + std::to_string(pixsize) + " (expected 32 or 64 bits)");
  } else if (*type == "unsigned fixed" || *type == "signed fixed") {
    bool isSigned = *type == "signed fixed";
    if (pixsize == 8) h.layout.type = isSigned ? Scalar::Int8 : Scalar::UInt8;
    else if (pixsize == 16) h.layout.type = isSigned ? Scalar::Int16 : Scalar::UInt16;
    else if (pixsize == 32) h.layout.type = isSigned ? Scalar::Int32 : Scalar::UInt32;
    else if (pixsize == 64) h.layout.type = isSigned ? Scalar::Int64 : Scalar::UInt64;
    else throw IoError(name, "TYPE=" + *type + " with PIXSIZE=" + std::to_string(pixsize) + " (expected 8 to 64 bits)");
  } else {
    throw IoError(name, "unknown TYPE " + excerpt(*type) + " (expected float, unsigned fixed or signed fixed)");
  }
  // TX/TY/TZ are CGAL's translation in mm; XO/YO/ZO serve as the origin when there is no translation.
  h.origin = Vec3(tx.value_or(xo.value_or(0.0)), ty.value_or(yo.value_or(0.0)), tz.value_or(zo.value_or(0.0)));
  h.layout.nVoxels = checkedVoxelCount(name, h.nx, h.ny, h.nz);
  checkSpacing(name, h.spacing);
  checkOrigin(name, h.origin);
  return h;
}

// Size of the header ending in "##}\n" found within text, or npos.
size_t inrHeaderEnd(std::string_view text) {
  size_t end = text.find("##}\n");
  return end == std::string_view::npos ? end : end + 4;
}

void checkInrHeaderSize(const std::string& name, size_t headerSize) {
  if (headerSize == std::string_view::npos) throw IoError(name, "INR header has no ##} terminator");
  if (headerSize % 256 != 0) {
    throw IoError(name, "INR header of " + std::to_string(headerSize) + " bytes is not a multiple of 256");
  }
}

Volume makeVolume(const InrHeader& h, std::vector<float>&& values) {
  Volume v;
  v.nx = int(h.nx);
  v.ny = int(h.ny);
  v.nz = int(h.nz);
  v.spacing = h.spacing;
  v.origin = h.origin;
  v.values = std::move(values);
  return v;
}

Volume parseInr(const std::string& name, std::string_view bytes) {
  if (!hasGzipMagic(bytes)) {
    size_t headerSize = inrHeaderEnd(bytes.substr(0, std::min(bytes.size(), kMaxInrHeaderBytes)));
    if (bytes.substr(0, 13) != kInrMagic) throw IoError(name, "not an INR file (no #INRIMAGE-4#{ magic)");
    checkInrHeaderSize(name, headerSize);
    InrHeader h = parseInrHeader(name, bytes.substr(0, headerSize - 4));
    return makeVolume(h, decodeRaw(name, bytes.substr(headerSize), h.layout));
  }
  // The whole file is gzip-compressed: inflate the header 256 bytes at a time, then exactly the samples.
  Inflater inflater(name, bytes);
  std::vector<unsigned char> header;
  size_t headerSize = std::string_view::npos;
  while (headerSize == std::string_view::npos && header.size() < kMaxInrHeaderBytes) {
    size_t got = inflater.read(header, 256);
    std::string_view text(reinterpret_cast<const char*>(header.data()), header.size());
    if (text.substr(0, std::min<size_t>(text.size(), 13)) != kInrMagic.substr(0, std::min<size_t>(text.size(), 13))) {
      throw IoError(name, "not an INR file (no #INRIMAGE-4#{ magic after gzip)");
    }
    headerSize = inrHeaderEnd(text);
    if (got < 256) break;
  }
  checkInrHeaderSize(name, headerSize);
  if (headerSize != header.size()) throw IoError(name, "INR header is not a multiple of 256 bytes");
  InrHeader h = parseInrHeader(name, std::string_view(reinterpret_cast<const char*>(header.data()), headerSize - 4));
  size_t need = h.layout.nVoxels * scalarSize(h.layout.type);
  checkCompressedCanHold(name, bytes.size(), need);
  std::vector<unsigned char> data;
  data.reserve(std::min<size_t>(need, size_t(64) << 20));
  size_t got = inflater.read(data, need);
  if (got < need) {
    throw IoError(name, "truncated compressed data: " + std::to_string(got) + " bytes where the header declares " +
                            std::to_string(need));
  }
  inflater.expectEnd();
  return makeVolume(h, convertSamples(data.data(), h.layout.nVoxels, h.layout.type, h.layout.bigEndian));
}

// === NRRD

std::optional<Scalar> nrrdType(const std::string& t) {
  static const std::pair<const char*, Scalar> kTypes[] = {
      {"signed char", Scalar::Int8},
      {"int8", Scalar::Int8},
      {"int8_t", Scalar::Int8},
      {"uchar", Scalar::UInt8},
      {"unsigned char", Scalar::UInt8},
      {"uint8", Scalar::UInt8},
      {"uint8_t", Scalar::UInt8},
      {"short", Scalar::Int16},
      {"short int", Scalar::Int16},
      {"signed short", Scalar::Int16},
      {"signed short int", Scalar::Int16},
      {"int16", Scalar::Int16},
      {"int16_t", Scalar::Int16},
      {"ushort", Scalar::UInt16},
      {"unsigned short", Scalar::UInt16},
      {"unsigned short int", Scalar::UInt16},
      {"uint16", Scalar::UInt16},
      {"uint16_t", Scalar::UInt16},
      {"int", Scalar::Int32},
      {"signed int", Scalar::Int32},
      {"int32", Scalar::Int32},
      {"int32_t", Scalar::Int32},
      {"uint", Scalar::UInt32},
      {"unsigned int", Scalar::UInt32},
      {"uint32", Scalar::UInt32},
      {"uint32_t", Scalar::UInt32},
      {"longlong", Scalar::Int64},
      {"long long", Scalar::Int64},
      {"long long int", Scalar::Int64},
      {"signed long long", Scalar::Int64},
      {"signed long long int", Scalar::Int64},
      {"int64", Scalar::Int64},
      {"int64_t", Scalar::Int64},
      {"ulonglong", Scalar::UInt64},
      {"unsigned long long", Scalar::UInt64},
      {"unsigned long long int", Scalar::UInt64},
      {"uint64", Scalar::UInt64},
      {"uint64_t", Scalar::UInt64},
      {"float", Scalar::Float32},
      {"double", Scalar::Float64},
  };
  for (const auto& [n, s] : kTypes) {
    if (t == n) return s;
  }
  return std::nullopt;
}

// "(x,y,z)" -> the vector; throws for anything else.
Vec3 parseNrrdVector(const std::string& name, std::string_view key, std::string_view s) {
  s = trim(s);
  if (s.size() < 2 || s.front() != '(' || s.back() != ')') {
    throw IoError(name, std::string(key) + " vector " + excerpt(s) + " is not of the form (x,y,z)");
  }
  s = s.substr(1, s.size() - 2);
  Vec3 v;
  for (int a = 0; a < 3; ++a) {
    size_t comma = s.find(',');
    if ((a < 2) != (comma != std::string_view::npos)) {
      throw IoError(name, std::string(key) + " vector does not have 3 components");
    }
    std::string_view part = a < 2 ? s.substr(0, comma) : s;
    v[a] = requireDouble(name, key, part);
    if (a < 2) s = s.substr(comma + 1);
  }
  return v;
}

// Splits "(a,b,c) (d,e,f) none" into its vectors; "none" entries give nullopt.
std::vector<std::optional<Vec3>> parseNrrdVectors(const std::string& name, std::string_view key,
                                                  std::string_view value) {
  std::vector<std::optional<Vec3>> out;
  size_t i = 0;
  while (i < value.size()) {
    while (i < value.size() && isSpace(value[i])) ++i;
    if (i >= value.size()) break;
    if (value[i] == '(') {
      size_t close = value.find(')', i);
      if (close == std::string_view::npos) throw IoError(name, std::string(key) + " has an unclosed vector");
      out.push_back(parseNrrdVector(name, key, value.substr(i, close - i + 1)));
      i = close + 1;
    } else if (value.substr(i, 4) == "none") {
      out.push_back(std::nullopt);
      i += 4;
    } else {
      throw IoError(name, std::string(key) + " value " + excerpt(value.substr(i)) + " is not a vector list");
    }
    if (out.size() > 16) throw IoError(name, std::string(key) + " has too many vectors");
  }
  return out;
}

// Skips n lines of data (NRRD line skip); throws when the data ends first.
std::string_view skipLines(const std::string& name, std::string_view data, long long n) {
  for (long long l = 0; l < n; ++l) {
    size_t nl = data.find('\n');
    if (nl == std::string_view::npos)
      throw IoError(name, "line skip " + std::to_string(n) + " passes the end of the data");
    data.remove_prefix(nl + 1);
  }
  return data;
}

Volume parseNrrd(const std::string& name, std::string_view bytes, const std::optional<fs::path>& headerDir) {
  if (bytes.size() < 8 || bytes.substr(0, 7) != "NRRD000" || bytes[7] < '1' || bytes[7] > '9') {
    throw IoError(name, "not a NRRD file (no NRRD000x magic)");
  }
  std::optional<Scalar> type;
  long long dimension = -1;
  std::vector<long long> sizes;
  std::optional<std::vector<double>> spacings;
  std::optional<std::vector<std::optional<Vec3>>> directions;
  Vec3 origin{0.0, 0.0, 0.0};
  std::optional<bool> bigEndian;
  std::optional<std::string> encoding;
  std::optional<std::string> dataFile;
  long long lineSkip = 0, byteSkip = 0;

  size_t pos = bytes.find('\n');
  if (pos == std::string_view::npos) throw IoError(name, "NRRD header ends after the magic line");
  ++pos;
  bool blankLineFound = false;
  while (pos < bytes.size()) {
    if (pos > kMaxHeaderBytes) throw IoError(name, "NRRD header longer than 1 MiB");
    size_t nl = bytes.find('\n', pos);
    size_t end = nl == std::string_view::npos ? bytes.size() : nl;
    std::string_view line = bytes.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = nl == std::string_view::npos ? bytes.size() : nl + 1;
    if (line.empty()) {
      blankLineFound = true;
      break;
    }
    if (line.front() == '#') continue;
    size_t field = line.find(": ");
    size_t keyValue = line.find(":=");
    if (keyValue != std::string_view::npos && (field == std::string_view::npos || keyValue < field)) continue;
    if (field == std::string_view::npos) throw IoError(name, "NRRD header line " + excerpt(line) + " is not a field");
    std::string key = lower(trim(line.substr(0, field)));
    std::string_view value = trim(line.substr(field + 2));
    if (key == "type") {
      type = nrrdType(lower(value));
      if (!type) throw IoError(name, "unknown NRRD type " + excerpt(value));
    } else if (key == "dimension") {
      dimension = requireInt(name, key, value);
      if (dimension != 3) {
        throw IoError(name, "dimension " + std::to_string(dimension) + ": only 3-dimensional scalar volumes are read");
      }
    } else if (key == "sizes") {
      sizes.clear();
      for (std::string_view w : splitWords(value)) sizes.push_back(requireInt(name, key, w));
    } else if (key == "spacings") {
      spacings = std::vector<double>();
      for (std::string_view w : splitWords(value)) {
        std::optional<double> d = parseDouble(w);
        if (!d) throw IoError(name, "spacing " + excerpt(w) + " is not a finite number");
        spacings->push_back(*d);
      }
    } else if (key == "space directions") {
      directions = parseNrrdVectors(name, key, value);
    } else if (key == "space origin") {
      origin = parseNrrdVector(name, key, value);
    } else if (key == "space dimension") {
      if (requireInt(name, key, value) != 3) throw IoError(name, "space dimension must be 3");
    } else if (key == "endian") {
      std::string e = lower(value);
      if (e == "little") bigEndian = false;
      else if (e == "big") bigEndian = true;
      else throw IoError(name, "unknown endian " + excerpt(value));
    } else if (key == "encoding") {
      encoding = lower(value);
    } else if (key == "data file" || key == "datafile") {
      dataFile = std::string(value);
    } else if (key == "line skip" || key == "lineskip") {
      lineSkip = requireInt(name, key, value);
      if (lineSkip < 0) throw IoError(name, "line skip is negative");
    } else if (key == "byte skip" || key == "byteskip") {
      byteSkip = requireInt(name, key, value);
      if (byteSkip < -1) throw IoError(name, "byte skip below -1");
    }
    // kinds, centerings, space, units, labels, content, min/max and others are not needed.
  }
  if (!type) throw IoError(name, "NRRD header has no type");
  if (dimension < 0) throw IoError(name, "NRRD header has no dimension");
  if (sizes.size() != 3) throw IoError(name, "NRRD sizes has " + std::to_string(sizes.size()) + " values, expected 3");
  if (!encoding) throw IoError(name, "NRRD header has no encoding");
  SampleLayout layout;
  layout.type = *type;
  layout.nVoxels = checkedVoxelCount(name, sizes[0], sizes[1], sizes[2]);
  bool raw = *encoding == "raw";
  bool gzip = *encoding == "gzip" || *encoding == "gz";
  bool ascii = *encoding == "ascii" || *encoding == "text" || *encoding == "txt";
  if (!raw && !gzip && !ascii) throw IoError(name, "unsupported NRRD encoding " + excerpt(*encoding));
  if (!ascii && scalarSize(*type) > 1) {
    if (!bigEndian) throw IoError(name, "NRRD header has no endian for multi-byte samples");
    layout.bigEndian = *bigEndian;
  }
  if (byteSkip == -1 && !raw) throw IoError(name, "byte skip -1 is only valid with raw encoding");

  std::array<Vec3, 3> axes;
  if (directions) {
    if (directions->size() != 3) throw IoError(name, "space directions does not have 3 vectors");
    for (int a = 0; a < 3; ++a) {
      if (!(*directions)[a]) throw IoError(name, "space direction of axis " + std::to_string(a) + " is none");
      axes[a] = *(*directions)[a];
    }
  } else {
    Vec3 s{1.0, 1.0, 1.0};
    if (spacings) {
      if (spacings->size() != 3) throw IoError(name, "spacings does not have 3 values");
      s = Vec3((*spacings)[0], (*spacings)[1], (*spacings)[2]);
    }
    checkSpacing(name, s);
    axes = {Vec3(s.x, 0, 0), Vec3(0, s.y, 0), Vec3(0, 0, s.z)};
  }

  std::string dataBytes;  // holds a detached data file
  std::string_view data;
  std::string dataName = name;
  if (dataFile) {
    std::vector<std::string_view> words = splitWords(*dataFile);
    if (words.size() != 1 || lower(words[0]) == "list") {
      throw IoError(name, "data file " + excerpt(*dataFile) + ": only a single detached data file is read");
    }
    dataName = resolveDataFile(name, headerDir, words[0]);
    try {
      dataBytes = readFileBytes(dataName);
    } catch (const IoError& e) {
      throw IoError(name, std::string("data file: ") + e.what());
    }
    data = dataBytes;
  } else {
    if (!blankLineFound) throw IoError(name, "NRRD header has no blank line before the data and no data file");
    data = bytes.substr(pos);
  }
  data = skipLines(name, data, lineSkip);

  std::vector<float> values;
  size_t need = layout.nVoxels * scalarSize(layout.type);
  if (raw) {
    if (byteSkip == -1) {
      if (data.size() < need) {
        throw IoError(name, "truncated data: " + std::to_string(data.size()) + " bytes where the header declares " +
                                std::to_string(need));
      }
      data = data.substr(data.size() - need);
    } else {
      if (size_t(byteSkip) > data.size()) throw IoError(name, "byte skip passes the end of the data");
      data = data.substr(size_t(byteSkip));
    }
    values = decodeRaw(name, data, layout);
  } else if (gzip) {
    values = decodeCompressed(name, data, size_t(byteSkip), layout);
  } else {
    if (size_t(byteSkip) > data.size()) throw IoError(name, "byte skip passes the end of the data");
    values = decodeAscii(name, data.substr(size_t(byteSkip)), layout.nVoxels);
  }
  return detail::orientToWorldAxes(name, {int(sizes[0]), int(sizes[1]), int(sizes[2])}, axes, origin,
                                   std::move(values));
}

// === MetaImage

std::optional<Scalar> metaType(std::string_view t) {
  static const std::pair<const char*, Scalar> kTypes[] = {
      {"MET_CHAR", Scalar::Int8},         {"MET_UCHAR", Scalar::UInt8},   {"MET_SHORT", Scalar::Int16},
      {"MET_USHORT", Scalar::UInt16},     {"MET_INT", Scalar::Int32},     {"MET_UINT", Scalar::UInt32},
      {"MET_LONG", Scalar::Int32},        {"MET_ULONG", Scalar::UInt32},  {"MET_LONG_LONG", Scalar::Int64},
      {"MET_ULONG_LONG", Scalar::UInt64}, {"MET_FLOAT", Scalar::Float32}, {"MET_DOUBLE", Scalar::Float64},
  };
  for (const auto& [n, s] : kTypes) {
    if (t == n) return s;
  }
  return std::nullopt;
}

bool parseMetaBool(const std::string& name, std::string_view key, std::string_view value) {
  std::string v = lower(value);
  if (v == "true" || v == "1") return true;
  if (v == "false" || v == "0") return false;
  throw IoError(name, std::string(key) + " value " + excerpt(value) + " is not True or False");
}

Volume parseMeta(const std::string& name, std::string_view bytes, const std::optional<fs::path>& headerDir) {
  long long nDims = -1;
  std::optional<std::vector<long long>> dimSize;
  std::optional<std::vector<double>> spacing, elementSize, offset, matrix;
  std::optional<Scalar> type;
  bool binary = true, msb = false, compressed = false;
  std::optional<long long> compressedSize;
  long long headerSize = 0;
  std::optional<std::string> dataFile;

  size_t pos = 0;
  bool first = true;
  while (!dataFile) {
    if (pos >= bytes.size()) throw IoError(name, first ? "empty file" : "MetaImage header has no ElementDataFile");
    if (pos > kMaxHeaderBytes) throw IoError(name, "MetaImage header longer than 1 MiB");
    size_t nl = bytes.find('\n', pos);
    size_t end = nl == std::string_view::npos ? bytes.size() : nl;
    std::string_view line = trim(bytes.substr(pos, end - pos));
    pos = nl == std::string_view::npos ? bytes.size() : nl + 1;
    if (line.empty()) continue;
    size_t eq = line.find('=');
    if (eq == std::string_view::npos) {
      throw IoError(name, first ? "not a MetaImage file (no KEY = VALUE header)"
                                : "MetaImage header line " + excerpt(line) +
                                      " is not KEY = VALUE (or the header lacks ElementDataFile)");
    }
    std::string key = lower(trim(line.substr(0, eq)));
    std::string_view value = trim(line.substr(eq + 1));
    if (first && key != "objecttype" && key != "ndims") {
      // MetaIO writes ObjectType first; a file starting otherwise is random bytes more often than not.
      if (key.find_first_not_of("abcdefghijklmnopqrstuvwxyz") != std::string::npos) {
        throw IoError(name, "not a MetaImage file (no KEY = VALUE header)");
      }
    }
    first = false;
    if (key == "objecttype") {
      if (lower(value) != "image") throw IoError(name, "ObjectType " + excerpt(value) + " is not Image");
    } else if (key == "ndims") {
      nDims = requireInt(name, "NDims", value);
      if (nDims != 3) throw IoError(name, "NDims=" + std::to_string(nDims) + ": only 3-dimensional volumes are read");
    } else if (key == "dimsize") {
      dimSize = std::vector<long long>();
      for (std::string_view w : splitWords(value)) dimSize->push_back(requireInt(name, "DimSize", w));
    } else if (key == "elementtype") {
      type = metaType(value);
      if (!type) throw IoError(name, "unknown ElementType " + excerpt(value));
    } else if (key == "elementspacing") {
      spacing = parseDoubles(name, "ElementSpacing", value, 3);
    } else if (key == "elementsize") {
      elementSize = parseDoubles(name, "ElementSize", value, 3);
    } else if (key == "offset" || key == "position" || key == "origin") {
      offset = parseDoubles(name, "Offset", value, 3);
    } else if (key == "transformmatrix" || key == "rotation" || key == "orientation") {
      matrix = parseDoubles(name, "TransformMatrix", value, 9);
    } else if (key == "binarydata") {
      binary = parseMetaBool(name, "BinaryData", value);
    } else if (key == "binarydatabyteordermsb" || key == "elementbyteordermsb") {
      msb = parseMetaBool(name, "BinaryDataByteOrderMSB", value);
    } else if (key == "compresseddata") {
      compressed = parseMetaBool(name, "CompressedData", value);
    } else if (key == "compresseddatasize") {
      compressedSize = requireInt(name, "CompressedDataSize", value);
      if (*compressedSize <= 0) throw IoError(name, "CompressedDataSize is not positive");
    } else if (key == "elementnumberofchannels") {
      if (requireInt(name, "ElementNumberOfChannels", value) != 1) {
        throw IoError(name, "ElementNumberOfChannels is not 1: only scalar volumes are read");
      }
    } else if (key == "headersize") {
      headerSize = requireInt(name, "HeaderSize", value);
      if (headerSize < -1) throw IoError(name, "HeaderSize below -1");
    } else if (key == "elementdatafile") {
      dataFile = std::string(value);
    }
    // AnatomicalOrientation, CenterOfRotation, ElementMin/Max and others are not needed.
  }
  if (nDims < 0) throw IoError(name, "MetaImage header has no NDims");
  if (!dimSize || dimSize->size() != 3) throw IoError(name, "MetaImage DimSize does not have 3 values");
  if (!type) throw IoError(name, "MetaImage header has no ElementType");
  SampleLayout layout;
  layout.type = *type;
  layout.bigEndian = msb;
  layout.nVoxels = checkedVoxelCount(name, (*dimSize)[0], (*dimSize)[1], (*dimSize)[2]);
  Vec3 s{1.0, 1.0, 1.0};
  if (spacing) s = Vec3((*spacing)[0], (*spacing)[1], (*spacing)[2]);
  else if (elementSize) s = Vec3((*elementSize)[0], (*elementSize)[1], (*elementSize)[2]);
  checkSpacing(name, s);
  Vec3 origin = offset ? Vec3((*offset)[0], (*offset)[1], (*offset)[2]) : Vec3(0.0);
  // Row a of TransformMatrix is the direction of grid axis a (as ITK's MetaImageIO reads it).
  std::array<Vec3, 3> axes = {Vec3(s.x, 0, 0), Vec3(0, s.y, 0), Vec3(0, 0, s.z)};
  if (matrix) {
    for (int a = 0; a < 3; ++a) {
      Vec3 d((*matrix)[3 * a], (*matrix)[3 * a + 1], (*matrix)[3 * a + 2]);
      double len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
      if (!(len > 0.0)) throw IoError(name, "TransformMatrix has a zero row");
      axes[a] = d * (s[a] / len);
    }
  }

  std::string dataBytes;
  std::string_view data;
  if (lower(*dataFile) == "local") {
    data = bytes.substr(pos);
  } else {
    if (lower(*dataFile) == "list" || dataFile->find('%') != std::string::npos || splitWords(*dataFile).size() != 1) {
      throw IoError(name, "ElementDataFile " + excerpt(*dataFile) + ": only LOCAL or a single data file is read");
    }
    std::string dataName = resolveDataFile(name, headerDir, *dataFile);
    try {
      dataBytes = readFileBytes(dataName);
    } catch (const IoError& e) {
      throw IoError(name, std::string("data file: ") + e.what());
    }
    data = dataBytes;
  }
  size_t need = layout.nVoxels * scalarSize(layout.type);
  if (headerSize == -1) {
    if (compressed || !binary) throw IoError(name, "HeaderSize -1 is only valid with uncompressed binary data");
    if (data.size() < need) {
      throw IoError(name, "truncated data: " + std::to_string(data.size()) + " bytes where the header declares " +
                              std::to_string(need));
    }
    data = data.substr(data.size() - need);
  } else {
    if (size_t(headerSize) > data.size()) throw IoError(name, "HeaderSize passes the end of the data");
    data = data.substr(size_t(headerSize));
  }
  std::vector<float> values;
  if (!binary) {
    values = decodeAscii(name, data, layout.nVoxels);
  } else if (compressed) {
    if (compressedSize && size_t(*compressedSize) < data.size()) data = data.substr(0, size_t(*compressedSize));
    values = decodeCompressed(name, data, 0, layout);
  } else {
    values = decodeRaw(name, data, layout);
  }
  return detail::orientToWorldAxes(name, {int((*dimSize)[0]), int((*dimSize)[1]), int((*dimSize)[2])}, axes, origin,
                                   std::move(values));
}

// === Writers

void checkWritable(const Volume& v, const std::string& path) {
  if (v.nx <= 0 || v.ny <= 0 || v.nz <= 0) throw IoError(path, "cannot write an empty volume");
  if (v.values.size() != v.nVoxels()) {
    throw IoError(path, "volume holds " + std::to_string(v.values.size()) + " values for " +
                            std::to_string(v.nVoxels()) + " voxels");
  }
  checkSpacing(path, v.spacing);
  checkOrigin(path, v.origin);
}

// Shortest text that reads back to exactly x.
std::string exact(double x) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), x);
  (void)ec;
  return std::string(buf, end);
}

std::string littleEndianFloats(const std::vector<float>& values) {
  std::string out(values.size() * 4, '\0');
  std::memcpy(out.data(), values.data(), out.size());
  if constexpr (std::endian::native == std::endian::big) {
    for (size_t i = 0; i < out.size(); i += 4) std::reverse(out.begin() + long(i), out.begin() + long(i) + 4);
  }
  return out;
}

// Compresses bytes as one gzip member.
std::string gzipBytes(const std::string& path, const std::string& bytes) {
  z_stream z;
  std::memset(&z, 0, sizeof(z));
  if (deflateInit2(&z, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    throw IoError(path, "cannot initialise zlib");
  }
  std::string out;
  size_t fed = 0;
  int rc = Z_OK;
  std::vector<unsigned char> buf(size_t(1) << 20);
  do {
    if (z.avail_in == 0 && fed < bytes.size()) {
      size_t chunk = std::min<size_t>(bytes.size() - fed, size_t(1) << 30);
      z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data() + fed));
      z.avail_in = uInt(chunk);
      fed += chunk;
    }
    z.next_out = buf.data();
    z.avail_out = uInt(buf.size());
    rc = deflate(&z, fed == bytes.size() ? Z_FINISH : Z_NO_FLUSH);
    out.append(reinterpret_cast<const char*>(buf.data()), buf.size() - z.avail_out);
  } while (rc == Z_OK || rc == Z_BUF_ERROR);
  deflateEnd(&z);
  if (rc != Z_STREAM_END) throw IoError(path, "gzip compression failed");
  return out;
}

std::string inrBytes(const Volume& v) {
  std::string h = "#INRIMAGE-4#{\n";
  h += "XDIM=" + std::to_string(v.nx) + "\nYDIM=" + std::to_string(v.ny) + "\nZDIM=" + std::to_string(v.nz) + "\n";
  h += "VDIM=1\nTYPE=float\nPIXSIZE=32 bits\nSCALE=2**0\nCPU=decm\n";
  h += "VX=" + exact(v.spacing.x) + "\nVY=" + exact(v.spacing.y) + "\nVZ=" + exact(v.spacing.z) + "\n";
  if (v.origin != Vec3(0.0)) {
    h += "TX=" + exact(v.origin.x) + "\nTY=" + exact(v.origin.y) + "\nTZ=" + exact(v.origin.z) + "\n";
  }
  size_t total = (h.size() + 4 + 255) / 256 * 256;
  h.append(total - 4 - h.size(), '\n');
  h += "##}\n";
  return h + littleEndianFloats(v.values);
}

std::string nrrdBytes(const Volume& v, bool gzip, const std::string& path) {
  std::string h = "NRRD0004\n# Written by skullcut\ntype: float\ndimension: 3\nspace dimension: 3\n";
  h += "sizes: " + std::to_string(v.nx) + " " + std::to_string(v.ny) + " " + std::to_string(v.nz) + "\n";
  h += "space directions: (" + exact(v.spacing.x) + ",0,0) (0," + exact(v.spacing.y) + ",0) (0,0," +
       exact(v.spacing.z) + ")\n";
  h += "kinds: domain domain domain\nendian: little\n";
  h += std::string("encoding: ") + (gzip ? "gzip" : "raw") + "\n";
  h += "space origin: (" + exact(v.origin.x) + "," + exact(v.origin.y) + "," + exact(v.origin.z) + ")\n\n";
  std::string data = littleEndianFloats(v.values);
  return h + (gzip ? gzipBytes(path, data) : data);
}

std::string mhaBytes(const Volume& v) {
  std::string h = "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n";
  h += "CompressedData = False\nTransformMatrix = 1 0 0 0 1 0 0 0 1\n";
  h += "Offset = " + exact(v.origin.x) + " " + exact(v.origin.y) + " " + exact(v.origin.z) + "\n";
  h += "ElementSpacing = " + exact(v.spacing.x) + " " + exact(v.spacing.y) + " " + exact(v.spacing.z) + "\n";
  h += "DimSize = " + std::to_string(v.nx) + " " + std::to_string(v.ny) + " " + std::to_string(v.nz) + "\n";
  h += "ElementType = MET_FLOAT\nElementDataFile = LOCAL\n";
  return h + littleEndianFloats(v.values);
}

std::string normalisedExtension(const std::string& ext) {
  std::string e = lower(ext);
  if (!e.empty() && e.front() == '.') e.erase(0, 1);
  return e;
}

}  // namespace

// === Public API

Volume readVolumeFromMemory(std::string_view bytes, const std::string& formatExtension, const std::string& name) {
  std::string ext = normalisedExtension(formatExtension);
  if (ext == "inr" || ext == "inr.gz") return parseInr(name, bytes);
  if (ext == "nrrd") return parseNrrd(name, bytes, std::nullopt);
  if (ext == "mha") return parseMeta(name, bytes, std::nullopt);
  throw IoError(name, "unknown in-memory volume format " + excerpt(formatExtension) + " (expected inr, nrrd or mha)");
}

Volume readVolume(const std::string& path) {
  std::error_code ec;
  std::string l = lower(path);
  if (fs::is_directory(path, ec) || endsWith(l, ".dcm") || fs::path(path).filename() == "DICOMDIR")
    return detail::readDicomSeries(path);
  fs::path dir = fs::path(path).parent_path();
  if (endsWith(l, ".inr") || endsWith(l, ".inr.gz")) return parseInr(path, readFileBytes(path));
  if (endsWith(l, ".nrrd") || endsWith(l, ".nhdr")) return parseNrrd(path, readFileBytes(path), dir);
  if (endsWith(l, ".mha") || endsWith(l, ".mhd")) return parseMeta(path, readFileBytes(path), dir);
  if (!fs::exists(path, ec)) throw IoError(path, "no such file or folder");
  throw IoError(path, "unknown volume format (expected .inr, .inr.gz, .nrrd, .nhdr, .mha, .mhd, .dcm, a DICOMDIR "
                      "or a DICOM folder)");
}

bool isVolumePath(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return true;
  std::string l = lower(path);
  for (const char* ext : {".inr", ".inr.gz", ".nrrd", ".nhdr", ".mha", ".mhd", ".dcm"}) {
    if (endsWith(l, ext)) return true;
  }
  if (fs::path(path).filename() == "DICOMDIR") return true;
  return false;
}

void writeVolume(const Volume& v, const std::string& path) {
  checkWritable(v, path);
  std::string l = lower(path);
  if (endsWith(l, ".inr")) writeFileAtomically(path, inrBytes(v));
  else if (endsWith(l, ".inr.gz")) writeFileAtomically(path, gzipBytes(path, inrBytes(v)));
  else if (endsWith(l, ".nrrd")) writeFileAtomically(path, nrrdBytes(v, false, path));
  else if (endsWith(l, ".mha")) writeFileAtomically(path, mhaBytes(v));
  else throw IoError(path, "cannot write this volume format (expected .inr, .inr.gz, .nrrd or .mha)");
}

void writeNrrd(const Volume& v, const std::string& path, bool gzip) {
  checkWritable(v, path);
  writeFileAtomically(path, nrrdBytes(v, gzip, path));
}

namespace detail {

Volume orientToWorldAxes(const std::string& name, std::array<int, 3> dims, const std::array<Vec3, 3>& axes,
                         const Vec3& origin, std::vector<float>&& values) {
  checkOrigin(name, origin);
  Vec3 lengths;
  for (int a = 0; a < 3; ++a) {
    const Vec3& d = axes[a];
    lengths[a] = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    if (!std::isfinite(lengths[a]) || lengths[a] <= 0.0) {
      throw IoError(name, "axis " + std::to_string(a) + " has a zero or non-finite length");
    }
  }
  // Which world axis each grid axis runs along, and in which sense.
  std::array<int, 3> world{};
  std::array<bool, 3> positive{};
  bool permutation = true;
  for (int a = 0; a < 3 && permutation; ++a) {
    int c = 0;
    for (int w = 1; w < 3; ++w) {
      if (std::abs(axes[a][w]) > std::abs(axes[a][c])) c = w;
    }
    for (int w = 0; w < 3; ++w) {
      if (w != c && std::abs(axes[a][w]) > 1e-6 * lengths[a]) permutation = false;
    }
    world[a] = c;
    positive[a] = axes[a][c] > 0.0;
  }
  if (permutation && (world[0] == world[1] || world[1] == world[2] || world[0] == world[2])) permutation = false;

  Volume v;
  if (!permutation) {
    // Oblique axes: keep the index order and the lengths; the rotation is dropped (see the header).
    v.nx = dims[0];
    v.ny = dims[1];
    v.nz = dims[2];
    v.spacing = lengths;
    v.origin = origin;
    v.values = std::move(values);
    return v;
  }
  std::array<int, 3> n{};
  for (int a = 0; a < 3; ++a) {
    n[world[a]] = dims[a];
    v.spacing[world[a]] = lengths[a];
  }
  v.nx = n[0];
  v.ny = n[1];
  v.nz = n[2];
  // The new origin is the grid corner with the smallest world coordinates.
  v.origin = origin;
  for (int a = 0; a < 3; ++a) {
    if (!positive[a]) v.origin += double(dims[a] - 1) * axes[a];
  }
  bool identity = world[0] == 0 && world[1] == 1 && world[2] == 2 && positive[0] && positive[1] && positive[2];
  if (identity) {
    v.values = std::move(values);
    return v;
  }
  v.values.resize(values.size());
  const size_t gridStride[3] = {1, size_t(dims[0]), size_t(dims[0]) * size_t(dims[1])};
  for (int k = 0; k < v.nz; ++k) {
    for (int j = 0; j < v.ny; ++j) {
      for (int i = 0; i < v.nx; ++i) {
        const int p[3] = {i, j, k};
        size_t src = 0;
        for (int a = 0; a < 3; ++a) {
          int g = p[world[a]];
          if (!positive[a]) g = dims[a] - 1 - g;
          src += size_t(g) * gridStride[a];
        }
        v.values[v.index(i, j, k)] = values[src];
      }
    }
  }
  return v;
}

}  // namespace detail
}  // namespace engine
