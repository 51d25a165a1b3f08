// Connectivity: half-edge opposites, borders, components, welding, orientation repair.
#include "engine/mesh_topology.h"

#include <gtest/gtest.h>

#include "engine/mesh_io.h"
#include "engine/mesh_measures.h"
#include "test_shapes.h"
#include "test_support.h"

using namespace engine;

namespace {

TriMesh tetrahedron() {
  TriMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};  // outward
  return m;
}

// A second tetrahedron mirrored through vertex 0: two closed solids sharing only that vertex.
TriMesh twoTetrahedraTipToTip() {
  TriMesh m = tetrahedron();
  const TriMesh t = tetrahedron();
  for (int i = 1; i < 4; ++i) m.positions.push_back(-t.positions[i]);
  for (Tri tri : t.triangles) {
    for (uint32_t& v : tri) v = v == 0 ? 0 : v + 3;
    std::swap(tri[1], tri[2]);  // mirroring turns the triangles inside out; turn them back
    m.triangles.push_back(tri);
  }
  return m;
}

}  // namespace

TEST(MeshTopology, TetrahedronIsClosedOrientedOneComponent) {
  const TriMesh m = tetrahedron();
  const MeshAdjacency adj(m);
  EXPECT_EQ(adj.nEdges(), 6u);  // why: a tetrahedron has 6 edges, each of two triangles
  EXPECT_TRUE(adj.isClosed());
  EXPECT_TRUE(adj.isManifold());
  EXPECT_TRUE(adj.isConsistentlyOriented());
  for (uint32_t h = 0; h < adj.nHalfEdges(); ++h) {
    ASSERT_LT(adj.opposite(h), kNonManifold);
    EXPECT_EQ(adj.opposite(adj.opposite(h)), h);
  }
  EXPECT_EQ(connectedComponents(m, adj).count, 1u);
  EXPECT_TRUE(boundaryLoops(m, adj).empty());
  EXPECT_GT(signedVolume(m), 0.0);
  const VertexRings rings = vertexRings(m);
  for (uint32_t v = 0; v < 4; ++v) EXPECT_EQ(rings.offsets[v + 1] - rings.offsets[v], 3u);
}

TEST(MeshTopology, OneFlippedTriangleGivesThreeInconsistentEdgesAndIsRepaired) {
  TriMesh m = tetrahedron();
  std::swap(m.triangles[2][1], m.triangles[2][2]);
  EXPECT_EQ(MeshAdjacency(m).nInconsistentEdges(), 3u);  // why: each of its three edges now runs both ways alike
  const OrientResult r = orientOutward(m);
  EXPECT_TRUE(r.orientable);
  EXPECT_EQ(r.flipped, 1u);
  EXPECT_TRUE(MeshAdjacency(m).isConsistentlyOriented());
  EXPECT_EQ(m, tetrahedron());
}

TEST(MeshTopology, InsideOutMeshIsTurnedOutward) {
  TriMesh m = tetrahedron();
  for (Tri& t : m.triangles) std::swap(t[1], t[2]);
  ASSERT_LT(signedVolume(m), 0.0);
  const OrientResult r = orientOutward(m);
  EXPECT_EQ(r.flipped, 4u);
  EXPECT_NEAR(signedVolume(m), 1.0 / 6.0, 1e-15);
}

TEST(MeshTopology, BordersOfATriangleAndAQuad) {
  TriMesh tri;
  tri.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  tri.triangles = {{0, 1, 2}};
  MeshAdjacency a(tri);
  EXPECT_EQ(a.nBoundaryEdges(), 3u);
  EXPECT_FALSE(a.isClosed());
  auto loops = boundaryLoops(tri, a);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(loops[0], (std::vector<uint32_t>{0, 1, 2}));

  TriMesh quad;
  quad.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  quad.triangles = {{0, 1, 2}, {0, 2, 3}};
  MeshAdjacency b(quad);
  EXPECT_EQ(b.nEdges(), 5u);
  EXPECT_EQ(b.nBoundaryEdges(), 4u);
  loops = boundaryLoops(quad, b);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(loops[0].size(), 4u);
}

TEST(MeshTopology, EdgeOfThreeTrianglesIsNonManifold) {
  TriMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  m.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  const MeshAdjacency adj(m);
  EXPECT_EQ(adj.nNonManifoldEdges(), 1u);
  EXPECT_FALSE(adj.isClosed());
  EXPECT_FALSE(adj.isManifold());
  EXPECT_EQ(connectedComponents(m, adj).count, 1u);  // why: all three share the edge
  TriMesh copy = m;
  EXPECT_FALSE(orientOutward(copy).orientable);
}

TEST(MeshTopology, TwoTetrahedraSharingAVertexMakeANonManifoldVertex) {
  TriMesh m = twoTetrahedraTipToTip();
  const MeshAdjacency adj(m);
  EXPECT_EQ(adj.nNonManifoldEdges(), 0u);
  EXPECT_EQ(adj.nNonManifoldVertices(), 1u);
  EXPECT_TRUE(adj.isClosed());
  EXPECT_FALSE(adj.isManifold());
  EXPECT_EQ(connectedComponents(m, adj).count, 2u);  // why: components are joined by edges, not vertices
  EXPECT_NEAR(signedVolume(m), 2.0 / 6.0, 1e-15);
}

TEST(MeshTopology, WeldingATriangleSoupGivesTheClosedCube) {
  // A cube as 12 triangles with 36 separate corners, the way STL stores it.
  const Vec3 c[8] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  const Tri faces[12] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                         {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  TriMesh soup;
  for (const Tri& f : faces) {
    const uint32_t base = uint32_t(soup.positions.size());
    for (uint32_t v : f) soup.positions.push_back(c[v]);
    soup.triangles.push_back({base, base + 1, base + 2});
  }
  EXPECT_EQ(MeshAdjacency(soup).nBoundaryEdges(), 36u);
  TriMesh welded = soup;
  EXPECT_EQ(weldVertices(welded), 28u);  // why: 36 corners, 8 distinct
  EXPECT_EQ(welded.nVertices(), 8u);
  const MeshAdjacency adj(welded);
  EXPECT_TRUE(adj.isClosed());
  EXPECT_TRUE(adj.isConsistentlyOriented());
  EXPECT_DOUBLE_EQ(signedVolume(welded), 1.0);

  // Corners off by 1e-7 mm merge only with a tolerance.
  TriMesh noisy = soup;
  for (size_t i = 0; i < noisy.positions.size(); ++i) noisy.positions[i].x += 1e-7 * double(i % 3);
  TriMesh exact = noisy;
  weldVertices(exact);
  EXPECT_GT(exact.nVertices(), 8u);
  weldVertices(noisy, 1e-6);
  EXPECT_EQ(noisy.nVertices(), 8u);
  EXPECT_TRUE(MeshAdjacency(noisy).isClosed());
}

TEST(MeshTopology, RealClosedMeshesHaveNoBorderAndEulerCharacteristicPerComponent) {
  for (const std::string& path : test::closedMeshPaths()) {
    SCOPED_TRACE(test::meshName(path));
    const TriMesh m = readMesh(path);
    const MeshAdjacency adj(m);
    EXPECT_TRUE(adj.isClosed());
    EXPECT_TRUE(adj.isManifold());
    EXPECT_TRUE(adj.isConsistentlyOriented());
    EXPECT_TRUE(boundaryLoops(m, adj).empty());
    // why: on a closed triangle mesh 2E = 3F exactly, since every edge has two triangles.
    EXPECT_EQ(2 * adj.nEdges(), 3 * m.nTriangles());
  }
}

TEST(MeshTopology, RealOpenMeshesBorderLoopsCoverEveryBorderEdge) {
  for (const std::string& path : test::openMeshPaths()) {
    SCOPED_TRACE(test::meshName(path));
    const TriMesh m = readMesh(path);
    const MeshAdjacency adj(m);
    ASSERT_GT(adj.nBoundaryEdges(), 0u);
    size_t loopEdges = 0;
    for (const auto& loop : boundaryLoops(m, adj)) loopEdges += loop.size();
    EXPECT_EQ(loopEdges, adj.nBoundaryEdges());
  }
}

TEST(MeshTopology, ShuffledRealMeshesAreRepairedToConsistentOutwardOrientation) {
  for (const std::string& path : test::inconsistentlyOrientedMeshPaths()) {
    SCOPED_TRACE(test::meshName(path));
    TriMesh m = readMesh(path);
    ASSERT_FALSE(MeshAdjacency(m).isConsistentlyOriented());
    const OrientResult r = orientOutward(m);
    EXPECT_TRUE(r.orientable);
    EXPECT_GT(r.flipped, 0u);
    EXPECT_TRUE(MeshAdjacency(m).isConsistentlyOriented());
    EXPECT_GT(signedVolume(m), 0.0);
  }
}

TEST(MeshTopology, ACavityInsideASolidFacesInward) {
  // A tetrahedron with a small tetrahedral air pocket inside: the pocket's triangles face into it.
  TriMesh m = tetrahedron();
  for (Vec3& p : m.positions) p *= 10.0;
  TriMesh pocket = tetrahedron();
  const uint32_t base = uint32_t(m.positions.size());
  for (const Vec3& p : pocket.positions) m.positions.push_back(Vec3(1.0) + p);
  for (Tri t : pocket.triangles) m.triangles.push_back({base + t[0], base + t[2], base + t[1]});  // inward
  const double expected = 1000.0 / 6.0 - 1.0 / 6.0;
  ASSERT_NEAR(signedVolume(m), expected, 1e-12);
  TriMesh repaired = m;
  EXPECT_EQ(orientOutward(repaired).flipped, 0u);  // why: already right; a pocket is not inside-out
  EXPECT_EQ(repaired, m);
  // Turned the wrong way, both shells are put right.
  for (Tri& t : m.triangles) std::swap(t[1], t[2]);
  EXPECT_EQ(orientOutward(m).flipped, 8u);
  EXPECT_NEAR(signedVolume(m), expected, 1e-12);
}

TEST(MeshTopology, SplittingANonManifoldVertexGivesEachFanItsOwnCopy) {
  TriMesh m = twoTetrahedraTipToTip();
  ASSERT_EQ(MeshAdjacency(m).nNonManifoldVertices(), 1u);
  const double volume = signedVolume(m);
  EXPECT_EQ(splitNonManifoldVertices(m), 1u);  // why: two fans at vertex 0, one gets a copy
  EXPECT_EQ(m.nVertices(), 8u);
  const MeshAdjacency adj(m);
  EXPECT_EQ(adj.nNonManifoldVertices(), 0u);
  EXPECT_TRUE(adj.isClosed());
  EXPECT_EQ(signedVolume(m), volume);  // the copy sits at the same position
  EXPECT_EQ(splitNonManifoldVertices(m), 0u);
}

// Why: the haptics benchmarks cut a patch out of the skull this way; the patch keeps only its vertices.
TEST(TrianglesAround, KeepsTheTrianglesWhoseCentroidIsNearAndOnlyTheirVertices) {
  const engine::TriMesh box = test::box(engine::Vec3(0.0), engine::Vec3(1.0));
  // The z = 1 face's two centroids lie 0.31 mm from (0.5, 0.5, 1.2), the side faces' 0.75 mm or more:
  // a radius of 0.5 takes the top face only.
  const engine::TriMesh top = engine::trianglesAround(box, {0.5, 0.5, 1.2}, 0.5);
  EXPECT_EQ(top.nTriangles(), 2u);
  EXPECT_EQ(top.nVertices(), 4u);
  for (const engine::Vec3& p : top.positions) EXPECT_EQ(p.z, 1.0);
  EXPECT_EQ(engine::trianglesAround(box, {0.5, 0.5, 0.5}, 10.0).nTriangles(), 12u);
  EXPECT_TRUE(engine::trianglesAround(box, {9.0, 9.0, 9.0}, 1.0).empty());
}
