// Tests of engine/src/volume_io.cpp and engine/src/dicom_write.cpp: the real CT skull, round trips through every
// writer, DICOM series (sorted by position, rescaled to HU), hand-made orientations, and a malformed corpus
// (tests/data/malformed_volumes, from scripts/make_malformed_volumes.py) that must be refused in one line.

#include "engine/volume_io.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "engine/dicom_write.h"
#include "engine/error.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void spit(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

// A small volume whose every voxel differs, so a transposed or flipped read cannot pass.
engine::Volume rampVolume(int nx, int ny, int nz) {
  engine::Volume v;
  v.nx = nx;
  v.ny = ny;
  v.nz = nz;
  v.spacing = {0.5, 0.75, 1.25};
  v.origin = {-10.0, 20.5, 3.0};
  v.values.resize(v.nVoxels());
  for (size_t i = 0; i < v.values.size(); ++i) v.values[i] = float(i) * 0.5f - 7.0f;
  return v;
}

// The value at world position p of a volume, by nearest voxel (p must be a voxel centre).
float valueAt(const engine::Volume& v, const engine::Vec3& p) {
  engine::Vec3 g = (p - v.origin) / v.spacing;
  int i = int(std::lround(g.x)), j = int(std::lround(g.y)), k = int(std::lround(g.z));
  EXPECT_NEAR(g.x, i, 1e-9);
  EXPECT_NEAR(g.y, j, 1e-9);
  EXPECT_NEAR(g.z, k, 1e-9);
  return v.at(i, j, k);
}

void expectSameVolume(const engine::Volume& a, const engine::Volume& b) {
  EXPECT_EQ(a.nx, b.nx);
  EXPECT_EQ(a.ny, b.ny);
  EXPECT_EQ(a.nz, b.nz);
  EXPECT_EQ(a.spacing, b.spacing);
  EXPECT_EQ(a.origin, b.origin);
  EXPECT_TRUE(a.values == b.values);
}

const engine::Volume& skull() {
  static const engine::Volume v = engine::readVolume(test::skullCtPath());
  return v;
}

}  // namespace

// === The real CT

TEST(VolumeIo, ReadsTheRealSkullCt) {
  const engine::Volume& v = skull();
  // The INR header of CGAL's skull_2.9.inr says 64^3 floats, VX=VY=3.943050, VZ=3.650790, no origin.
  EXPECT_EQ(v.nx, 64);
  EXPECT_EQ(v.ny, 64);
  EXPECT_EQ(v.nz, 64);
  EXPECT_DOUBLE_EQ(v.spacing.x, 3.943050);
  EXPECT_DOUBLE_EQ(v.spacing.y, 3.943050);
  EXPECT_DOUBLE_EQ(v.spacing.z, 3.650790);
  EXPECT_EQ(v.origin, engine::Vec3(0.0));
  ASSERT_EQ(v.values.size(), size_t(64 * 64 * 64));
  // Bone is at iso 2.9 (the file's name): some voxels must be above it, most (air) below.
  float maxValue = *std::max_element(v.values.begin(), v.values.end());
  size_t bone = size_t(std::count_if(v.values.begin(), v.values.end(), [](float x) { return x > 2.9f; }));
  std::printf("skull: max %.3f, %zu of %zu voxels above 2.9\n", maxValue, bone, v.values.size());
  EXPECT_GT(maxValue, 2.9f);
  EXPECT_GT(bone, size_t(1000));
  EXPECT_LT(bone, v.values.size() / 2);
  EXPECT_TRUE(std::all_of(v.values.begin(), v.values.end(), [](float x) { return std::isfinite(x); }));
}

TEST(VolumeIo, ReadsTheSkullFromMemoryAsFromDisk) {
  engine::Volume m = engine::readVolumeFromMemory(slurp(test::skullCtPath()), ".INR");
  expectSameVolume(m, skull());
}

TEST(VolumeIo, IsVolumePath) {
  EXPECT_TRUE(engine::isVolumePath("a/b.inr"));
  EXPECT_TRUE(engine::isVolumePath("a/b.INR.GZ"));
  EXPECT_TRUE(engine::isVolumePath("b.nrrd"));
  EXPECT_TRUE(engine::isVolumePath("b.nhdr"));
  EXPECT_TRUE(engine::isVolumePath("b.mha"));
  EXPECT_TRUE(engine::isVolumePath("b.mhd"));
  EXPECT_TRUE(engine::isVolumePath(test::testDataDir()));  // a folder: a DICOM series candidate
  EXPECT_FALSE(engine::isVolumePath("b.stl"));
  EXPECT_FALSE(engine::isVolumePath("b.raw"));
}

// === Round trips: write then read gives the same dims, spacing, origin and values (floats are written as
// float32 and numbers in shortest round-trip form, so equality is exact).

TEST(VolumeIo, RoundTripsEveryWriter) {
  std::string dir = test::scratchDir("volume_io_round_trip");
  engine::Volume ct = skull();
  ct.origin = {-126.25, 13.0 / 3.0, 1e-3};  // not representable in few digits: the writers must be exact
  for (const char* name : {"skull.inr", "skull.inr.gz", "skull.nrrd", "skull.mha"}) {
    SCOPED_TRACE(name);
    std::printf("round trip %s\n", name);
    std::string path = dir + "/" + name;
    engine::writeVolume(ct, path);
    EXPECT_FALSE(fs::exists(path + ".tmp"));
    expectSameVolume(engine::readVolume(path), ct);
  }
  for (bool gzip : {false, true}) {
    SCOPED_TRACE(gzip ? "nrrd gzip" : "nrrd raw");
    std::string path = dir + (gzip ? "/gz.nrrd" : "/raw.nrrd");
    engine::writeNrrd(ct, path, gzip);
    std::string bytes = slurp(path);
    EXPECT_NE(bytes.find(gzip ? "encoding: gzip" : "encoding: raw"), std::string::npos);
    // Why: 64^3 floats are 1 MiB raw; even noisy float CT values deflate somewhat.
    if (gzip) {
      EXPECT_LT(bytes.size(), size_t(64 * 64 * 64 * 4));
    }
    expectSameVolume(engine::readVolume(path), ct);
    expectSameVolume(engine::readVolumeFromMemory(bytes, "nrrd"), ct);
  }
}

TEST(VolumeIo, InrHeaderIsReadableByCgalConventions) {
  std::string dir = test::scratchDir("volume_io_inr_header");
  engine::Volume v = rampVolume(3, 4, 5);
  engine::writeVolume(v, dir + "/v.inr");
  std::string bytes = slurp(dir + "/v.inr");
  size_t end = bytes.find("##}\n");
  ASSERT_NE(end, std::string::npos);
  // Why 256: INR headers are a multiple of 256 bytes; the data is exactly 3*4*5 float32 after it.
  EXPECT_EQ((end + 4) % 256, 0u);
  EXPECT_EQ(bytes.size(), end + 4 + 60 * 4);
  EXPECT_EQ(bytes.rfind("#INRIMAGE-4#{\n", 0), 0u);
  EXPECT_NE(bytes.find("TX=-10\n"), std::string::npos);
}

TEST(VolumeIo, WriterRefusesUnknownExtensionAndInconsistentVolume) {
  std::string dir = test::scratchDir("volume_io_writer_errors");
  engine::Volume v = rampVolume(2, 2, 2);
  EXPECT_THROW(engine::writeVolume(v, dir + "/v.vtk"), engine::IoError);
  v.values.pop_back();
  EXPECT_THROW(engine::writeVolume(v, dir + "/v.inr"), engine::IoError);
  EXPECT_FALSE(fs::exists(dir + "/v.inr"));
}

// === Variants the writers do not produce: types, byte orders, encodings, detached data, orientations

TEST(VolumeIo, ReadsNrrdBigEndianShortAsciiAndDetached) {
  std::string dir = test::scratchDir("volume_io_nrrd_variants");
  // int16 big-endian: bytes 0x01 0x02 are 258, 0xff 0xfe is -2.
  std::string header =
      "NRRD0005\n# comment\ntype: short\ndimension: 3\nsizes: 2 1 1\nendian: big\nencoding: raw\n"
      "spacings: 2 3 4\nkey:=value: with colon\n\n";
  engine::Volume v = engine::readVolumeFromMemory(header + std::string("\x01\x02\xff\xfe", 4), "nrrd");
  ASSERT_EQ(v.values.size(), 2u);
  EXPECT_EQ(v.values[0], 258.0f);
  EXPECT_EQ(v.values[1], -2.0f);
  EXPECT_EQ(v.spacing, engine::Vec3(2, 3, 4));

  engine::Volume a = engine::readVolumeFromMemory(
      "NRRD0004\ntype: double\ndimension: 3\nsizes: 2 2 1\nencoding: ascii\n\n1.5 -2\n3e2, 4\n", "nrrd");
  EXPECT_EQ(a.values, (std::vector<float>{1.5f, -2.0f, 300.0f, 4.0f}));

  // Detached: a .nhdr naming a raw file next to it, with a line skip and a byte skip.
  spit(dir + "/data.raw", std::string("skip this line\nXX") + std::string("\x05\x06\x07", 3));
  spit(dir + "/v.nhdr",
       "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1 3 1\nencoding: raw\ndata file: data.raw\n"
       "line skip: 1\nbyte skip: 2\n");
  engine::Volume d = engine::readVolume(dir + "/v.nhdr");
  EXPECT_EQ(d.values, (std::vector<float>{5, 6, 7}));
  EXPECT_EQ(d.ny, 3);
  // The same header in memory may not read a file from disk.
  EXPECT_THROW(engine::readVolumeFromMemory(slurp(dir + "/v.nhdr"), "nrrd"), engine::IoError);
}

TEST(VolumeIo, NrrdSignedPermutationKeepsWorldPositions) {
  // Grid axis 0 runs along -y (2 mm), axis 1 along +z (3 mm), axis 2 along +x (0.5 mm). After reading, every
  // sample must sit at the world position the header gave it: origin + i*d0 + j*d1 + k*d2.
  engine::Volume g = rampVolume(3, 4, 5);
  std::string data(g.values.size() * 4, '\0');
  std::memcpy(data.data(), g.values.data(), data.size());
  std::string header =
      "NRRD0004\ntype: float\ndimension: 3\nsizes: 3 4 5\nendian: little\nencoding: raw\n"
      "space: left-posterior-superior\nspace directions: (0,-2,0) (0,0,3) (0.5,0,0)\n"
      "space origin: (1,2,3)\n\n";
  engine::Volume v = engine::readVolumeFromMemory(header + data, "nrrd");
  EXPECT_EQ(v.nx, 5);
  EXPECT_EQ(v.ny, 3);
  EXPECT_EQ(v.nz, 4);
  EXPECT_EQ(v.spacing, engine::Vec3(0.5, 2, 3));
  const engine::Vec3 o(1, 2, 3), d0(0, -2, 0), d1(0, 0, 3), d2(0.5, 0, 0);
  for (int k = 0; k < 5; ++k) {
    for (int j = 0; j < 4; ++j) {
      for (int i = 0; i < 3; ++i) {
        engine::Vec3 p = o + double(i) * d0 + double(j) * d1 + double(k) * d2;
        ASSERT_EQ(valueAt(v, p), g.at(i, j, k)) << i << " " << j << " " << k;
      }
    }
  }
}

TEST(VolumeIo, ReadsMetaImageVariants) {
  std::string dir = test::scratchDir("volume_io_meta_variants");
  // Detached .mhd + .raw, unsigned short MSB first, HeaderSize -1 (data at the end of the raw file).
  spit(dir + "/v.raw", std::string("junk") + std::string("\x01\x00\x00\x02", 4));
  spit(dir + "/v.mhd",
       "ObjectType = Image\nNDims = 3\nDimSize = 2 1 1\nElementType = MET_USHORT\n"
       "ElementSpacing = 0.5 0.5 2\nOffset = 1 2 3\nBinaryDataByteOrderMSB = True\nHeaderSize = -1\n"
       "ElementDataFile = v.raw\n");
  engine::Volume v = engine::readVolume(dir + "/v.mhd");
  EXPECT_EQ(v.values, (std::vector<float>{256.0f, 2.0f}));
  EXPECT_EQ(v.origin, engine::Vec3(1, 2, 3));
  EXPECT_EQ(v.spacing, engine::Vec3(0.5, 0.5, 2));

  // CompressedData = True holds a zlib stream (not gzip): here one built by hand, so the test does not trust
  // our own writer: header 78 01, a stored block of 3 bytes {9, 8, 7}, adler32 = 0x00350019.
  std::string zlibStored("\x78\x01\x01\x03\x00\xfc\xff\x09\x08\x07\x00\x35\x00\x19", 14);
  engine::Volume c = engine::readVolumeFromMemory(
      "ObjectType = Image\nNDims = 3\nDimSize = 3 1 1\nElementType = MET_UCHAR\nCompressedData = True\n"
      "ElementDataFile = LOCAL\n" +
          zlibStored,
      "mha");
  EXPECT_EQ(c.values, (std::vector<float>{9, 8, 7}));
}

// === DICOM series

namespace {

// The real CT scaled to a HU-like range: air about -1024, bone above 2.9*300-1024 = -154.
engine::Volume skullInHu() {
  engine::Volume v = skull();
  for (float& x : v.values) x = x * 300.0f - 1024.0f;
  v.origin = {-120.123456, -98.25, 40.000001};  // digits a short DS string would lose
  return v;
}

std::vector<fs::path> filesIn(const std::string& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

void expectMatchesWithinQuantisation(const engine::Volume& read, const engine::Volume& written, double slope) {
  ASSERT_EQ(read.nx, written.nx);
  ASSERT_EQ(read.ny, written.ny);
  ASSERT_EQ(read.nz, written.nz);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(read.spacing[a], written.spacing[a], 1e-6) << "axis " << a;
    EXPECT_NEAR(read.origin[a], written.origin[a], 1e-6) << "axis " << a;
  }
  double worst = 0.0;
  for (size_t i = 0; i < read.values.size(); ++i)
    worst = std::max(worst, std::abs(double(read.values[i]) - written.values[i]));
  std::printf("dicom: worst value error %.4f HU (bound slope/2 = %.4f)\n", worst, slope / 2);
  // Why slope/2 (+ float rounding): stored values are round((v - intercept) / slope).
  EXPECT_LE(worst, slope / 2 + 1e-3);
}

// The volume fuzzer's seeds (tests/fuzz/seeds/volume) are valid files, one per format, of the same 6^3
// ball: the fuzzer starts from files the readers take, not only from refusals.
TEST(VolumeIo, TheFuzzSeedsAreOneValidVolumeInEveryFormat) {
  const std::string seeds = std::string(SKULLCUT_TEST_DATA_DIR) + "/../fuzz/seeds/volume";
  std::vector<engine::Volume> read;
  for (const char* name : {"ball.inr", "ball.nrrd", "ball.mha"}) {
    SCOPED_TRACE(name);
    read.push_back(engine::readVolume(seeds + "/" + name));
    const engine::Volume& v = read.back();
    ASSERT_EQ(v.nx, 6);
    ASSERT_EQ(v.ny, 6);
    ASSERT_EQ(v.nz, 6);
    EXPECT_EQ(v.spacing, engine::Vec3(1.0, 1.5, 2.0));
    // why: the ball's value is 4 less the distance in voxels from the centre (2.5, 2.5, 2.5).
    EXPECT_FLOAT_EQ(v.at(0, 0, 0), float(4.0 - std::sqrt(3 * 2.5 * 2.5)));
    EXPECT_FLOAT_EQ(v.at(2, 3, 2), float(4.0 - std::sqrt(3 * 0.25)));
  }
  EXPECT_EQ(read[0].values, read[1].values);
  EXPECT_EQ(read[0].values, read[2].values);
}

}  // namespace

TEST(VolumeIo, DicomSeriesRoundTripsTheSkull) {
  std::string dir = test::scratchDir("volume_io_dicom");
  engine::Volume hu = skullInHu();
  engine::writeDicomSeries(hu, dir);
  EXPECT_EQ(filesIn(dir).size(), 64u);
  expectMatchesWithinQuantisation(engine::readVolume(dir), hu, 1.0);

  // A finer slope and another intercept: quantisation error shrinks to 0.125 HU.
  std::string fine = test::scratchDir("volume_io_dicom_fine");
  engine::writeDicomSeries(hu, fine, 0.25, -2000.0);
  expectMatchesWithinQuantisation(engine::readVolume(fine), hu, 0.25);
}

TEST(VolumeIo, DicomSlicesShuffledOnDiskAreSortedByPosition) {
  std::string dir = test::scratchDir("volume_io_dicom_shuffled");
  engine::Volume hu = skullInHu();
  engine::writeDicomSeries(hu, dir);
  // Rename the files in a random order (names say nothing of position), and add non-image files.
  std::vector<fs::path> files = filesIn(dir);
  std::vector<size_t> perm(files.size());
  for (size_t i = 0; i < perm.size(); ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), std::mt19937(7));
  for (size_t i = 0; i < files.size(); ++i) fs::rename(files[i], dir + "/tmp_" + std::to_string(perm[i]));
  for (size_t i = 0; i < files.size(); ++i)
    fs::rename(dir + "/tmp_" + std::to_string(i), dir + "/IM" + std::to_string(i));
  spit(dir + "/README.txt", "not a DICOM file\n");
  spit(dir + "/DICOMDIR.bak", std::string(300, '\0'));
  fs::create_directories(dir + "/subfolder");
  expectMatchesWithinQuantisation(engine::readVolume(dir), hu, 1.0);
}

TEST(VolumeIo, DicomInterpolatesAMissingSliceRefusesEmptyFolderAndMixedSizes) {
  engine::Volume hu = skullInHu();
  std::string missing = test::scratchDir("volume_io_dicom_missing");
  engine::writeDicomSeries(hu, missing);
  // File names follow the shuffled InstanceNumber, so which file is an end slice is unknown: hide files one at
  // a time; hiding an end slice leaves one slice fewer (put it back), hiding an interior one a double gap that
  // is interpolated (dicom_series_test.cpp checks the warning and the values).
  std::vector<fs::path> files = filesIn(missing);
  bool removedInterior = false;
  for (const fs::path& f : files) {
    fs::path kept = fs::path(missing).parent_path() / (f.filename().string() + ".kept");  // out of the folder
    fs::rename(f, kept);
    engine::Volume v = engine::readVolume(missing);
    if (v.nz == hu.nz) {
      removedInterior = true;
      break;
    }
    EXPECT_EQ(v.nz, hu.nz - 1);
    fs::rename(kept, f);  // an end slice: put it back
  }
  EXPECT_TRUE(removedInterior);

  std::string empty = test::scratchDir("volume_io_dicom_empty");
  spit(empty + "/notes.txt", "no slices here\n");
  try {
    engine::readVolume(empty);
    ADD_FAILURE() << "a folder without slices was read";
  } catch (const engine::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("no DICOM image slices"), std::string::npos) << e.what();
  }

  // Two sizes in one series (one SeriesInstanceUID) cannot be stacked.
  std::string mixed = test::scratchDir("volume_io_dicom_mixed");
  engine::DicomWriteOptions o;
  o.seriesUid = "1.2.826.0.1.3680043.8.498.36";
  engine::writeDicomSeries(rampVolume(4, 4, 3), mixed, o);
  o.fileStem = "b";
  engine::writeDicomSeries(rampVolume(5, 4, 3), mixed, o);
  try {
    engine::readVolume(mixed);
    ADD_FAILURE() << "a series of mixed slice sizes was read";
  } catch (const engine::IoError& e) {
    std::printf("mixed: %s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("slices of several sizes"), std::string::npos) << e.what();
  }
}

TEST(VolumeIo, DicomWriterRefusesValuesOutsideInt16) {
  std::string dir = test::scratchDir("volume_io_dicom_range");
  engine::Volume v = rampVolume(2, 2, 2);
  v.values[3] = 40000.0f;  // with slope 1 and intercept -1024 the stored value would be 41024 > 32767
  EXPECT_THROW(engine::writeDicomSeries(v, dir), engine::IoError);
  EXPECT_TRUE(filesIn(dir).empty());
  EXPECT_NO_THROW(engine::writeDicomSeries(v, dir, 2.0, 0.0));  // a slope of 2 covers it
}

// === Malformed corpus: each file is refused with one IoError line naming it

TEST(VolumeIo, RefusesEveryMalformedFile) {
  std::string dir = test::testDataDir() + "/malformed_volumes";
  ASSERT_TRUE(fs::is_directory(dir)) << "run scripts/make_malformed_volumes.py";
  size_t n = 0;
  for (const fs::path& p : filesIn(dir)) {
    if (!engine::isVolumePath(p.string()) || fs::is_directory(p)) continue;  // detached .raw data files
    ++n;
    std::string name = p.filename().string();
    try {
      engine::Volume v = engine::readVolume(p.string());
      ADD_FAILURE() << name << " was read as " << v.nx << "x" << v.ny << "x" << v.nz;
    } catch (const engine::IoError& e) {
      std::string what = e.what();
      std::printf("%-40s %s\n", name.c_str(), what.substr(what.find(": ") + 2).c_str());
      EXPECT_NE(what.find(name), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
    // The same bytes from memory (the fuzzer's path) are refused too.
    std::string ext = p.extension() == ".gz" ? "inr" : p.extension().string().substr(1);
    if (ext == "nhdr") ext = "nrrd";
    if (ext == "mhd") ext = "mha";
    EXPECT_THROW(engine::readVolumeFromMemory(slurp(p.string()), ext, name), engine::IoError) << name;
  }
  EXPECT_GT(n, size_t(60));
}

TEST(VolumeIo, RefusesMissingFileAndUnknownExtension) {
  EXPECT_THROW(engine::readVolume("/nonexistent/ct.nrrd"), engine::IoError);
  EXPECT_THROW(engine::readVolume(test::skullCtPath() + ".vtk"), engine::IoError);
  EXPECT_THROW(engine::readVolumeFromMemory("x", "vtk"), engine::IoError);
}

// Every prefix of a valid file is refused, never read past its end (truncation at any byte).
TEST(VolumeIo, RefusesEveryTruncationOfSmallFiles) {
  std::string dir = test::scratchDir("volume_io_truncations");
  engine::Volume v = rampVolume(3, 2, 2);
  for (const char* name : {"v.inr", "v.inr.gz", "v.nrrd", "v.mha"}) {
    std::string path = dir + "/" + name;
    engine::writeVolume(v, path);
    std::string bytes = slurp(path);
    std::string ext = std::string(name).substr(2);
    for (size_t len = 0; len < bytes.size(); ++len) {
      EXPECT_THROW(engine::readVolumeFromMemory(std::string_view(bytes).substr(0, len), ext), engine::IoError)
          << name << " cut at " << len;
    }
    expectSameVolume(engine::readVolumeFromMemory(bytes, ext), v);
  }
}
