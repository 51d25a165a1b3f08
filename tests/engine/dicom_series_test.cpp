// Tests of engine/src/dicom_series.cpp and engine/src/dicom_volume.cpp: the series of a real DICOMDIR
// (pydicom's dicomdirtests, made by DCMTK from PCIR's sets), a folder holding a bone series, a soft-tissue
// series and a scout, the automatic choice and --series, and missing slices.

#include "engine/dicom_series.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "engine/dicom_volume.h"
#include "engine/dicom_write.h"
#include "engine/error.h"
#include "engine/volume_io.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace {

const std::string kDicomDirTests = "/usr/lib/python3/dist-packages/pydicom/data/test_files/dicomdirtests";

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const engine::IoError& e) {
    return e.what();
  }
  return "";
}

void print(const std::vector<engine::DicomSeries>& all) {
  for (const engine::DicomSeries& s : all) {
    std::printf("  %-52s %3zu slices %-8s %ux%u %s%s\n", s.label().c_str(), s.slices.size(), s.orientation.c_str(),
                s.columns, s.rows, s.isLocalizer() ? "localizer: " : "", s.localizer.c_str());
  }
}

// The real CT in HU with an origin, a few slices thick.
engine::Volume skullInHu(int slices) {
  engine::Volume ct = engine::readVolume(test::skullCtPath());
  engine::Volume v = ct;
  v.nz = slices;
  v.values.assign(ct.values.begin() + ptrdiff_t(ct.index(0, 0, 20)),
                  ct.values.begin() + ptrdiff_t(ct.index(0, 0, 20 + slices)));
  for (float& x : v.values) x = std::round(x * 300.0f - 1024.0f);
  v.origin = {-120.0, -110.0, 30.0};
  return v;
}

// A folder as a CT scanner exports it: a scout (series 1), the bone kernel (series 2) and the soft-tissue
// kernel (series 3) of one acquisition, same slices, soft-tissue values 7 HU off so the two can be told apart.
std::string hospitalFolder() {
  const std::string dir = test::scratchDir("dicom_series_hospital");
  const engine::Volume bone = skullInHu(12);
  engine::Volume soft = bone;
  for (float& x : soft.values) x += 7.0f;
  engine::DicomWriteOptions o;
  o.studyUid = "1.2.826.0.1.3680043.8.498.1";
  o.seriesNumber = 2;
  o.description = "Head 1.0 H70h";
  o.kernel = "H70h";
  o.fileStem = "bone";
  engine::writeDicomSeries(bone, dir, o);
  o.seriesNumber = 3;
  o.description = "Head 1.0";  // the kernel alone says soft tissue
  o.kernel = "H30s";
  o.fileStem = "soft";
  o.syntax = engine::DicomTransferSyntax::JpegLsLossless;
  engine::writeDicomSeries(soft, dir, o);
  // The scout: one coronal projection image, ImageType LOCALIZER.
  engine::Volume scout;
  scout.nx = 64;
  scout.ny = 48;
  scout.nz = 1;
  scout.spacing = {4.0, 4.0, 1.0};
  scout.values.assign(scout.nVoxels(), 0.0f);
  o = engine::DicomWriteOptions{};
  o.studyUid = "1.2.826.0.1.3680043.8.498.1";
  o.seriesNumber = 1;
  o.description = "Topogram 0.6 T20f";
  o.imageType = "ORIGINAL\\PRIMARY\\LOCALIZER";
  o.fileStem = "scout";
  o.rowCosine = {1, 0, 0};
  o.columnCosine = {0, 0, -1};
  o.slicePositions = {{-128.0, 0.0, 100.0}};
  engine::writeDicomSeries(scout, dir, o);
  return dir;
}

}  // namespace

// === A real DICOMDIR from another program

// dicomdirtests: three patients, CR radiographs (no geometry), a head CT series whose first slice lies 202 mm
// from the other three, a two-image CT scout (LOCALIZER), a five-slice CT series every 2.5 mm, MR pilots.
TEST(DicomSeries, RealDicomDirListsItsSeriesAndPicksTheFiveSliceCt) {
  if (!fs::exists(kDicomDirTests + "/DICOMDIR")) SKULLCUT_SKIP() << "apt-get install python3-pydicom (its test files)";
  const std::vector<engine::DicomSeries> all = engine::scanDicomSeries(kDicomDirTests + "/DICOMDIR");
  print(all);
  size_t images = 0;
  for (const engine::DicomSeries& s : all) images += s.slices.size();
  EXPECT_EQ(images, 31u);  // the README's hierarchy lists 31 images
  const auto byDescription = [&](const std::string& d) {
    return std::find_if(all.begin(), all.end(), [&](const engine::DicomSeries& s) { return s.description == d; });
  };
  ASSERT_NE(byDescription("Scout"), all.end());
  EXPECT_TRUE(byDescription("Scout")->isLocalizer());
  EXPECT_EQ(byDescription("SmartScore - Gated 0.5 sec")->slices.size(), 5u);
  EXPECT_NEAR(byDescription("SmartScore - Gated 0.5 sec")->sliceSpacing, 2.5, 1e-4);

  const engine::DicomSeriesChoice choice = engine::chooseDicomSeries(all, "", kDicomDirTests);
  std::printf("picked: %s\n", choice.reason.c_str());
  EXPECT_EQ(all[choice.index].number, 5);
  EXPECT_NE(choice.reason.find("5 slices"), std::string::npos);
  EXPECT_NE(choice.reason.find("localizer"), std::string::npos);

  // The folder with the DICOMDIR, the DICOMDIR itself and its implicit-VR and big-endian copies agree.
  const engine::DicomVolume v = engine::readDicomVolume(kDicomDirTests);
  EXPECT_EQ(v.series.number, 5);
  EXPECT_EQ(v.volume.nx, 16);
  EXPECT_EQ(v.volume.nz, 5);
  EXPECT_NEAR(v.volume.spacing.z, 2.5, 1e-4);
  for (const char* copy : {"DICOMDIR-implicit", "DICOMDIR-bigEnd"}) {
    const engine::DicomVolume w = engine::readDicomVolume(kDicomDirTests + "/" + copy);
    EXPECT_TRUE(w.volume == v.volume) << copy;
  }
  // Series numbers repeat across studies: a number naming several is refused, its UID is not.
  const std::string many = errorOf([&] { engine::readDicomVolume(kDicomDirTests, "2"); });
  std::printf("--series 2: %s\n", many.c_str());
  EXPECT_NE(many.find("give the UID"), std::string::npos) << many;
  const auto head = byDescription("Routine Brain");
  ASSERT_NE(head, all.end());
  const std::string gap = errorOf([&] { engine::readDicomVolume(kDicomDirTests, head->uid); });
  std::printf("--series %s: %s\n", head->uid.c_str(), gap.c_str());
  EXPECT_NE(gap.find("a gap of 202.5 mm"), std::string::npos) << gap;
  EXPECT_EQ(gap.find('\n'), std::string::npos);
}

// === A hospital folder: scout, bone and soft-tissue kernels

TEST(DicomSeries, TheBoneKernelIsPickedAndSeriesPicksTheOthers) {
  const std::string dir = hospitalFolder();
  const std::vector<engine::DicomSeries> all = engine::scanDicomSeries(dir);
  print(all);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_TRUE(all[0].isLocalizer());
  EXPECT_EQ(all[2].transferSyntax, "JPEG-LS Lossless Image Compression");

  const engine::DicomVolume picked = engine::readDicomVolume(dir);
  std::printf("picked: %s\n", picked.reason.c_str());
  EXPECT_EQ(picked.series.number, 2);
  EXPECT_NE(picked.reason.find("a bone kernel"), std::string::npos) << picked.reason;
  EXPECT_NE(picked.reason.find("soft-tissue kernel"), std::string::npos) << picked.reason;
  EXPECT_NE(picked.reason.find("localizer"), std::string::npos) << picked.reason;
  const engine::Volume bone = skullInHu(12);
  EXPECT_TRUE(picked.volume.values == bone.values);
  EXPECT_TRUE(picked.warnings.empty());

  const engine::DicomVolume soft = engine::readDicomVolume(dir, "3");
  EXPECT_EQ(soft.series.kernel, "H30s");
  EXPECT_EQ(soft.volume.values[1000], bone.values[1000] + 7.0f);
  const engine::DicomVolume scout = engine::readDicomVolume(dir, all[0].uid);
  EXPECT_EQ(scout.volume.nz, 48);  // coronal: its rows run down the patient's z
  EXPECT_EQ(scout.volume.ny, 1);

  const std::string none = errorOf([&] { engine::readDicomVolume(dir, "9"); });
  EXPECT_NE(none.find("no series 9"), std::string::npos) << none;
  EXPECT_NE(none.find("H30s"), std::string::npos) << none;  // the message lists what there is
}

TEST(DicomSeries, BoneKernelScores) {
  EXPECT_EQ(engine::boneKernelScore("BONE"), 1);
  EXPECT_EQ(engine::boneKernelScore("H70h"), 1);
  EXPECT_EQ(engine::boneKernelScore("Hr64"), 1);
  EXPECT_EQ(engine::boneKernelScore("H30s"), -1);
  EXPECT_EQ(engine::boneKernelScore("STANDARD"), -1);
  EXPECT_EQ(engine::boneKernelScore("FC30"), 0);  // says neither
  EXPECT_EQ(engine::boneKernelScore("Head 1.0 H70h"), 1);
}

// === Missing slices

TEST(DicomSeries, OneMissingSliceIsInterpolatedFiveAreRefused) {
  const engine::Volume full = skullInHu(16);
  const auto writeWithout = [&](const std::string& name, int from, int count) {
    const std::string dir = test::scratchDir(name);
    engine::Volume v = full;
    v.nz = full.nz - count;
    v.values.clear();
    engine::DicomWriteOptions o;
    for (int k = 0; k < full.nz; ++k) {
      if (k >= from && k < from + count) continue;
      v.values.insert(v.values.end(), full.values.begin() + ptrdiff_t(full.index(0, 0, k)),
                      full.values.begin() + ptrdiff_t(full.index(0, 0, k + 1)));
      o.slicePositions.push_back(full.position(0, 0, k));
    }
    engine::writeDicomSeries(v, dir, o);
    return dir;
  };
  const engine::DicomVolume one = engine::readDicomVolume(writeWithout("dicom_series_one_missing", 7, 1));
  ASSERT_EQ(one.warnings.size(), 1u);
  std::printf("one missing: %s\n", one.warnings[0].c_str());
  EXPECT_NE(one.warnings[0].find("1 missing slice(s) interpolated"), std::string::npos);
  EXPECT_NE(one.warnings[0].find(".dcm and slice_"), std::string::npos);  // names both neighbours
  ASSERT_EQ(one.volume.nz, full.nz);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(one.volume.spacing[a], full.spacing[a], 1e-9);
  for (int k : {0, 6, 8, 15}) EXPECT_EQ(one.volume.at(20, 30, k), full.at(20, 30, k)) << k;
  for (int i = 0; i < full.nx; i += 7) {  // the interpolated slice is the mean of its neighbours
    EXPECT_FLOAT_EQ(one.volume.at(i, 32, 7), 0.5f * (full.at(i, 32, 6) + full.at(i, 32, 8))) << i;
  }
  const std::string five = errorOf([&] { engine::readDicomVolume(writeWithout("dicom_series_five_missing", 5, 5)); });
  std::printf("five missing: %s\n", five.c_str());
  EXPECT_NE(five.find("a gap of 21.9 mm"), std::string::npos) << five;  // 6 x 3.65079 mm
  EXPECT_NE(five.find("about 5 slices missing"), std::string::npos) << five;
  EXPECT_EQ(five.find('\n'), std::string::npos);
}
