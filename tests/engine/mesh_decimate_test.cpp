// Tests of engine/src/mesh_decimate.cpp: quadric edge collapse keeps closed meshes closed, manifold, oriented and
// of the same genus, respects the error bound, leaves borders alone, and refuses non-manifold input.

#include "engine/mesh_decimate.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <utility>

#include <glm/geometric.hpp>

#include "engine/error.h"
#include "engine/isosurface.h"
#include "engine/mesh_io.h"
#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"
#include "engine/volume_io.h"
#include "test_shapes.h"
#include "test_support.h"

using test::addRadialNoise;
using test::icosphere;
using test::torus;

namespace {

using engine::Tri;
using engine::TriMesh;
using engine::Vec3;

size_t nUnusedVertices(const TriMesh& m) {
  std::vector<char> used(m.nVertices(), 0);
  for (const Tri& t : m.triangles)
    for (uint32_t v : t) used[v] = 1;
  return size_t(std::count(used.begin(), used.end(), 0));
}

// V - E + F over the vertices that triangles use (decimation drops unused ones).
long eulerCharacteristic(const TriMesh& m) {
  const engine::MeshAdjacency adj(m);
  return long(m.nVertices() - nUnusedVertices(m)) - long(adj.nEdges()) + long(m.nTriangles());
}

// The real CT skull (64^3, 3.9 mm voxels) resampled to n^3 and isosurfaced at bone (2.9): a closed bone mesh.
TriMesh ctSkull(int n) {
  const engine::Volume ct = engine::readVolume(test::skullCtPath());
  return engine::extractIsosurface(n == ct.nx ? ct : engine::resampleTrilinear(ct, n, n, n), {.iso = 2.9});
}

// Closest distance from p to triangle (a, b, c), after Ericson, "Real-Time Collision Detection", 5.1.5.
double pointTriangleDistance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return glm::length(p - a);
  const Vec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return glm::length(p - b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return glm::length(p - (a + d1 / (d1 - d3) * ab));
  const Vec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return glm::length(p - c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return glm::length(p - (a + d2 / (d2 - d6) * ac));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
    return glm::length(p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b)));
  const double denom = 1.0 / (va + vb + vc);
  return glm::length(p - (a + ab * (vb * denom) + ac * (vc * denom)));
}

// The largest distance from a vertex of `out` to the surface of `in` (brute force: keep the meshes small).
double maxVertexDistance(const TriMesh& out, const TriMesh& in) {
  double worst = 0;
  for (const Vec3& p : out.positions) {
    double best = HUGE_VAL;
    for (const Tri& t : in.triangles)
      best = std::min(best, pointTriangleDistance(p, in.positions[t[0]], in.positions[t[1]], in.positions[t[2]]));
    worst = std::max(worst, best);
  }
  return worst;
}

// What decimating a closed, manifold, oriented mesh must keep. Volume within volumeTolerance (relative).
void expectClosedInvariantsKept(const TriMesh& before, const TriMesh& after, double volumeTolerance) {
  const engine::MeshAdjacency adj(after);
  EXPECT_TRUE(adj.isClosed());
  EXPECT_TRUE(adj.isManifold()) << adj.nNonManifoldEdges() << " edges, " << adj.nNonManifoldVertices() << " vertices";
  EXPECT_TRUE(adj.isConsistentlyOriented()) << adj.nInconsistentEdges() << " inconsistent edges";
  EXPECT_EQ(eulerCharacteristic(after), eulerCharacteristic(before));
  EXPECT_EQ(engine::connectedComponents(after, adj).count,
            engine::connectedComponents(before, engine::MeshAdjacency(before)).count);
  EXPECT_EQ(engine::nDegenerateTriangles(after), 0u);
  EXPECT_EQ(nUnusedVertices(after), 0u);
  const double v0 = engine::signedVolume(before), v1 = engine::signedVolume(after);
  EXPECT_NEAR(v1, v0, volumeTolerance * std::abs(v0));
}

}  // namespace

// The libcgal-demo closed meshes, cut to a quarter of their triangles. Volume within 1% is the promise for
// finely meshed surfaces; below 5000 triangles a quarter is too coarse to hold the shape (the 12-triangle cube loses
// 88%, the thin bones 4%), so those are exempt from the volume and count checks, not from the topology ones.
TEST(DecimateTest, ClosedRealMeshesStayClosedManifoldOrientedAtQuarter) {
  for (const std::string& path : test::closedMeshPaths()) {
    SCOPED_TRACE(test::meshName(path));
    const TriMesh before = engine::readMesh(path);
    TriMesh after = before;
    engine::DecimateParams p;
    p.targetTriangles = before.nTriangles() / 4;
    const auto t0 = std::chrono::steady_clock::now();
    const engine::DecimateResult r = engine::decimate(after, p);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const double v0 = engine::signedVolume(before), v1 = engine::signedVolume(after);
    std::printf("  %-26s %7zu -> %7zu triangles (target %7zu), volume %+.3f%%, max quadric error %.4g, %.1f ms\n",
                test::meshName(path).c_str(), r.trianglesBefore, r.trianglesAfter, p.targetTriangles, 100.0 * (v1 - v0) / v0,
                r.maxQuadricError, ms);
    EXPECT_EQ(r.trianglesBefore, before.nTriangles());
    EXPECT_EQ(r.trianglesAfter, after.nTriangles());
    EXPECT_EQ(r.verticesAfter, after.nVertices());
    // Each collapse of a closed mesh removes two triangles.
    EXPECT_EQ(r.trianglesBefore - r.trianglesAfter, 2 * r.collapses);
    const bool coarse = before.nTriangles() < 5000;
    if (!coarse) {
      EXPECT_LE(after.nTriangles(), p.targetTriangles + 2);
    }
    expectClosedInvariantsKept(before, after, coarse ? HUGE_VAL : 0.01);
  }
}

// A sphere of 81920 triangles to 25%: a smooth surface, so the quadric placement keeps it within 1% of volume and
// every vertex near the radius. The level-6 icosphere's chordal sag is 50 * (1 - cos(~0.6 deg)) < 0.01 mm.
TEST(DecimateTest, SphereToQuarterKeepsShape) {
  const TriMesh before = icosphere(6, 50.0);
  TriMesh after = before;
  const engine::DecimateResult r = engine::decimate(after, {.targetTriangles = before.nTriangles() / 4});
  EXPECT_LE(r.trianglesAfter, before.nTriangles() / 4);
  expectClosedInvariantsKept(before, after, 0.01);
  for (const Vec3& q : after.positions) EXPECT_NEAR(glm::length(q), 50.0, 0.1);
  EXPECT_GT(engine::minAngleDeg(after), 5.0 - 1e-9);  // the default minAngleDeg, and the input's is above it
}

// Genus 1: the torus keeps V - E + F = 0 and one component.
TEST(DecimateTest, TorusKeepsGenus) {
  TriMesh before = torus(30.0, 10.0, 200, 80);
  addRadialNoise(before, 0.05, 7);
  TriMesh after = before;
  engine::decimate(after, {.targetTriangles = before.nTriangles() / 4});
  EXPECT_EQ(eulerCharacteristic(after), 0);
  expectClosedInvariantsKept(before, after, 0.01);
}

// maxError bounds sqrt(Q) of each merged vertex, which bounds its distance to every merged plane; on these smooth
// meshes that also bounds the distance to the input surface (checked by brute force).
TEST(DecimateTest, ErrorBoundIsRespected) {
  const std::vector<std::pair<std::string, TriMesh>> meshes = {
      {"icosphere", icosphere(4, 20.0)},
      {"elephant", engine::readMesh(test::cgalDataDir() + "/meshes/elephant.off")},
      {"blobby", engine::readMesh(test::cgalDataDir() + "/meshes/blobby.off")}};
  for (const auto& [name, before] : meshes) {
    SCOPED_TRACE(name);
    const double maxError = 0.002 * glm::length(before.bounds().size());
    TriMesh after = before;
    const engine::DecimateResult r = engine::decimate(after, {.maxError = maxError});
    const double distance = maxVertexDistance(after, before);
    std::printf("  %-10s %6zu -> %6zu triangles, bound %.4g mm, max quadric error %.4g, max vertex distance %.4g\n",
                name.c_str(), r.trianglesBefore, r.trianglesAfter, maxError, r.maxQuadricError, distance);
    EXPECT_GT(r.collapses, 0u);
    EXPECT_LE(r.maxQuadricError, maxError);
    EXPECT_LE(distance, maxError * (1 + 1e-9));
    expectClosedInvariantsKept(before, after, 0.01);
  }
}

// Open meshes: border vertices never move and no border edge is collapsed, so the border keeps its edge count and
// its positions exactly; the interior stays manifold.
TEST(DecimateTest, OpenMeshesKeepTheirBorder) {
  for (const std::string& path : test::openMeshPaths()) {
    SCOPED_TRACE(test::meshName(path));
    const TriMesh before = engine::readMesh(path);
    const engine::MeshAdjacency adj0(before);
    if (adj0.nNonManifoldEdges() > 0) {
      TriMesh m = before;
      EXPECT_THROW(engine::decimate(m, {.targetTriangles = 1}), engine::GeometryError);
      continue;
    }
    std::multiset<std::array<double, 3>> border0, border1;
    for (const auto& loop : engine::boundaryLoops(before, adj0))
      for (uint32_t v : loop) border0.insert({before.positions[v].x, before.positions[v].y, before.positions[v].z});
    TriMesh after = before;
    const engine::DecimateResult r = engine::decimate(after, {.targetTriangles = before.nTriangles() / 4});
    std::printf("  %-26s %7zu -> %7zu triangles, %zu border edges\n", test::meshName(path).c_str(), r.trianglesBefore,
                r.trianglesAfter, adj0.nBoundaryEdges());
    const engine::MeshAdjacency adj1(after);
    EXPECT_LE(r.trianglesAfter, r.trianglesBefore);  // boeing.off has no interior vertex: nothing may collapse
    EXPECT_EQ(adj1.nBoundaryEdges(), adj0.nBoundaryEdges());
    EXPECT_EQ(adj1.nNonManifoldEdges(), 0u);
    EXPECT_LE(adj1.nNonManifoldVertices(), adj0.nNonManifoldVertices());
    EXPECT_EQ(adj1.nInconsistentEdges(), adj0.nInconsistentEdges());
    EXPECT_EQ(eulerCharacteristic(after), eulerCharacteristic(before));
    for (const auto& loop : engine::boundaryLoops(after, adj1))
      for (uint32_t v : loop) border1.insert({after.positions[v].x, after.positions[v].y, after.positions[v].z});
    EXPECT_EQ(border1, border0);
    EXPECT_EQ(nUnusedVertices(after), 0u);
  }
}

// A tetrahedron passes the vertex link condition, yet collapsing any edge leaves two coincident triangles: it must
// be kept, here beside a sphere that is decimated.
TEST(DecimateTest, TetrahedronComponentIsKept) {
  TriMesh m = icosphere(3, 10.0);
  const uint32_t base = uint32_t(m.nVertices());
  m.positions.insert(m.positions.end(), {{20, 0, 0}, {21, 0, 0}, {20, 1, 0}, {20, 0, 1}});
  m.triangles.insert(m.triangles.end(), {Tri{base, base + 2, base + 1}, Tri{base, base + 1, base + 3},
                                         Tri{base, base + 3, base + 2}, Tri{base + 1, base + 2, base + 3}});
  const TriMesh before = m;
  const engine::DecimateResult r = engine::decimate(m, {.targetTriangles = 1, .minAngleDeg = 0.0});
  EXPECT_GT(r.collapses, 0u);
  expectClosedInvariantsKept(before, m, HUGE_VAL);
  size_t tetraCorners = 0;
  for (const Vec3& p : m.positions) tetraCorners += p.x >= 19.0;
  EXPECT_EQ(tetraCorners, 4u);
  // Alone, a tetrahedron cannot be decimated at all.
  TriMesh tetra;
  tetra.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tetra.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  const TriMesh tetra0 = tetra;
  EXPECT_EQ(engine::decimate(tetra, {.targetTriangles = 1}).collapses, 0u);
  EXPECT_EQ(tetra, tetra0);
}

// Three triangles on one edge: the precondition fails, and the mesh is left as it was.
TEST(DecimateTest, NonManifoldInputThrows) {
  TriMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  m.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  const TriMesh before = m;
  EXPECT_THROW(engine::decimate(m, {.targetTriangles = 1}), engine::GeometryError);
  EXPECT_EQ(m, before);
  EXPECT_THROW(engine::decimate(m, {.maxError = -1.0}), engine::GeometryError);
  EXPECT_THROW(engine::decimate(m, {.minAngleDeg = 60.0}), engine::GeometryError);
}

// Nothing asked (no target, no bound) or a target above the count: the mesh is untouched, unused vertices included.
// Any decimation compacts: a vertex no triangle uses is dropped.
TEST(DecimateTest, CompactsOnlyWhenDecimating) {
  TriMesh m = icosphere(3, 10.0);
  m.positions.push_back({100, 100, 100});
  const TriMesh before = m;
  EXPECT_EQ(engine::decimate(m, {}).collapses, 0u);
  EXPECT_EQ(engine::decimate(m, {.targetTriangles = m.nTriangles()}).collapses, 0u);
  EXPECT_EQ(m, before);
  engine::decimate(m, {.targetTriangles = m.nTriangles() - 2});
  EXPECT_EQ(nUnusedVertices(m), 0u);
  EXPECT_EQ(m.nTriangles(), before.nTriangles() - 2);
  EXPECT_EQ(m.nVertices(), before.nVertices() - 2);  // the unused vertex and the collapsed one
}

// The real use: a marching-cubes bone mesh of the CT skull, to a quarter. Marching cubes leaves slivers, so this is
// where the angle and flip checks earn their keep; the skull is a thin shell, the hardest case for the volume.
TEST(DecimateTest, CtSkullToQuarter) {
  for (int n : {64, 320}) {
    SCOPED_TRACE(n);
    const TriMesh before = ctSkull(n);
    ASSERT_TRUE(engine::MeshAdjacency(before).isClosed());
    TriMesh after = before;
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    const engine::DecimateResult r = engine::decimate(after, {.targetTriangles = before.nTriangles() / 4});
    const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double v0 = engine::signedVolume(before), v1 = engine::signedVolume(after);
    std::printf(
        "  skull %d^3: %zu -> %zu triangles in %.2f s wall, %.2f s CPU, volume %+.3f%%, min angle %.2f -> %.2f"
        " deg\n",
        n, r.trianglesBefore, r.trianglesAfter, s, cpu, 100 * (v1 - v0) / v0, engine::minAngleDeg(before),
        engine::minAngleDeg(after));
    EXPECT_LE(r.trianglesAfter, before.nTriangles() / 4 + 2);
    expectClosedInvariantsKept(before, after, 0.01);
  }
}

// The size: 1M triangles to 250k "in a few seconds at most". A noisy torus stands in for a CT skull (noise
// makes the quadrics full rank everywhere, as voxel steps do). The time is printed, not asserted.
TEST(DecimateTest, MillionTrianglesToQuarter) {
  TriMesh before = torus(60.0, 20.0, 1000, 500);  // 1,000,000 triangles, edges about 0.25 mm
  addRadialNoise(before, 0.02, 11);
  TriMesh after = before;
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  const engine::DecimateResult r = engine::decimate(after, {.targetTriangles = 250000});
  const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("  %zu -> %zu triangles in %.2f s wall, %.2f s CPU (%zu collapses)\n", r.trianglesBefore,
              r.trianglesAfter, s, cpu, r.collapses);
  EXPECT_LE(r.trianglesAfter, 250000u);
  expectClosedInvariantsKept(before, after, 0.01);
}
