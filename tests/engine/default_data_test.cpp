// The default skull: read from libcgal-demo's archive, meshed once, cached, rebuilt when damaged.
#include "engine/default_data.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "engine/error.h"
#include "engine/isosurface.h"
#include "engine/mesh_io.h"
#include "engine/mesh_measures.h"
#include "engine/volume_io.h"
#include "test_support.h"

using namespace engine;
namespace fs = std::filesystem;

class DefaultData : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::scratchDir("default-data-cache");
    ::setenv("XDG_CACHE_HOME", dir_.c_str(), 1);
  }
  void TearDown() override { ::unsetenv("XDG_CACHE_HOME"); }
  std::string dir_;
};

TEST_F(DefaultData, ReadsTheCtFromTheArchive) {
  const std::string bytes = readTarGzMember(SKULLCUT_CGAL_DATA_TARBALL_FOR_TESTS, "data/images/skull_2.9.inr");
  EXPECT_EQ(bytes.size(), 256u + 64u * 64u * 64u * 4u);  // why: a 256-byte header and 64^3 floats
  EXPECT_EQ(bytes.substr(0, 13), "#INRIMAGE-4#{");
  EXPECT_THROW(readTarGzMember(SKULLCUT_CGAL_DATA_TARBALL_FOR_TESTS, "data/no-such-file"), IoError);
  EXPECT_THROW(readTarGzMember(dir_ + "/missing.tar.gz", "x"), IoError);
}

TEST_F(DefaultData, SkullIsMeshedOnceCachedAndRebuiltWhenDamaged) {
  const std::string ct = defaultSkullCtPath();
  EXPECT_TRUE(fs::exists(ct));
  EXPECT_EQ(fs::path(ct).parent_path(), fs::path(dir_) / "skullcut");
  const TriMesh first = defaultSkullMesh();
  EXPECT_TRUE(meshInfo(first).closed);
  size_t cached = 0;
  for (const auto& e : fs::directory_iterator(fs::path(dir_) / "skullcut"))
    if (e.path().extension() == ".off") ++cached;
  EXPECT_EQ(cached, 1u);
  const TriMesh second = defaultSkullMesh();  // from the cache: the exact same mesh
  EXPECT_EQ(first, second);
  // A truncated cache is rebuilt, not trusted.
  for (const auto& e : fs::directory_iterator(fs::path(dir_) / "skullcut"))
    if (e.path().extension() == ".off") fs::resize_file(e.path(), 1000);
  EXPECT_EQ(defaultSkullMesh(), first);
  // It is the cache that answers the second call: a valid mesh put in its place is what comes back.
  TriMesh tetrahedron;
  tetrahedron.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tetrahedron.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  std::vector<fs::path> offs;
  for (const auto& e : fs::directory_iterator(fs::path(dir_) / "skullcut"))
    if (e.path().extension() == ".off") offs.push_back(e.path());
  ASSERT_EQ(offs.size(), 1u);
  writeMesh(tetrahedron, offs[0].string(), MeshFormat::Off);
  EXPECT_EQ(defaultSkullMesh(), tetrahedron);
}

TEST_F(DefaultData, NamedInputs) {
  EXPECT_TRUE(isNamedInput("skull"));
  EXPECT_FALSE(isNamedInput("skull.ply"));
  const Volume ct = loadVolumeInput("skull-ct");
  EXPECT_EQ(ct.nx, 64);
  EXPECT_NEAR(ct.spacing.x, 3.94305, 1e-6);
  EXPECT_THROW(loadMeshInput(dir_ + "/nothing.stl"), IoError);
}
