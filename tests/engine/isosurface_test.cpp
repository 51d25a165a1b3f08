// Marching cubes: every case closed and manifold, random fields, a sphere, the real CT skull.
#include "engine/isosurface.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <glm/geometric.hpp>

#include "engine/default_data.h"
#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"
#include "engine/volume_io.h"
#include "test_support.h"

using namespace engine;

namespace {

Volume grid(int n, const std::function<float(int, int, int)>& f, Vec3 spacing = Vec3(1.0)) {
  Volume v;
  v.nx = v.ny = v.nz = n;
  v.spacing = spacing;
  v.values.resize(v.nVoxels());
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) v.values[v.index(i, j, k)] = f(i, j, k);
  return v;
}

// The promises of extractIsosurface, checked on one mesh.
void expectCleanSolid(const TriMesh& m) {
  const MeshAdjacency adj(m);
  EXPECT_TRUE(adj.isClosed());
  EXPECT_TRUE(adj.isManifold()) << adj.nNonManifoldVertices() << " non-manifold vertices";
  EXPECT_TRUE(adj.isConsistentlyOriented());
  EXPECT_EQ(nDegenerateTriangles(m), 0u);
  EXPECT_GT(signedVolume(m), 0.0);  // outward
  const size_t nComponents = connectedComponents(m, adj).count;
  // Every component is closed and outward on its own too: the sum of volumes hides no inside-out part.
  TriMesh copy = m;
  EXPECT_EQ(orientOutward(copy).flipped, 0u) << nComponents << " components";
}

}  // namespace

TEST(Isosurface, EveryCubeCaseIsClosedManifoldAndOutward) {
  // A 2x2x2 volume is one cell: the corners' inside bits are the case number.
  for (int mask = 1; mask < 255; ++mask) {
    SCOPED_TRACE(mask);
    const Volume v = grid(2, [&](int i, int j, int k) { return (mask >> (i | j << 1 | k << 2) & 1) ? 1.0f : -1.0f; });
    const TriMesh m = extractIsosurface(v, {0.0, 1});
    ASSERT_FALSE(m.empty());
    expectCleanSolid(m);
  }
}

TEST(Isosurface, RandomFieldsGiveCleanSolids) {
  // why: random values exercise every case and all its neighbours, ambiguous faces included.
  for (int seed = 0; seed < 60; ++seed) {
    SCOPED_TRACE(seed);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    const Volume v = grid(9, [&](int, int, int) { return u(rng); });
    for (int threads : {1, 2}) {
      const TriMesh m = extractIsosurface(v, {0.0, threads});
      expectCleanSolid(m);
    }
  }
}

TEST(Isosurface, SamplesExactlyAtTheIsoValueAndNaNsStayClean) {
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> u(-1, 1);
  Volume v = grid(10, [&](int, int, int) { return float(u(rng)); });  // a third of the samples equal iso
  v.values[17] = std::nanf("");
  const TriMesh m = extractIsosurface(v, {0.0, 2});
  expectCleanSolid(m);
  EXPECT_GE(edgeStats(m).min, kMinEdgeFraction * 0.99);  // why: vertices keep 1% of a voxel from grid points
}

TEST(Isosurface, SphereVolumeAndDistance) {
  const double r = 20.0, h = 0.5;
  const Volume v = grid(100, [&](int i, int j, int k) {
    return float(r - glm::length(Vec3(i, j, k) * h - Vec3(25.0)));
  }, Vec3(h));
  const TriMesh m = extractIsosurface(v, {0.0, 2});
  expectCleanSolid(m);
  EXPECT_EQ(connectedComponents(m, MeshAdjacency(m)).count, 1u);
  const double exact = 4.0 / 3.0 * M_PI * r * r * r;
  EXPECT_NEAR(signedVolume(m), exact, 0.005 * exact);  // why: chords of a 0.5 mm grid lose ~0.1%
  double worst = 0;
  for (const Vec3& p : m.positions) worst = std::max(worst, std::abs(glm::length(p - Vec3(25.0)) - r));
  EXPECT_LT(worst, 0.02);  // why: linear interpolation of an exact distance field is exact on edges
}

TEST(Isosurface, BoneTouchingTheBorderIsClosedThere) {
  const Volume full = grid(5, [](int, int, int) { return 1.0f; });
  const TriMesh m = extractIsosurface(full, {0.0, 2});
  expectCleanSolid(m);
  // why: the surface closes half a voxel outside the outermost samples: a 5 mm cube of side 4 + 1.
  EXPECT_NEAR(m.bounds().size().x, 5.0, 1e-12);
  EXPECT_TRUE(extractIsosurface(full, {2.0, 2}).empty());  // nothing reaches iso 2
}

TEST(Isosurface, ThreadCountDoesNotChangeTheMesh) {
  const Volume ct = readVolume(test::skullCtPath());
  const TriMesh one = extractIsosurface(ct, {kDefaultSkullIso, 1});
  const TriMesh two = extractIsosurface(ct, {kDefaultSkullIso, 2});
  EXPECT_EQ(one.nVertices(), two.nVertices());
  EXPECT_EQ(one.nTriangles(), two.nTriangles());
  EXPECT_NEAR(signedVolume(one), signedVolume(two), 1e-9 * signedVolume(one));
  expectCleanSolid(two);
}

TEST(Isosurface, RealCtSkullHasTheSizeOfASkull) {
  const Volume ct = readVolume(test::skullCtPath());
  for (int upsample : {1, 2}) {
    SCOPED_TRACE(upsample);
    const Volume v = upsample == 1 ? ct
                                   : resampleTrilinear(ct, (ct.nx - 1) * upsample + 1, (ct.ny - 1) * upsample + 1,
                                                       (ct.nz - 1) * upsample + 1);
    const TriMesh m = extractIsosurface(v, {kDefaultSkullIso, 2});
    expectCleanSolid(m);
    const Vec3 size = m.bounds().size();
    std::printf("skull x%d: %zu triangles, %.1f x %.1f x %.1f mm\n", upsample, m.nTriangles(), size.x, size.y, size.z);
    for (int a = 0; a < 3; ++a) {
      EXPECT_GT(size[a], 120.0);  // why: an adult head is 14 to 22 cm along each axis
      EXPECT_LT(size[a], 260.0);
    }
  }
}

TEST(Isosurface, TrilinearResamplingReproducesLinearFields) {
  const Volume v = grid(8, [](int i, int j, int k) { return float(i + 2 * j - 3 * k); }, Vec3(2.0, 1.0, 0.5));
  const Volume r = resampleTrilinear(v, 15, 15, 15);
  EXPECT_DOUBLE_EQ(r.spacing.x, 1.0);
  EXPECT_DOUBLE_EQ(r.spacing.z, 0.25);
  for (int k = 0; k < 15; ++k)
    for (int j = 0; j < 15; ++j)
      for (int i = 0; i < 15; ++i) EXPECT_NEAR(r.at(i, j, k), 0.5 * i + j - 1.5 * k, 1e-5);
  EXPECT_EQ(resampleTrilinear(v, 8, 8, 8), v);
}
