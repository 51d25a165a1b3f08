// Tests of engine/src/dicom_file.cpp: real files written by other programs (the test data Debian's
// python3-pydicom ships: CT_small, MR_small in RLE, JPEG-LS, JPEG 2000, big endian and implicit VR, deflate,
// JPEG extended) decoded through GDCM's codecs, against the uncompressed copy and against pydicom's own
// decoders; and synthetic series written with GDCM in each compressed transfer syntax, read back.

#include "engine/dicom_file.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "engine/dicom_series.h"
#include "engine/dicom_volume.h"
#include "engine/dicom_write.h"
#include "engine/error.h"
#include "engine/volume_io.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace {

const std::string kPydicomData = "/usr/lib/python3/dist-packages/pydicom/data/test_files";

std::string pydicomFile(const std::string& name) { return kPydicomData + "/" + name; }

#define REQUIRE_PYDICOM_DATA() \
  if (!fs::exists(pydicomFile("MR_small.dcm"))) SKULLCUT_SKIP() << "apt-get install python3-pydicom (its test files)"

struct Difference {
  double max = 0.0, rms = 0.0;
};

Difference difference(const std::vector<float>& a, const std::vector<float>& b) {
  Difference d;
  EXPECT_EQ(a.size(), b.size());
  const size_t n = std::min(a.size(), b.size());
  for (size_t i = 0; i < n; ++i) {
    const double e = std::abs(double(a[i]) - b[i]);
    d.max = std::max(d.max, e);
    d.rms += e * e;
  }
  d.rms = n ? std::sqrt(d.rms / double(n)) : 0.0;
  return d;
}

// pydicom's decoding of file (tests/tools/dicom_pixels.py), or nullopt when pydicom cannot decode it.
std::optional<std::vector<float>> pydicomPixels(const std::string& file) {
  const std::string out = test::scratchDir("dicom_file_pydicom") + "/" + fs::path(file).filename().string() + ".f32";
  const std::string script = std::string(SKULLCUT_TEST_DATA_DIR) + "/../tools/dicom_pixels.py";
  const std::string command = "/usr/bin/python3 '" + script + "' '" + file + "' '" + out + "' 2>/dev/null";
  if (std::system(command.c_str()) != 0) return std::nullopt;
  std::ifstream in(out, std::ios::binary);
  std::vector<float> v;
  float x;
  while (in.read(reinterpret_cast<char*>(&x), sizeof x)) v.push_back(x);
  return v;
}

// The real CT in HU, cut to a few slices to keep the encoders quick.
engine::Volume skullSlab() {
  engine::Volume ct = engine::readVolume(test::skullCtPath());
  engine::Volume v = ct;
  v.nz = 6;
  v.values.assign(ct.values.begin() + ptrdiff_t(ct.index(0, 0, 30)), ct.values.begin() + ptrdiff_t(ct.index(0, 0, 36)));
  for (float& x : v.values) x = std::round(x * 300.0f - 1024.0f);
  return v;
}

}  // namespace

// === Real files from other programs

// MR_small.dcm (explicit VR little endian, from NEMA's WG04 set) and the same image saved by DCMTK, GDCM
// and pydicom in other transfer syntaxes: every lossless copy decodes to the same values, bit for bit.
TEST(DicomFile, PydicomMrSmallInEveryLosslessSyntaxEqualsTheUncompressedFile) {
  REQUIRE_PYDICOM_DATA();
  const std::vector<float> reference = engine::readDicomPixels(pydicomFile("MR_small.dcm"));
  ASSERT_EQ(reference.size(), 64u * 64u);
  for (const char* name : {"MR_small_RLE.dcm", "MR_small_bigendian.dcm", "MR_small_expb.dcm", "MR_small_implicit.dcm",
                           "MR_small_jp2klossless.dcm", "MR_small_jpeg_ls_lossless.dcm", "MR_small_padded.dcm"}) {
    const std::optional<engine::DicomHeader> h = engine::readDicomHeader(pydicomFile(name));
    ASSERT_TRUE(h) << name;
    const std::vector<float> v = engine::readDicomPixels(pydicomFile(name));
    const Difference d = difference(v, reference);
    std::printf("%-32s %-48s %ux%u  max difference %g\n", name, h->transferSyntax.c_str(), h->columns, h->rows, d.max);
    EXPECT_EQ(h->columns, 64u) << name;
    EXPECT_TRUE(v == reference) << name;
  }
}

// pydicom's own decoders (numpy, RLE, zlib) as the second reader: uncompressed, big endian, implicit VR,
// RLE and deflate files decode to the same values in both, bit for bit.
TEST(DicomFile, RealFilesDecodeAsPydicomDecodesThem) {
  REQUIRE_PYDICOM_DATA();
  if (!pydicomPixels(pydicomFile("MR_small.dcm")))
    SKULLCUT_SKIP() << "pydicom with numpy is not at hand (apt-get install python3-numpy)";
  for (const char* name : {"CT_small.dcm", "MR_small.dcm", "MR_small_RLE.dcm", "MR_small_bigendian.dcm",
                           "MR_small_implicit.dcm", "image_dfl.dcm"}) {
    const std::optional<std::vector<float>> theirs = pydicomPixels(pydicomFile(name));
    ASSERT_TRUE(theirs) << name;
    const std::vector<float> ours = engine::readDicomPixels(pydicomFile(name));
    const Difference d = difference(ours, *theirs);
    const auto [lo, hi] = std::minmax_element(ours.begin(), ours.end());
    std::printf("%-24s %-36s %zu pixels, %g..%g, max difference to pydicom %g\n", name,
                engine::readDicomHeader(pydicomFile(name))->transferSyntax.c_str(), ours.size(), *lo, *hi, d.max);
    EXPECT_TRUE(ours == *theirs) << name;
  }
}

// CT_small.dcm is a CT slice in HU (RescaleIntercept -1024 applied), read as a one-slice volume.
TEST(DicomFile, CtSmallIsReadWithItsGeometry) {
  REQUIRE_PYDICOM_DATA();
  const std::optional<engine::DicomHeader> h = engine::readDicomHeader(pydicomFile("CT_small.dcm"));
  ASSERT_TRUE(h);
  EXPECT_EQ(h->modality, "CT");
  EXPECT_EQ(h->columns, 128u);
  EXPECT_TRUE(h->hasGeometry);
  const std::vector<float> v = engine::readDicomPixels(pydicomFile("CT_small.dcm"));
  // As a volume: one slice, in patient space at its ImagePositionPatient.
  const engine::DicomVolume dv = engine::readDicomVolume(pydicomFile("CT_small.dcm"));
  EXPECT_EQ(dv.volume.nx, 128);
  EXPECT_EQ(dv.volume.nz, 1);
  EXPECT_NEAR(dv.volume.origin.x, h->position.x, 1e-9);
  EXPECT_TRUE(dv.volume.values == v);
}

// The lossy copies of NEMA's NM1 image: JPEG extended (12 bit, DCMTK) and JPEG 2000 irreversible. No
// uncompressed copy ships, so each is checked against the other: two lossy codecs agree within their
// errors (an rms of a few percent of the range, a correlation near 1), which a misread bit depth or sign
// would break by far.
TEST(DicomFile, LossyJpegAndJpeg2000CopiesOfOneImageAgreeWithinTheirCodecsError) {
  REQUIRE_PYDICOM_DATA();
  const std::vector<float> jpeg = engine::readDicomPixels(pydicomFile("JPGExtended.dcm"));
  const std::vector<float> jpeg2000 = engine::readDicomPixels(pydicomFile("JPEG2000.dcm"));
  ASSERT_EQ(jpeg.size(), 1024u * 256u);
  const auto [lo, hi] = std::minmax_element(jpeg2000.begin(), jpeg2000.end());
  const Difference d = difference(jpeg, jpeg2000);
  double ma = 0.0, mb = 0.0, ab = 0.0, aa = 0.0, bb = 0.0;
  for (size_t i = 0; i < jpeg.size(); ++i) ma += jpeg[i], mb += jpeg2000[i];
  ma /= double(jpeg.size());
  mb /= double(jpeg.size());
  for (size_t i = 0; i < jpeg.size(); ++i) {
    ab += (jpeg[i] - ma) * (jpeg2000[i] - mb), aa += (jpeg[i] - ma) * (jpeg[i] - ma);
    bb += (jpeg2000[i] - mb) * (jpeg2000[i] - mb);
  }
  const double correlation = ab / std::sqrt(aa * bb);
  std::printf("NM1: JPEG extended vs JPEG 2000: range %g..%g, max difference %g, rms %g, correlation %.4f\n", *lo, *hi,
              d.max, d.rms, correlation);
  EXPECT_GT(*hi - *lo, 100.0);
  EXPECT_LT(d.rms, 0.05 * (*hi - *lo));
  EXPECT_GT(correlation, 0.9);
  EXPECT_TRUE(engine::readDicomPixels(pydicomFile("JPEG-lossy.dcm")) == jpeg);  // the same bytes, another name
}

// Two real 512x512 CT slices in JPEG 2000: one lossless whose codestream is unsigned while the header says
// signed 13-bit data (pydicom's issue 1149), one irreversible. Read right, both hold air near -1000 HU over
// a tenth of the slice and bone above 300 HU; a wrong sign or bit depth would wrap them thousands off.
TEST(DicomFile, RealJpeg2000CtSlicesDecodeToHounsfieldUnits) {
  REQUIRE_PYDICOM_DATA();
  for (const char* name : {"J2K_pixelrep_mismatch.dcm", "693_J2KI.dcm"}) {
    const std::vector<float> v = engine::readDicomPixels(pydicomFile(name));
    ASSERT_EQ(v.size(), 512u * 512u) << name;
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    const size_t air = size_t(std::count_if(v.begin(), v.end(), [](float x) { return x > -1100 && x < -900; }));
    const size_t bone = size_t(std::count_if(v.begin(), v.end(), [](float x) { return x > 300; }));
    std::printf("%-26s %g..%g HU, %zu air, %zu bone pixels\n", name, *lo, *hi, air, bone);
    EXPECT_GT(air, v.size() / 10) << name;
    EXPECT_GT(bone, size_t(1000)) << name;
    EXPECT_LT(*hi, 4000.0f) << name;
  }
}

// Files with nothing to decode are not images; colour is refused in one line.
TEST(DicomFile, NonImagesAreSkippedAndColourIsRefused) {
  REQUIRE_PYDICOM_DATA();
  EXPECT_FALSE(engine::readDicomHeader(pydicomFile("rtplan.dcm")));
  EXPECT_FALSE(engine::readDicomHeader(pydicomFile("README.txt")));
  EXPECT_FALSE(engine::readDicomHeader(pydicomFile("dicomdirtests/DICOMDIR")));
  EXPECT_TRUE(engine::isDicomDir(pydicomFile("dicomdirtests/DICOMDIR")));
  // A header without pixel data (no_meta.dcm) and truncated pixel data (MR_truncated.dcm): one line each.
  for (const char* name : {"no_meta.dcm", "MR_truncated.dcm"}) {
    try {
      engine::readDicomPixels(pydicomFile(name));
      ADD_FAILURE() << name << " was decoded";
    } catch (const engine::IoError& e) {
      std::printf("%s\n", e.what());
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
  try {
    engine::readDicomPixels(pydicomFile("SC_rgb_rle.dcm"));
    ADD_FAILURE() << "a colour image was read";
  } catch (const engine::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("not a greyscale image"), std::string::npos) << e.what();
  }
}

// === Synthetic series in each compressed syntax, written and read through GDCM

TEST(DicomFile, SeriesWrittenInEveryCompressedSyntaxReadBackEqual) {
  const engine::Volume hu = skullSlab();
  const std::string plain = test::scratchDir("dicom_file_plain");
  engine::writeDicomSeries(hu, plain, engine::DicomWriteOptions{});
  EXPECT_EQ(engine::scanDicomSeries(plain)[0].transferSyntax, "Explicit VR Little Endian");
  const engine::Volume reference = engine::readVolume(plain);
  ASSERT_TRUE(reference.values == hu.values);  // whole HU values: the quantisation is exact
  using TS = engine::DicomTransferSyntax;
  const struct {
    TS syntax;
    const char* name;
  } lossless[] = {{TS::ImplicitLittle, "implicit"},
                  {TS::ExplicitBig, "big-endian"},
                  {TS::Rle, "rle"},
                  {TS::JpegLossless, "jpeg-lossless"},
                  {TS::JpegLsLossless, "jpeg-ls"},
                  {TS::Jpeg2000Lossless, "jpeg2000-lossless"}};
  for (const auto& c : lossless) {
    const std::string dir = test::scratchDir(std::string("dicom_file_") + c.name);
    engine::DicomWriteOptions o;
    o.syntax = c.syntax;
    engine::writeDicomSeries(hu, dir, o);
    const engine::DicomVolume v = engine::readDicomVolume(dir);
    std::printf("%-18s %s\n", c.name, v.series.transferSyntax.c_str());
    EXPECT_TRUE(v.volume.values == reference.values) << c.name;
    EXPECT_EQ(v.volume.origin, reference.origin) << c.name;
  }
  // JPEG-LS near-lossless promises every stored value within NEAR of the original.
  const std::string nearDir = test::scratchDir("dicom_file_jpeg_ls_near");
  engine::DicomWriteOptions nearOptions;
  nearOptions.syntax = TS::JpegLsNearLossless;
  nearOptions.nearLosslessError = 3;
  engine::writeDicomSeries(hu, nearDir, nearOptions);
  const Difference nearD = difference(engine::readVolume(nearDir).values, hu.values);
  std::printf("jpeg-ls near 3     max error %g HU, rms %g\n", nearD.max, nearD.rms);
  EXPECT_LE(nearD.max, 3.0);
  EXPECT_GT(nearD.max, 0.0);  // it is lossy
  // JPEG 2000 irreversible at 10:1: no bound per pixel, small on average against a 3000 HU range.
  const std::string j2kDir = test::scratchDir("dicom_file_jpeg2000");
  engine::DicomWriteOptions j2k;
  j2k.syntax = TS::Jpeg2000;
  j2k.jpeg2000Rate = 10.0;
  engine::writeDicomSeries(hu, j2kDir, j2k);
  const Difference j2kD = difference(engine::readVolume(j2kDir).values, hu.values);
  std::printf("jpeg2000 10:1      max error %g HU, rms %g\n", j2kD.max, j2kD.rms);
  EXPECT_LT(j2kD.rms, 20.0);
}
