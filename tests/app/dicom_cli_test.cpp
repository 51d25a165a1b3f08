// The DICOM command line as a user calls it: `skullcut info FOLDER` lists the series, `mesh` picks the bone
// series or the one --series names, `--iso auto` finds the bone threshold, and a plan's load step does both.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "app_support.h"
#include "engine/dicom_write.h"
#include "engine/volume_io.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace {

class DicomCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        test::scratchDir(std::string("dicom-cli-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    ::setenv("XDG_CACHE_HOME", (dir_ + "/cache").c_str(), 1);
  }
  void TearDown() override { ::unsetenv("XDG_CACHE_HOME"); }
  std::string dir_;
};

// The skull CT in HU: a scout (series 1), bone kernel (2) and soft-tissue kernel (3) of one acquisition.
std::string writeHospitalFolder(const std::string& dir) {
  engine::Volume hu = engine::readVolume(test::skullCtPath());
  for (float& x : hu.values) x = std::round(x * 300.0f - 1024.0f);
  engine::DicomWriteOptions o;
  o.seriesNumber = 2;
  o.description = "Head 1.0 H70h";
  o.kernel = "H70h";
  o.fileStem = "bone";
  engine::writeDicomSeries(hu, dir, o);
  o.seriesNumber = 3;
  o.description = "Head 1.0 H30s";
  o.kernel = "H30s";
  o.fileStem = "soft";
  o.syntax = engine::DicomTransferSyntax::Jpeg2000Lossless;
  engine::writeDicomSeries(hu, dir, o);
  engine::Volume scout;
  scout.nx = 32;
  scout.ny = 24;
  scout.nz = 1;
  scout.values.assign(scout.nVoxels(), -1000.0f);
  o = engine::DicomWriteOptions{};
  o.seriesNumber = 1;
  o.description = "Topogram";
  o.imageType = "ORIGINAL\\PRIMARY\\LOCALIZER";
  o.fileStem = "scout";
  o.columnCosine = {0, 0, -1};
  o.slicePositions = {{0.0, 100.0, 200.0}};
  engine::writeDicomSeries(scout, dir, o);
  return dir;
}

}  // namespace

TEST_F(DicomCli, InfoListsTheSeriesAndMeshPicksTheBoneKernel) {
  const std::string folder = writeHospitalFolder(dir_ + "/ct");
  const test::Result info = test::skullcut("info " + folder, dir_);
  ASSERT_EQ(info.code, 0) << info.err;
  std::printf("%s", info.out.c_str());
  for (const char* expected : {"3 series", "H70h", "H30s", "Topogram", "localizer: ImageType", "64x64",
                               "without --series, mesh reads series 2"})
    EXPECT_NE(info.out.find(expected), std::string::npos) << expected;

  const test::Result json = test::skullcut("info " + folder + " --json", dir_);
  ASSERT_EQ(json.code, 0) << json.err;
  const nlohmann::json j = nlohmann::json::parse(json.out);
  ASSERT_EQ(j["series"].size(), 3u);
  EXPECT_EQ(j["series"][1]["slices"], 64);
  EXPECT_EQ(j["series"][2]["transfer_syntax"], "JPEG 2000 Image Compression (Lossless Only)");
  EXPECT_FALSE(j["series"][0]["localizer"].is_null());
  EXPECT_EQ(j["picked"]["number"], 2);

  const test::Result bone = test::skullcut("mesh " + folder + " --iso 0 -o " + dir_ + "/bone.ply", dir_);
  ASSERT_EQ(bone.code, 0) << bone.err;
  EXPECT_NE(bone.err.find("read series 2 (CT, 'Head 1.0 H70h', kernel H70h): axial, 64 slices"), std::string::npos)
      << bone.err;
  const test::Result soft = test::skullcut("mesh " + folder + " --series 3 --iso 0 -o " + dir_ + "/soft.ply", dir_);
  ASSERT_EQ(soft.code, 0) << soft.err;
  EXPECT_NE(soft.err.find("read series 3 (CT, 'Head 1.0 H30s', kernel H30s): asked for"), std::string::npos);

  const test::Result none = test::skullcut("mesh " + folder + " --series 7 --iso 0 -o " + dir_ + "/x.ply", dir_);
  EXPECT_EQ(none.code, 1);
  ASSERT_EQ(test::errorLines(none.err).size(), 1u) << none.err;
  EXPECT_NE(none.err.find("no series 7"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ + "/x.ply"));
}

// skull_2.9.inr's bone is at 2.9; --iso auto must land in 2.5..3.5 and say where it landed.
TEST_F(DicomCli, IsoAutoOnTheRealCtFindsTheBoneThreshold) {
  const test::Result r = test::skullcut("mesh " + test::skullCtPath() + " --iso auto -o " + dir_ + "/skull.ply", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const size_t at = r.err.find("iso auto: ");
  ASSERT_NE(at, std::string::npos) << r.err;
  const double iso = std::atof(r.err.c_str() + at + 10);
  std::printf("mesh --iso auto: %g\n", iso);
  EXPECT_GE(iso, 2.5);
  EXPECT_LE(iso, 3.5);
  EXPECT_TRUE(fs::exists(dir_ + "/skull.ply"));
}

// A plan's load step takes "series" and "iso": "auto", and its report says what was read.
TEST_F(DicomCli, PlanLoadStepTakesSeriesAndIsoAuto) {
  const std::string folder = writeHospitalFolder(dir_ + "/ct");
  const nlohmann::json plan = {
      {"skullcut_plan", 1},
      {"steps", {{{"op", "load"}, {"input", folder}, {"series", 3}, {"iso", "auto"}, {"name", "soft"}}}}};
  std::ofstream(dir_ + "/plan.json") << plan.dump(2);
  const test::Result r = test::skullcut("plan " + dir_ + "/plan.json -o " + dir_ + "/out", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(dir_ + "/out/report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  const nlohmann::json& notes = report["steps"][0]["notes"];
  ASSERT_EQ(notes.size(), 2u) << report.dump(2);
  EXPECT_NE(notes[0].get<std::string>().find("series 3"), std::string::npos);
  EXPECT_NE(notes[1].get<std::string>().find("iso auto: "), std::string::npos);
}
