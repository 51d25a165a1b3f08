// Tests of engine/src/draw_mesh.cpp: the full DrawMesh holds exactly the mesh's triangles whatever their
// order, and the proxy is a much smaller mesh made of the full one's vertices.

#include "engine/draw_mesh.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <set>

#include "engine/phantom.h"
#include "test_shapes.h"

namespace {

using namespace engine;

using Corner = std::array<float, 3>;
using Triangle = std::array<Corner, 3>;

Corner corner(const DrawMesh& d, uint32_t v) {
  const float* p = &d.vertices[size_t(v) * DrawMesh::kFloatsPerVertex];
  return {p[0], p[1], p[2]};
}

// Triangles by their corners' positions, rotated so the smallest corner comes first (the winding kept).
std::multiset<Triangle> triangles(const DrawMesh& d) {
  std::multiset<Triangle> out;
  for (size_t t = 0; t < d.nTriangles(); ++t) {
    Triangle tri{corner(d, d.indices[3 * t]), corner(d, d.indices[3 * t + 1]), corner(d, d.indices[3 * t + 2])};
    while (!(tri[0] <= tri[1] && tri[0] <= tri[2])) tri = {tri[1], tri[2], tri[0]};
    out.insert(tri);
  }
  return out;
}

TEST(DrawMesh, TheOptimisedOrderHoldsTheSameTrianglesWithUnitNormals) {
  const TriMesh mesh = test::icosphere(4, 30.0);  // 5120 triangles
  const DrawMesh plain = makeDrawMesh(mesh, false), ordered = makeDrawMesh(mesh, true);
  EXPECT_EQ(plain.nVertices(), mesh.nVertices());
  EXPECT_EQ(plain.nTriangles(), mesh.nTriangles());
  // The mesh's own order: its indices, one for one.
  for (size_t t = 0; t < mesh.nTriangles(); ++t)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(plain.indices[3 * t + k], mesh.triangles[t][k]);
  EXPECT_EQ(ordered.nVertices(), mesh.nVertices());  // every vertex is used, none dropped
  EXPECT_NE(ordered.indices, plain.indices);          // the cache order is another one ...
  EXPECT_EQ(triangles(ordered), triangles(plain));    // ... of the same triangles, wound the same way
  for (size_t v = 0; v < ordered.nVertices(); ++v) {
    const float* n = &ordered.vertices[v * DrawMesh::kFloatsPerVertex + 3];
    EXPECT_NEAR(std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), 1.0, 1e-5);
  }
  // On a sphere about the origin the smooth normal points along the position.
  const float* p = &ordered.vertices[0];
  EXPECT_NEAR((p[0] * p[3] + p[1] * p[4] + p[2] * p[5]) / 30.0, 1.0, 1e-2);
}

TEST(DrawMesh, TheProxyOfTheSkullPhantomHasFarFewerTrianglesOfItsOwnVertices) {
  const TriMesh phantom = skullPhantom();
  const DrawMesh full = makeDrawMesh(phantom, true);
  const DrawMesh proxy = makeProxyDrawMesh(full);
  std::printf("phantom: %zu triangles, proxy %zu\n", full.nTriangles(), proxy.nTriangles());
  ASSERT_GT(full.nTriangles(), ProxyParams{}.minTriangles);
  // The target is a tenth (or 60k); the error bound may stop it earlier, but never near the full count.
  EXPECT_LT(proxy.nTriangles(), full.nTriangles() / 4);
  EXPECT_GT(proxy.nTriangles(), 1000u);
  // Every proxy vertex is one of the full mesh's, with its position and normal (the full mesh's shading).
  std::set<std::array<float, 6>> fullVertices;
  for (size_t v = 0; v < full.nVertices(); ++v) {
    std::array<float, 6> a;
    std::copy_n(&full.vertices[v * 6], 6, a.begin());
    fullVertices.insert(a);
  }
  for (size_t v = 0; v < proxy.nVertices(); ++v) {
    std::array<float, 6> a;
    std::copy_n(&proxy.vertices[v * 6], 6, a.begin());
    ASSERT_TRUE(fullVertices.count(a)) << "proxy vertex " << v << " is not a vertex of the full mesh";
  }
  for (uint32_t i : proxy.indices) ASSERT_LT(i, proxy.nVertices());
}

TEST(DrawMesh, ASmallMeshGetsNoProxy) {
  // 20480 triangles: under minTriangles, it draws fast enough as it is.
  const DrawMesh full = makeDrawMesh(test::icosphere(5, 30.0), true);
  EXPECT_TRUE(makeProxyDrawMesh(full).indices.empty());
  ProxyParams p;
  p.minTriangles = 1000;
  p.targetTriangles = 2000;
  p.maxError = 0.05;
  const DrawMesh proxy = makeProxyDrawMesh(full, p);
  EXPECT_LT(proxy.nTriangles(), full.nTriangles() / 4);
  EXPECT_GE(proxy.nTriangles(), 500u);  // a sphere of 2000 triangles, not a shrunken handful
}

}  // namespace
