// The planar cut's promises on every cut: real meshes with random planes, and each degenerate case.
#include "cut/plane_cut.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <random>  // only to compare test::Random with libstdc++
#include <set>
#include <thread>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

#include "engine/aabb_tree.h"
#include "engine/default_data.h"
#include "engine/isosurface.h"
#include "engine/mesh_io.h"
#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"
#include "engine/phantom.h"
#include "test_shapes.h"
#include "test_support.h"

using namespace engine;
using cut::Plane;
using cut::PlaneCutParams;
using cut::PlaneCutResult;

namespace {

struct NamedMesh {
  std::string name;
  TriMesh mesh;
};

std::vector<NamedMesh> realMeshes() {
  std::vector<NamedMesh> meshes;
  meshes.push_back({"skull (CT)", defaultSkullMesh()});
  meshes.push_back({"phantom", skullPhantom({2.0})});
  for (const std::string& path : test::closedMeshPaths()) meshes.push_back({test::meshName(path), readMesh(path)});
  return meshes;
}

// Input vertices hashed on a grid of cell rho, to find new vertices closer than rho to one.
class VertexGrid {
 public:
  VertexGrid(const std::vector<Vec3>& points, double cell) : points_(points), cell_(cell) {
    for (uint32_t i = 0; i < points.size(); ++i) cells_[key(points[i])].push_back(i);
  }
  bool contains(const Vec3& p) const {
    auto it = cells_.find(key(p));
    if (it == cells_.end()) return false;
    for (uint32_t i : it->second)
      if (points_[i] == p) return true;
    return false;
  }
  double nearest(const Vec3& p) const {
    double best = 1e300;
    const glm::i64vec3 c = cellOf(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = cells_.find(pack(c + glm::i64vec3(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (uint32_t i : it->second) best = std::min(best, glm::length(points_[i] - p));
        }
    return best;
  }

 private:
  glm::i64vec3 cellOf(const Vec3& p) const {
    return glm::i64vec3(std::floor(p.x / cell_), std::floor(p.y / cell_), std::floor(p.z / cell_));
  }
  static uint64_t pack(const glm::i64vec3& c) {
    return uint64_t(c.x & 0x1fffff) | uint64_t(c.y & 0x1fffff) << 21 | uint64_t(c.z & 0x1fffff) << 42;
  }
  uint64_t key(const Vec3& p) const { return pack(cellOf(p)); }
  const std::vector<Vec3>& points_;
  double cell_;
  std::unordered_map<uint64_t, std::vector<uint32_t>> cells_;
};

// What expectPromises counted on its own, from the pieces and the input alone.
struct NearCounts {
  size_t near = 0;         // new vertices (distinct positions) within rho of an input vertex
  size_t unavoidable = 0;  // of them, those no cut could keep off input vertices
};

// Every promise of DESIGN.md for one successful cut, and the report's counts of new vertices near input
// ones checked against counts made here from the pieces and the input alone.
NearCounts expectPromises(const TriMesh& input, const Plane& plane, double rho, const PlaneCutResult& r) {
  const Vec3 n = glm::normalize(plane.normal);
  const double offset = glm::dot(n, plane.point);
  EXPECT_GE(r.report.piecesAbove, 1u);
  EXPECT_GE(r.report.piecesBelow, 1u);
  EXPECT_LE(r.report.maxBorderDistance, rho);
  const VertexGrid grid(input.positions, rho);
  const bool outward = signedVolume(input) > 0;
  size_t closeNew = 0;
  std::set<std::tuple<double, double, double>> near;  // the new vertices within rho of an input one
  double volume = 0, area = 0;
  for (const cut::PlaneCutPiece& piece : r.pieces) {
    const MeshAdjacency a(piece.mesh());
    if (r.report.capped) {
      EXPECT_TRUE(a.isClosed());  // an open cut leaves its section open
    }
    EXPECT_TRUE(a.isManifold());
    EXPECT_TRUE(a.isConsistentlyOriented());
    EXPECT_EQ(piece.parentTriangle().size(), piece.mesh().nTriangles());
    // One piece, not two: one component, or when capped one that faces as the input does (the
    // cavities merged into it face the other way).
    const engine::Components components = connectedComponents(piece.mesh(), a);
    std::vector<double> componentVolume(components.count, 0.0);
    for (size_t t = 0; t < piece.mesh().nTriangles(); ++t) {
      const auto& [i, j, k] = piece.mesh().triangles[t];
      const auto& pos = piece.mesh().positions;
      componentVolume[components.ofTriangle[t]] += glm::dot(pos[i], glm::cross(pos[j], pos[k]));
    }
    if (r.report.capped)
      EXPECT_EQ(
          std::count_if(componentVolume.begin(), componentVolume.end(), [&](double v) { return (v > 0) == outward; }),
          1);
    else
      EXPECT_EQ(components.count, 1u);
    volume += signedVolume(piece.mesh());
    area += surfaceArea(piece.mesh());
    // The largest piece's volume is computed as the input's less the others'; it must be its own.
    EXPECT_NEAR(piece.volume, signedVolume(piece.mesh()), 1e-9 * std::abs(signedVolume(input)));
    // Separated: every vertex of a piece is on its side, or within rho of the plane.
    const double sign = piece.side == cut::Side::Above ? 1.0 : -1.0;
    for (const Vec3& p : piece.mesh().positions) EXPECT_GE(sign * (glm::dot(n, p) - offset), -rho);
    // The border (the cap's vertices) lies within rho of the plane.
    for (size_t t = 0; t < piece.mesh().nTriangles(); ++t) {
      if (piece.parentTriangle()[t] != cut::kCapTriangle) continue;
      for (uint32_t v : piece.mesh().triangles[t])
        EXPECT_LE(std::abs(glm::dot(n, piece.mesh().positions[v]) - offset), rho);
    }
    for (const Vec3& p : piece.mesh().positions)
      if (!grid.contains(p) && grid.nearest(p) < rho) ++closeNew, near.insert({p.x, p.y, p.z});
  }
  // Which of them no cut could keep off input vertices, found here on its own: those on an input edge whose
  // ends lie further than rho from the plane on either side (it must be split within rho of the plane) of
  // which no point there, of 2001 evenly spaced, lies rho from every input vertex.
  size_t unavoidable = 0;
  for (const auto& [x, y, z] : near) {
    const Vec3 p(x, y, z);
    bool found = false;
    for (const Tri& t : input.triangles)
      for (int i = 0; i < 3 && !found; ++i) {
        const Vec3 &a = input.positions[t[i]], &b = input.positions[t[(i + 1) % 3]];
        const double da = glm::dot(n, a) - offset, db = glm::dot(n, b) - offset;
        if (!(da > rho && db < -rho) || glm::length(p - a) + glm::length(b - p) > glm::length(b - a) * (1 + 1e-12))
          continue;
        found = true;
        bool clear = false;
        const double lo = (da - rho) / (da - db), hi = (da + rho) / (da - db);
        for (int k = 0; k <= 2000 && !clear; ++k)
          clear = grid.nearest(a + (lo + (hi - lo) * k / 2000.0) * (b - a)) >= rho;
        unavoidable += !clear;
      }
  }
  EXPECT_EQ(unavoidable, r.report.unavoidablyNearInput);
  // why: a new vertex lies on both sides' borders, so it is counted once by its position.
  EXPECT_EQ(near.size(), r.report.newVerticesNearInput);
  EXPECT_GE(closeNew, near.size());
  const double v0 = signedVolume(input);
  EXPECT_NEAR(volume, v0, 1e-9 * std::abs(v0));
  EXPECT_NEAR(r.report.volumeAbove + r.report.volumeBelow, v0, 1e-9 * std::abs(v0));
  EXPECT_NEAR(area, surfaceArea(input) + 2.0 * r.report.capArea, 1e-9 * area);
  return {near.size(), unavoidable};
}

// The cut of m by plane with rho, its promises checked (expectPromises).
PlaneCutResult cutKeepingPromises(const TriMesh& m, const Plane& plane, double rho) {
  const PlaneCutResult r = cut::cutByPlane(m, plane, {rho});
  expectPromises(m, plane, rho, r);
  return r;
}

}  // namespace

// The property test's planes come from test::Random, this project's own transforms of std::mt19937, so
// they are the same with every standard library. Under libstdc++ they are the planes its distributions
// drew (components z first), the planes the regression tests below were found on.
TEST(PlaneCut, PropertyTestPlanesAreTheSameWithEveryStandardLibrary) {
#ifndef __GLIBCXX__
  GTEST_SKIP() << "compares with libstdc++'s distributions";
#else
  const Aabb box{Vec3(-1.0, -2.0, -3.0), Vec3(4.0, 6.0, 8.0)};
  const auto planes = test::propertyTestPlanes(box, 500);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0.1, 0.9);
  std::normal_distribution<double> g(0.0, 1.0);
  for (const auto& [point, normal] : planes) {
    const double uz = u(rng), uy = u(rng), ux = u(rng);
    ASSERT_EQ(point, box.lo + Vec3(ux, uy, uz) * box.size());
    const double gz = g(rng), gy = g(rng), gx = g(rng);
    ASSERT_EQ(normal, Vec3(gx, gy, gz));
  }
#endif
}

TEST(PlaneCut, RandomPlanesThroughRealMeshesKeepEveryPromise) {
  size_t cuts = 0, refused = 0, refusedCutting = 0, nearInput = 0, released = 0;
  size_t releasedVertices = 0, nearAfterRelease = 0;  // over the cuts with released vertices
  size_t cleanVertices = 0, nearAll = 0, attempts = 0, settled = 0, newFans = 0, chordsWhole = 0, flipped = 0;
  size_t capFlips = 0, capRegions = 0, flatEars = 0, unavoidable = 0;
  NearCounts counted;  // by expectPromises, from the pieces alone
  for (const NamedMesh& m : realMeshes()) {
    SCOPED_TRACE(m.name);
    const Aabb box = m.mesh.bounds();
    const double diagonal = glm::length(box.size());
    const double rho = m.name == "skull (CT)" || m.name == "phantom" ? 0.05 : 1e-3 * diagonal;
    const auto planes = test::propertyTestPlanes(box, 50);
    size_t here = 0;
    for (int i = 0; i < 50; ++i) {
      const Plane plane{planes[i].first, planes[i].second};
      SCOPED_TRACE(i);
      // Does the plane reach past rho on both sides? Then the cut must work.
      const Vec3 n = glm::normalize(plane.normal);
      bool above = false, below = false;
      for (const Vec3& p : m.mesh.positions) {
        const double s = glm::dot(n, p - plane.point);
        above |= s > rho, below |= s < -rho;
      }
      try {
        const PlaneCutResult r = cut::cutByPlane(m.mesh, plane, {rho});
        EXPECT_TRUE(above && below);
        const NearCounts c = expectPromises(m.mesh, plane, rho, r);
        counted.near += c.near, counted.unavoidable += c.unavoidable;
        ++cuts, ++here;
        cleanVertices += r.report.diagnostics.cleanVertices;
        nearAll += r.report.newVerticesNearInput, unavoidable += r.report.unavoidablyNearInput;
        attempts += r.report.diagnostics.attempts;
        settled += r.report.diagnostics.settledVertices, newFans += r.report.diagnostics.settledWithNewFan;
        chordsWhole += r.report.diagnostics.chordsKeptWhole, flipped += r.report.diagnostics.chordsFlipped;
        capFlips += r.report.diagnostics.capFlips, capRegions += r.report.diagnostics.capRegions;
        flatEars += r.report.diagnostics.flatEarsMoved;
        // Without released vertices, new vertices near input ones come only from input features finer
        // than rho; releasing vertices (to keep the cap off the surface) may add some, and says so.
        nearInput += r.report.newVerticesNearInput > 0 && r.report.diagnostics.releasedVertices == 0;
        released += r.report.diagnostics.releasedVertices > 0;
        if (r.report.diagnostics.releasedVertices > 0) {
          releasedVertices += r.report.diagnostics.releasedVertices;
          nearAfterRelease += r.report.newVerticesNearInput;
        }
      } catch (const cut::CutError& e) {
        ++refused;
        if (above && below) {
          // Only where the input intersects itself at the plane (CGAL confirms these four do, in
          // plane_cut_cgal_test.cpp) may a plane that cuts be refused, and then with a reason.
          static const std::set<std::string> selfIntersecting = {"cow", "man", "elk", "diplodocus"};
          EXPECT_TRUE(selfIntersecting.count(m.name)) << "refused a plane that cuts: " << e.what();
          ++refusedCutting;
          EXPECT_NE(std::string(e.what()).find("move the plane"), std::string::npos) << e.what();
          std::printf("  refused (%s): %s\n", m.name.c_str(), e.what());
        }
      }
    }
    std::printf("%-22s %7zu triangles  %2zu cuts\n", m.name.c_str(), m.mesh.nTriangles(), here);
    // why: the planes are drawn through the middle of the box; man, the thinnest, is cut by 36 of 50.
    EXPECT_GE(here, 35u);
  }
  EXPECT_GT(cuts, 20u * 40u);
  // why: 26 of the four self-intersecting meshes' 200 planes, each one crossing a self-intersection of
  // the mesh within rho for CGAL (plane_cut_cgal_test.cpp); one more is a regression.
  EXPECT_LE(refusedCutting, 26u);
  EXPECT_LT(nearInput, cuts / 10);       // why: inputs finer than rho are the exception
  // why: the clean vertices are cut as they are, and most crossings of the cap with the surface are undone
  // by flipping cap edges, or else by triangulating the cap around them anew: 15 of 1598 cuts release (22
  // with the flat ears left where they were, 46 without the regions, 107 with one flip per crossing, 284
  // without flips)
  EXPECT_LT(released, cuts / 80);
  // why: the split points next to released vertices move away from them where the cap allows, their fans
  // (or the cap around them) triangulated anew where the move would turn them over or leave them: 1 near
  // vertex is left for 19 released, and it is unavoidable (7 for 39 with the flat ears left, 22 for 95
  // two stops before, 52 for 251 with one flip per crossing, 193 for 1520 without the cap
  // flips; with every corner of a crossing pair released: 746 for 2734, 4653 when the points stayed where
  // the edges meet the plane)
  EXPECT_LT(nearAfterRelease, releasedVertices / 8);
  // why: a crossing of the cap with the surface flips cap edges (two in a row at most) where that holds,
  // else takes the cap around it anew, else releases one vertex, one whose release makes few new vertices
  // near input ones (the vertices chosen before it in the attempt counted as released); a triangle on the
  // plane that makes an ear of the border goes to the other side, and the cap does without a chord by its
  // other diagonal (a side of the chord's quad flipped first where that makes it convex) or by triangulating
  // the cap around it anew; split points move along their edges away from input vertices (corners or
  // another part of the surface close by) to the nearest place on either side of them that the cap holds
  // (its own solid's: overlapping solids are capped each on its own), out of the cap past their old border
  // edge, with the best triangulation of their fan (or the cap around it) that holds off the surface; an
  // edge too short for a point rho from both ends is split at its released end; where a point near a
  // corner on the plane still stays, a second cut releases that corner. The new vertices near input ones
  // left are 3, and none of them could be avoided: each splits an edge that must be split within rho of
  // the plane (its ends further than rho off it, on either side), every point of which there lies within
  // rho of an input vertex (femur.off's planes 37 and 38, man.off's plane 35). With one thing at a time
  // turned off: 11 with the flat ears left where they were, 4 with other solids' borders in the way, 4
  // without the second cut (3 with the nearest place only: the second cut then frees that point). Before
  // the ears, the two places, the solids' borders and the second cut: 14 (13, 5, 4 and 3 as they came),
  // and 38 before the work of the stop before; 228 before the cap flips; 764 when every corner of a
  // crossing went.
  EXPECT_EQ(counted.near, nearAll);
  EXPECT_EQ(counted.unavoidable, unavoidable);
  EXPECT_EQ(counted.near, counted.unavoidable);
  EXPECT_LT(counted.unavoidable, cuts / 200);  // why: inputs finer than rho are the exception
  EXPECT_GT(flatEars, 0u);
  EXPECT_GT(capFlips, 0u);
  EXPECT_GT(capRegions, 0u);
  EXPECT_GT(newFans, 0u);
  EXPECT_LE(newFans, settled);
  EXPECT_GT(flipped, 0u);
  EXPECT_LE(flipped, chordsWhole);
  std::printf(
      "%zu cuts, %zu planes refused (%zu of them cutting), %zu cuts with a new vertex near an input one, "
      "%zu with vertices released from the band (%zu vertices, leaving %zu new vertices near input ones)\n",
      cuts, refused, refusedCutting, nearInput, released, releasedVertices, nearAfterRelease);
  std::printf(
      "%zu vertices within rho cut cleanly; %zu new vertices near input ones in all (%zu of them unavoidably); "
      "%zu attempts\n",
      cleanVertices, nearAll, unavoidable, attempts);
  std::printf("%zu split points settled off input vertices, %zu of them with their cap fan triangulated anew\n",
              settled, newFans);
  std::printf(
      "%zu chords kept whole, %zu of them with the cap's other diagonal; %zu cap edges flipped, %zu cap "
      "regions triangulated anew; %zu flat ears moved to the other side\n",
      chordsWhole, flipped, capFlips, capRegions, flatEars);
}

namespace {

// A flat octahedron, with one corner of its equator lifted rho / 2 off the plane of the others, cut
// there. Its corners at the poles are height off the plane.
TriMesh liftedOctahedron(double height, double rho) {
  TriMesh m;
  m.positions = {{1, 0, 0.5 * rho}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, height}, {0, 0, -height}};
  for (uint32_t x : {0u, 1u})
    for (uint32_t y : {2u, 3u})
      for (uint32_t z : {4u, 5u}) {
        Tri t{x, y, z};
        const Vec3 &a = m.positions[x], &b = m.positions[y], &c = m.positions[z];
        if (glm::dot(glm::cross(b - a, c - a), a + b + c) < 0) std::swap(t[1], t[2]);  // outward
        m.triangles.push_back(t);
      }
  return m;
}

}  // namespace

// A vertex within rho whose edges meet the plane far from every corner is cut as what it is (above):
// its edge down to the pole is split on the plane, and the border runs through points on the plane only.
// (Taken as on the plane, as the paper labels it, it would be a border vertex rho / 2 off.)
TEST(PlaneCut, AVertexWithinRhoOverAShallowSurfaceIsCutAsItIs) {
  const double rho = 1e-3;
  const TriMesh m = liftedOctahedron(0.05, rho);  // why: the edge down meets the plane 0.01 from the corner
  ASSERT_TRUE(MeshAdjacency(m).isClosed());
  const Plane plane{Vec3(0, 0, 0), Vec3(0, 0, 1)};
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_EQ(r.report.diagnostics.cleanVertices, 1u);  // why: the lifted corner is the only vertex within rho
  EXPECT_EQ(r.report.diagnostics.releasedVertices, 0u);
  EXPECT_EQ(r.report.splitEdges, 1u);  // why: the lifted corner to the lower pole
  EXPECT_EQ(r.report.maxBorderDistance, 0.0);
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
}

// Where the edge down is steep, its split point would come within rho of the corner: the corner stays on
// the plane, as the paper has it, and is a border vertex rho / 2 off it; nothing is split.
TEST(PlaneCut, AVertexWithinRhoOverASteepSurfaceStaysOnThePlane) {
  const double rho = 1e-3;
  const TriMesh m = liftedOctahedron(1.0, rho);  // why: the edge down meets the plane 0.7 rho from the corner
  const Plane plane{Vec3(0, 0, 0), Vec3(0, 0, 1)};
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_EQ(r.report.diagnostics.cleanVertices, 0u);
  EXPECT_EQ(r.report.splitEdges, 0u);
  EXPECT_DOUBLE_EQ(r.report.maxBorderDistance, 0.5 * rho);
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
}

// Regression: where the projected border folded within rho (two border edges crossing, at vertices up to
// rho off the plane), the cut went straight to its last attempt, which releases every vertex off the
// plane: on man.off and the property test's plane 15, 74 vertices, leaving 140 new vertices near input
// ones. Now a vertex of each pair of crossing edges is released and the cut is made again.
TEST(PlaneCut, ABorderFoldWithinRhoReleasesTheFoldsVerticesOnly) {
  const TriMesh m = readMesh(test::cgalDataDir() + "/meshes/man.off");
  const Plane plane{Vec3(0.0659840181436879, 0.015002081955205609, -0.019703820229245217),
                    Vec3(-1.0281157708138819, 0.29765044341577662, -0.11342125525543124)};
  const double rho = 0.001125075905288172;  // 1e-3 of the bounding box's diagonal, as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  const Vec3 n = glm::normalize(plane.normal);
  size_t offThePlane = 0;  // within rho and off it: the last attempt releases these, less the clean ones
  for (const Vec3& p : m.positions) {
    const double d = glm::dot(n, p - plane.point);
    offThePlane += d != 0.0 && std::abs(d) <= rho;
  }
  EXPECT_GT(r.report.diagnostics.attempts, 1u);  // why: the first attempt's border folds
  EXPECT_LT(r.report.diagnostics.releasedVertices, (offThePlane - r.report.diagnostics.cleanVertices) / 2);
}

// Regression: where the cap crossed the surface, every corner of the crossing pair that could be released
// was: on rotor_small.off and the property test's plane 4, 5 vertices, leaving 1 new vertex near an input
// one; then one corner per pair: 2 released, in a second attempt. Now the crossing cap triangles flip an
// edge to the other diagonal of their quad (once more where the new triangles still cross), after which
// they hold: one attempt, nothing released.
TEST(PlaneCut, ACrossingCapTriangleFlipsAnEdgeRatherThanReleaseAVertex) {
  const TriMesh m = readMesh(test::cgalDataDir() + "/meshes/rotor_small.off");
  const Plane plane{Vec3(0.13255488929261944, 0.21246463642029356, -0.058298852938451273),
                    Vec3(-0.29339910595939322, 0.83246186992667026, 0.41701112085036396)};
  const double rho = 0.00087455906880896277;  // 1e-3 of the bounding box's diagonal, as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_EQ(r.report.diagnostics.attempts, 1u);  // why: nothing is released, so nothing is cut again
  EXPECT_EQ(r.report.diagnostics.releasedVertices, 0u);
  EXPECT_GT(r.report.diagnostics.capFlips, 0u);  // why: flips, not releases, hold the cap off the surface
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
}

// Regression, on the CT skull and the property test's plane 36, written out: two crossing pairs released 2
// vertices, and one of their split points stayed within rho of an input vertex. Two cap flips now hold
// the cap off the surface: nothing released, none near.
TEST(PlaneCut, CapFlipsKeepTheSkullsCapOffTheSurface) {
  const TriMesh m = defaultSkullMesh();
  const Plane plane{Vec3(65.148218470868301, 178.79413681504548, 131.12877153377619),
                    Vec3(0.60697570333469275, 0.19059879769959817, -0.01158332556437831)};
  const double rho = 0.05;  // as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_EQ(r.report.diagnostics.releasedVertices, 0u);
  EXPECT_GT(r.report.diagnostics.capFlips, 0u);  // why: flips, not releases, hold the cap off the surface
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
}

// Regression: two crossings of one attempt each released a vertex, and neither choice saw the other's,
// so that the two ends of an edge shorter than 2 rho could go to opposite sides of the plane, where no
// move can take the edge's split point rho from both. A vertex chosen for one crossing now counts as
// released for the choices after it in the same attempt: refined_elephant.off and the property test's
// plane 29, written out, release 3 vertices over 2 attempts, one edge split at its released end (blind to
// each other: 4 released, 3 such edges). (Man's plane 44 showed it until its flat ears moved: 6 released
// against 42 blind.)
TEST(PlaneCut, ReleasesOfOneAttemptSeeEachOther) {
  const TriMesh m = readMesh(test::cgalDataDir() + "/meshes/refined_elephant.off");
  const Plane plane{Vec3(0.033256073575519629, 0.37020615148033137, 0.23781434014432862),
                    Vec3(0.18062296987233348, -0.14694538743760382, 0.11897849790348372)};
  const double rho = 0.0013667048297665335;  // 1e-3 of the bounding box's diagonal, as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_LT(r.report.diagnostics.releasedVertices, 4u);  // why: releases blind to each other make 4 here
  EXPECT_GE(r.report.diagnostics.collapsedEdges, 1u);     // why: one edge's ends still go to opposite sides
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
}

// Regression: every chord (an edge inside one side between two border vertices) was split at its
// midpoint, in case the cap took the same two vertices as an edge: the CT skull and the property test's
// plane 29, written out, with no vertex released, left that midpoint within rho of an input vertex. The
// cap there does not take the chord, which now stays whole.
TEST(PlaneCut, AChordTheCapDoesNotTakeStaysWhole) {
  const TriMesh m = defaultSkullMesh();
  const Plane plane{Vec3(127.30256298150576, 210.32758152503089, 204.3937087962646),
                    Vec3(0.18062296987233348, -0.14694538743760382, 0.11897849790348372)};
  const double rho = 0.05;  // as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_EQ(r.report.diagnostics.releasedVertices, 0u);
  EXPECT_GE(r.report.diagnostics.chordsKeptWhole, 1u);  // why: the chord the test is about
  EXPECT_EQ(r.report.diagnostics.chordsFlipped, 0u);    // why: the cap does not take it, so nothing needs a flip
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
}

// Regression: a chord (an edge inside one side between two border vertices) that the cap took as an
// edge too was split at its midpoint, which a chord shorter than 2 rho puts within rho of an input
// vertex: the CT skull and the property test's plane 10, written out, left 1 new vertex near an input
// one. The cap now takes the other diagonal of its two triangles at the chord, which stays whole.
TEST(PlaneCut, AShortChordTheCapTakesIsFlippedNotSplit) {
  const TriMesh m = defaultSkullMesh();
  const Plane plane{Vec3(95.660821033765018, 99.897816065366413, 137.1782175189887),
                    Vec3(0.63630510360007797, -1.3667821579956796, -1.8756767319872569)};
  const double rho = 0.05;  // as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_GE(r.report.diagnostics.chordsFlipped, 1u);  // why: the cap took the short chord, and a flip frees it
  EXPECT_GE(r.report.diagnostics.chordsKeptWhole, r.report.diagnostics.chordsFlipped);
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
}

// Regression: a chord shorter than 2 rho that the cap took was split at its midpoint where the cap's two
// triangles at it did not make a convex quad: the CT skull and the property test's plane 47, written
// out, left that midpoint within rho of an input vertex. A side of the quad is now flipped first, which
// makes it convex, and the chord then flips and stays whole (the side's flip is undone where it does not).
TEST(PlaneCut, AChordWhoseQuadIsNotConvexFlipsASideOfItFirst) {
  const TriMesh m = defaultSkullMesh();
  const Plane plane{Vec3(88.839508205028935, 126.54387148977139, 190.39867028085661),
                    Vec3(0.57789714697797379, 0.18385550845112536, 0.15720185054005628)};
  const double rho = 0.05;  // as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_EQ(r.report.diagnostics.releasedVertices, 0u);
  EXPECT_GE(r.report.diagnostics.chordsFlipped, 1u);  // why: the chord flips once a side of its quad has
  EXPECT_GE(r.report.diagnostics.chordsKeptWhole, r.report.diagnostics.chordsFlipped);
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
}

// Regression: a vertex released off the plane (its tilt made the cap cross the surface) had its edges split
// where they meet the plane, within rho of it (the phantom and the property test's plane 37: 3 vertices
// released and 6 new vertices near input ones; the cap flips now keep that cap off the surface). The split
// points now move along their edges to just over rho from it, the border up to rho off the plane, where the
// cap allows: here armadillo.off and the property test's plane 29, written out, 1 released and 2 moved (the
// CT skull's plane 33 showed it until its flat ear moved and it released none).
TEST(PlaneCut, SplitPointsNextToAReleasedVertexMoveAwayFromIt) {
  const TriMesh m = readMesh(test::cgalDataDir() + "/meshes/armadillo.off");
  const Plane plane{Vec3(5.9320537463818823, 77.790758244289037, 45.83047257087442),
                    Vec3(0.18062296987233348, -0.14694538743760382, 0.11897849790348372)};
  const double rho = 0.2288024820262228;  // 1e-3 of the bounding box's diagonal, as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_GT(r.report.diagnostics.releasedVertices, 0u);  // why: the first attempt's cap crosses the surface
  EXPECT_GT(r.report.diagnostics.settledVertices, 0u);
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
  EXPECT_GT(r.report.maxBorderDistance, 0.0);
  EXPECT_LE(r.report.maxBorderDistance, rho);
}

// The phantom and the property test's plane 11, written out: the one released vertex's split point can
// move off it only where its cap fan (or the cap around it) is triangulated anew. Without the new fan that
// point stays within rho of the vertex (checked with the new fans turned off: 1 near).
TEST(PlaneCut, ASplitPointWhoseMoveWouldTurnItsFanOverGetsANewFan) {
  const TriMesh m = skullPhantom({2.0});
  const Plane plane{Vec3(47.759339959086731, 15.261627905975956, 31.869251770687242),
                    Vec3(0.24112216620216353, 0.66228450126308702, -0.90672068008927642)};
  const double rho = 0.05;  // as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_GE(r.report.diagnostics.releasedVertices, 1u);   // why: the first attempt's cap crosses the surface
  EXPECT_GE(r.report.diagnostics.settledWithNewFan, 1u);  // why: the released vertex's split point moves only so
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
  EXPECT_LE(r.report.maxBorderDistance, rho);
}

// Regression: a split point whose move takes it out of the cap so far that its new border edge to one
// neighbour crosses its old border edge to the other (the quad the cap gains folds over) stayed on the plane
// within rho of an input vertex: the phantom and the property test's plane 3, written out, left 1 new vertex
// near an input one. The cap may gain such a folded quad where no border vertex lies in its two triangles
// and no border edge crosses the new ones, as it gains a plain one.
TEST(PlaneCut, ASplitPointMovesOutOfTheCapPastItsOldBorderEdge) {
  const TriMesh m = skullPhantom({2.0});
  const Plane plane{Vec3(-29.938161194856207, 68.23595541186593, -63.906715273916475),
                    Vec3(-0.76797649599898377, 0.2220789106111713, 0.60344130573378318)};
  const double rho = 0.05;  // as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_EQ(r.report.diagnostics.releasedVertices, 0u);
  EXPECT_GE(r.report.diagnostics.settledVertices, 1u);  // why: the point moves out of the cap, off the input vertex
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
  EXPECT_LE(r.report.maxBorderDistance, rho);
}

// Regression: where the new fan of a moved split point (the triangulation of its polygon with the largest
// smallest angle) crossed the surface next to it, the point stayed within rho of an input vertex: man.off
// and the property test's plane 23, written out, left 1 (3 points settled, none with a new fan). The
// polygon now takes, in that case, the best triangulation whose triangles each hold off the surface: 4
// points settled, 1 with a new fan.
TEST(PlaneCut, ANewFanThatWouldCrossTheSurfaceTakesAnotherTriangulation) {
  const TriMesh m = readMesh(test::cgalDataDir() + "/meshes/man.off");
  const Plane plane{Vec3(-0.01762247228311864, 0.0073343177275981275, 0.14456436582646559),
                    Vec3(1.2317783680085328, 2.1587285288067357, -1.4264788954012206)};
  const double rho = 0.001125075905288172;  // 1e-3 of the bounding box's diagonal, as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_GE(r.report.diagnostics.settledWithNewFan, 1u);  // why: the moved point's best fan crosses the surface
  EXPECT_GE(r.report.diagnostics.settledVertices, r.report.diagnostics.settledWithNewFan);
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
}

// Regression: a crossing of the cap with the surface that no flip of cap edges held released a vertex
// (the CT skull and the property test's plane 45, written out: 1 released, 2 attempts, 1 new vertex near
// an input one). The cap triangles around the crossing one are now triangulated anew with triangles that
// each hold off the surface: no release, one attempt, none near.
TEST(PlaneCut, ACrossingNoFlipHoldsTakesTheCapAroundItAnew) {
  const TriMesh m = defaultSkullMesh();
  const Plane plane{Vec3(76.590222570748182, 167.73517559363154, 103.38558368097192),
                    Vec3(-1.990599557754708, -1.3079143312274613, 0.43802260872294274)};
  const double rho = 0.05;  // as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_GE(r.report.diagnostics.capRegions, 1u);  // why: no flip holds this crossing
  EXPECT_EQ(r.report.diagnostics.releasedVertices, 0u);
  EXPECT_EQ(r.report.diagnostics.attempts, 1u);  // why: nothing is released, so nothing is cut again
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
}

// Regression: a split point moving out of the cap whose new fan crossed the surface with any triangulation
// of the fan's polygon stayed within rho of an input vertex: the phantom and the property test's plane 42,
// written out, left 1. The fan and up to six rings of cap triangles around it are now triangulated anew
// (ring by ring), the triangles at the point alone covering what the cap gains: 1 point settled with a new
// region, none near.
TEST(PlaneCut, APointMovingOutOfTheCapTakesTheCapAroundItsFanAnew) {
  const TriMesh m = skullPhantom({2.0});
  const Plane plane{Vec3(8.8353919309371634, -68.03830103570732, 44.292474901390946),
                    Vec3(-0.91341254626826229, -0.67580467177404957, 1.8895476468029049)};
  const double rho = 0.05;  // as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_EQ(r.report.diagnostics.releasedVertices, 0u);
  EXPECT_GE(r.report.diagnostics.settledWithNewFan, 1u);  // why: no triangulation of the fan alone holds off the surface
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
}

// Regression: a chord the cap took as an edge where neither its flip nor a flip of a side first held was
// split at its midpoint, within rho of an input vertex for a chord shorter than 2 rho: bunny00.off and the
// property test's plane 21, written out, released 5 vertices over 3 attempts and left 2 new vertices near
// input ones. The cap triangles at such a chord and up to four rings around them are now triangulated anew
// without it (nor any other edge of the surface inside them): one attempt, 8 chords kept whole, none near.
TEST(PlaneCut, AChordNoFlipFreesIsLeftOutOfTheCapAroundIt) {
  const TriMesh m = readMesh(test::cgalDataDir() + "/meshes/bunny00.off");
  const Plane plane{Vec3(-0.19637867372491813, -0.3434645473281509, -0.059637091886079463),
                    Vec3(-1.0546044803341832, 0.81787351421163446, -1.4585169351666638)};
  const double rho = 0.0016024358976938829;  // 1e-3 of the bounding box's diagonal, as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_EQ(r.report.diagnostics.attempts, 1u);
  EXPECT_GE(r.report.diagnostics.chordsKeptWhole, 1u);  // why: the chord no flip frees, left out of the cap
  EXPECT_GT(r.report.diagnostics.chordsFlipped, 0u);
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
}

// The bench's small piece: the CT skull meshed at 330^3 (1M triangles), the plane 5% of the skull's
// length from its end. An edge 1.996 rho long from a vertex released (its tilt made the cap cross the
// surface) to one beyond rho on the other side has no point within rho of the plane that is rho from both
// ends: its split point came within rho of the released vertex (1 new vertex near an input one). The edge
// is now split at that vertex itself, whose place in the cap holds: none near, in the same two attempts.
TEST(PlaneCut, AnEdgeTooShortForASplitPointIsSplitAtItsReleasedEnd) {
  const TriMesh m = test::benchSkullMesh();
  const auto [point, normal] = test::benchCutPlane(m, true);
  const Plane plane{point, normal};
  const double rho = 1e-4 * glm::length(m.bounds().size());  // as in the bench
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_GT(r.report.diagnostics.attempts, 1u);  // why: a release makes the cut start again
  EXPECT_GT(r.report.diagnostics.releasedVertices, 0u);
  EXPECT_GE(r.report.diagnostics.collapsedEdges, 1u);  // why: the 1.996 rho edge from the released vertex
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
  EXPECT_LE(r.report.maxBorderDistance, rho);
}

// Regression: a split point within rho of an input vertex that is no corner of its triangles (another
// part of the surface close by) stayed where its edge meets the plane: camel.off and the property test's
// plane 2, written out, with no vertex released, left 2 new vertices near input ones. Such points now
// move along their edges as those near a corner do, away from the input vertices within 2 rho: 2 moved,
// none near.
TEST(PlaneCut, ASplitPointNearAnotherPartOfTheSurfaceMovesAwayFromIt) {
  const TriMesh m = readMesh(test::cgalDataDir() + "/meshes/camel.off");
  const Plane plane{Vec3(0.12037998538485506, -0.39079517546301179, 0.35084217150368591),
                    Vec3(-2.4391058390843425, 1.5387149418682953, 1.4623781495192101)};
  const double rho = 0.001432112272514973;  // 1e-3 of the bounding box's diagonal, as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_EQ(r.report.diagnostics.releasedVertices, 0u);
  EXPECT_GE(r.report.diagnostics.settledVertices, 1u);  // why: the point near the other part of the surface moves
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
}

// Regression: a chord (an edge inside one side between two border vertices) 2 rho long or longer that the
// cap took as an edge too was split at its midpoint, which can lie within rho of a third corner of its
// triangles: bunny00.off and the property test's plane 13, written out, left 2 new vertices near input
// ones. The cap now takes the other diagonal of its two triangles at any such chord where it can: 3
// chords kept whole, 2 of them flipped, none near.
TEST(PlaneCut, ALongChordTheCapTakesIsFlippedNotSplit) {
  const TriMesh m = readMesh(test::cgalDataDir() + "/meshes/bunny00.off");
  const Plane plane{Vec3(-0.093357448320001146, 0.048534154744527436, -0.13943762981894284),
                    Vec3(0.78420818532072945, -0.9337628528139833, 1.7265164895281302)};
  const double rho = 0.0016024358976938829;  // 1e-3 of the bounding box's diagonal, as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_GE(r.report.diagnostics.chordsFlipped, 1u);  // why: the cap took the long chord, and a flip frees it
  EXPECT_GE(r.report.diagnostics.chordsKeptWhole, r.report.diagnostics.chordsFlipped);
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
}

// Regression: triangles wholly within rho of the plane that only border edges join to their side made a
// piece of their own with the cap triangles laid over them, of zero volume. Here the plane grazes the
// flat top of a bump (2x2 voxels, top at z = 2.5) from below, by rho / 2, while it cuts a tower through
// the middle: the bump's top is above by its area, its sides below.
TEST(PlaneCut, AFlatTopTheBorderCutsOffJoinsTheOtherSide) {
  Volume v;
  v.nx = 8, v.ny = 4, v.nz = 6;
  v.spacing = Vec3(1.0);
  v.values.assign(v.nVoxels(), -1.0f);
  for (int j = 1; j <= 2; ++j) {
    for (int i = 1; i <= 6; ++i) v.values[v.index(i, j, 1)] = 1.0f;  // the base, top at z = 1.5
    for (int i = 2; i <= 3; ++i) v.values[v.index(i, j, 2)] = 1.0f;  // the bump, top at z = 2.5
    for (int i = 5; i <= 6; ++i)
      for (int k = 2; k <= 4; ++k) v.values[v.index(i, j, k)] = 1.0f;  // the tower, top at z = 4.5
  }
  const TriMesh m = extractIsosurface(v, {0.0, 1});
  const double rho = 1e-3;
  const Plane plane{Vec3(0, 0, 2.5 - 0.5 * rho), Vec3(0, 0, 1)};
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_EQ(r.report.piecesAbove, 1u);  // why: the tower's top; not the bump's top as well
  EXPECT_EQ(r.report.piecesBelow, 1u);
  EXPECT_EQ(r.report.borderLoops, 1u);
  for (const cut::PlaneCutPiece& piece : r.pieces) EXPECT_GT(std::abs(piece.volume), 1.0);
}

// The same lone flat triangles where the cap has a hole for them stay on their side: a dimple in the
// top of a unit cube, a triangle 2 rho below the top, with the plane through it.
TEST(PlaneCut, AFlatDimpleTheCapLeavesOpenStaysOnItsSide) {
  const double rho = 1e-3, z0 = 1.0 - 2 * rho;
  TriMesh m;
  m.positions = {{0, 0, 0},      {1, 0, 0},      {1, 1, 0},     {0, 1, 0},  // 0-3: bottom
                 {0, 0, 1},      {1, 0, 1},      {1, 1, 1},     {0, 1, 1},  // 4-7: top corners
                 {0.4, 0.4, z0}, {0.6, 0.4, z0}, {0.5, 0.6, z0}};           // 8-10: the dimple
  m.triangles = {
      {0, 2, 1}, {0, 3, 2},  // bottom, facing -z
      {0, 1, 5}, {0, 5, 4},  {1, 2, 6},  {1, 6, 5},  {2, 3, 7}, {2, 7, 6},  {3, 0, 4}, {3, 4, 7}, {4, 5, 9},
      {4, 9, 8}, {5, 6, 10}, {5, 10, 9}, {6, 7, 10}, {7, 4, 8}, {7, 8, 10}, {8, 9, 10}};  // the dimple, facing +z
  ASSERT_TRUE(MeshAdjacency(m).isClosed());
  const Plane plane{Vec3(0.5, 0.5, z0), Vec3(0, 0, 1)};
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_EQ(r.report.piecesAbove, 1u);
  EXPECT_EQ(r.report.piecesBelow, 1u);
  EXPECT_EQ(r.report.borderLoops, 2u);  // why: the cube's sides, and the dimple (a hole in the cap)
  for (const cut::PlaneCutPiece& piece : r.pieces) {
    const bool holdsTheDimple =
        std::any_of(piece.parentTriangle().begin(), piece.parentTriangle().end(), [](uint32_t t) { return t == 17; });
    EXPECT_EQ(holdsTheDimple, piece.side == cut::Side::Below);
  }
}

TEST(PlaneCut, MissingPlaneIsAClearError) {
  const TriMesh m = test::box(Vec3(0.0), Vec3(1.0));
  try {
    cut::cutByPlane(m, {Vec3(0, 0, 5), Vec3(0, 0, 1)});
    FAIL() << "no error";
  } catch (const cut::CutError& e) {
    EXPECT_NE(std::string(e.what()).find("misses"), std::string::npos) << e.what();
  }
  // A plane touching the top face (within rho) misses too: nothing is above it.
  EXPECT_THROW(cut::cutByPlane(m, {Vec3(0, 0, 1.0 + 1e-3), Vec3(0, 0, 1)}, {0.01}), cut::CutError);
}

TEST(PlaneCut, BoxThroughTheMiddleGivesTwoBoxes) {
  const TriMesh m = test::box(Vec3(0.0), Vec3(2.0, 1.0, 1.0));
  const Plane plane{Vec3(0.5, 0, 0), Vec3(1, 0, 0)};
  const PlaneCutResult r = cut::cutByPlane(m, plane, {1e-6});
  expectPromises(m, plane, 1e-6, r);
  // why: the four edges along x are split once each, for both of their triangles.
  EXPECT_EQ(r.report.splitEdges, 4u + 4u);  // plus the four face diagonals that cross x = 0.5
  EXPECT_EQ(r.report.borderLoops, 1u);
  EXPECT_NEAR(r.report.volumeBelow, 0.5, 1e-12);
  EXPECT_NEAR(r.report.volumeAbove, 1.5, 1e-12);
  EXPECT_NEAR(r.report.capArea, 1.0, 1e-12);
}

TEST(PlaneCut, PlaneThroughExistingVerticesSplitsNoEdge) {
  // cube-meshed has a grid of vertices; a plane through a grid layer needs no new vertex there.
  const TriMesh m = readMesh(test::cgalDataDir() + "/meshes/cube-meshed.off");
  const Aabb b = m.bounds();
  // Find a coordinate shared by many vertices: a layer of the grid, not the outer face.
  std::map<double, int> layers;
  for (const Vec3& p : m.positions) ++layers[p.x];
  double x = 0;
  int best = 0;
  for (auto [value, count] : layers)
    if (value > b.lo.x + 1e-9 && value < b.hi.x - 1e-9 && count > best) x = value, best = count;
  ASSERT_GT(best, 10);
  const Plane plane{Vec3(x, 0, 0), Vec3(1, 0, 0)};
  const PlaneCutResult r = cut::cutByPlane(m, plane, {1e-6});
  expectPromises(m, plane, 1e-6, r);
  EXPECT_EQ(r.report.splitEdges, 0u);  // why: every crossing goes through a vertex on the plane
  EXPECT_EQ(r.report.straddlingTriangles, 0u);
}

TEST(PlaneCut, PlaneThroughAnEdge) {
  // The plane x = y holds the box's vertical edges at (0,0) and (1,1).
  const TriMesh m = test::box(Vec3(0.0), Vec3(1.0));
  const Plane plane{Vec3(0.0), Vec3(1, -1, 0)};
  const PlaneCutResult r = cut::cutByPlane(m, plane, {1e-9});
  expectPromises(m, plane, 1e-9, r);
  EXPECT_NEAR(r.report.volumeAbove, 0.5, 1e-12);
  EXPECT_NEAR(r.report.capArea, std::sqrt(2.0), 1e-12);
}

TEST(PlaneCut, PlaneContainingAFace) {
  // An L-shaped solid: a 2x1x1 base and a 1x1x1 column on it. The plane z = 1 holds the step's face.
  Volume v;
  v.nx = 4, v.ny = 3, v.nz = 4;
  v.spacing = Vec3(1.0);
  v.values.assign(v.nVoxels(), -1.0f);
  for (int k = 1; k <= 2; ++k)
    for (int i = 1; i <= (k == 1 ? 2 : 1); ++i) v.values[v.index(i, 1, k)] = 1.0f;
  const TriMesh m = extractIsosurface(v, {0.0, 1});
  // why: the marching-cubes step face lies half a voxel above the base's samples: z = 1.5.
  const Plane plane{Vec3(0, 0, 1.5), Vec3(0, 0, 1)};
  const PlaneCutResult r = cut::cutByPlane(m, plane, {1e-6});
  expectPromises(m, plane, 1e-6, r);
  EXPECT_EQ(r.report.piecesAbove, 1u);
  EXPECT_EQ(r.report.piecesBelow, 1u);
}

TEST(PlaneCut, TangentPlaneEitherCutsCleanlyOrIsRefused) {
  const TriMesh sphere = readMesh(test::cgalDataDir() + "/meshes/sphere966.off");
  const Aabb b = sphere.bounds();
  const double top = b.hi.z;
  const double rho = 1e-7 * b.size().z;
  for (double below : {1e-9, 1e-6, 1e-4, 1e-2}) {
    SCOPED_TRACE(below);
    const Plane plane{Vec3(0, 0, top - below * b.size().z), Vec3(0, 0, 1)};
    // Does a vertex lie further than rho below the plane? Then the plane cuts a cap off, and must.
    bool reaches = false;
    for (const Vec3& p : sphere.positions) reaches |= p.z < plane.point.z - rho;
    bool cutThrough = false;
    try {
      const PlaneCutResult r = cut::cutByPlane(sphere, plane, {rho});
      expectPromises(sphere, plane, rho, r);
      cutThrough = true;
    } catch (const cut::CutError& e) {
      EXPECT_NE(std::string(e.what()).find("miss"), std::string::npos) << e.what();  // the only reason here
    }
    // why: only the top vertex (and its neighbours just below, at 1e-4 of the height) may be within rho
    // of a plane this close; 1 % below the top, the plane crosses a ring of edges and cuts a small cap.
    if (below >= 1e-2) EXPECT_TRUE(cutThrough);
    if (cutThrough) EXPECT_TRUE(reaches);
  }
}

TEST(PlaneCut, TinyAndHugeRho) {
  const TriMesh skull = defaultSkullMesh();
  const Vec3 c = skull.bounds().center();
  const double median = edgeStats(skull).median;
  const Plane plane{c, Vec3(0.3, 0.2, 1.0)};
  for (double rho : {1e-9, 0.05}) {
    SCOPED_TRACE(rho);
    expectPromises(skull, plane, rho, cut::cutByPlane(skull, plane, {rho}));
  }
  // A rho far below the coordinates' precision, the plane through an input vertex (on it within rho):
  // grids of cells 2 rho wide would number cells past 64 bits. The cut still holds together (its
  // distances from the plane are then rounding, not rho, so they are not checked here).
  const Plane throughVertex{skull.positions[skull.triangles[0][0]], Vec3(0.3, 0.2, 1.0)};
  const PlaneCutResult tiny = cut::cutByPlane(skull, throughVertex, {1e-300});
  double volume = 0.0;
  for (const cut::PlaneCutPiece& piece : tiny.pieces) {
    EXPECT_TRUE(MeshAdjacency(piece.mesh()).isClosed());
    volume += signedVolume(piece.mesh());
  }
  EXPECT_GE(tiny.pieces.size(), 2u);
  EXPECT_NEAR(volume, signedVolume(skull), 1e-9 * signedVolume(skull));
  // rho larger than the triangles: the band holds whole triangles and the section may fold inside it.
  // Either every promise holds or the cut is refused with a reason; never a silent bad result.
  for (double rho : {2.0 * median, 5.0 * median}) {
    SCOPED_TRACE(rho);
    try {
      expectPromises(skull, plane, rho, cut::cutByPlane(skull, plane, {rho}));
    } catch (const cut::CutError& e) {
      EXPECT_NE(std::string(e.what()).find("move the plane"), std::string::npos) << e.what();
    }
  }
}

TEST(PlaneCut, VeryThinWall) {
  // A 10 x 10 x 0.02 mm plate cut across: the section is a long, 0.02 mm thin rectangle.
  const TriMesh plate = test::box(Vec3(0.0), Vec3(10.0, 10.0, 0.02));
  const Plane plane{Vec3(5.0, 0, 0), Vec3(1, 0.1, 0)};
  const PlaneCutResult r = cut::cutByPlane(plate, plane, {1e-4});
  expectPromises(plate, plane, 1e-4, r);
  EXPECT_NEAR(r.report.volumeAbove + r.report.volumeBelow, 2.0, 1e-12);
}

TEST(PlaneCut, OpenInputIsCutWithoutCaps) {
  const TriMesh head = readMesh(test::cgalDataDir() + "/meshes/head.off");
  const Plane plane{head.bounds().center(), Vec3(0, 0, 1)};
  const PlaneCutResult r = cut::cutByPlane(head, plane, {1e-4});
  EXPECT_FALSE(r.report.capped);
  EXPECT_EQ(r.report.capTriangles, 0u);
  EXPECT_LE(r.report.maxBorderDistance, 1e-4);
  double area = 0;
  for (const auto& p : r.pieces) area += surfaceArea(p.mesh());
  EXPECT_NEAR(area, surfaceArea(head), 1e-9 * area);  // why: no cap, so the areas add up alone
  // A closed mesh cut with open = true keeps its section open.
  const TriMesh skull = defaultSkullMesh();
  const PlaneCutResult s = cut::cutByPlane(skull, {skull.bounds().center(), Vec3(0, 0, 1)}, {0.05, true});
  EXPECT_FALSE(s.report.capped);
  EXPECT_FALSE(MeshAdjacency(s.pieces[0].mesh()).isClosed());
}

// An open cut has no cap to hold its split points on the plane: those near an input vertex (next to a
// vertex on the plane, where a triangle is thinner than rho) all move along their edges, and the cut
// keeps its promises. The CT skull and the phantom cut open by the property test's planes.
TEST(PlaneCut, OpenCutsSettleTheirSplitPointsAndKeepEveryPromise) {
  size_t settled = 0, near = 0, cuts = 0;
  for (const NamedMesh& m : realMeshes()) {
    if (m.name != "skull (CT)" && m.name != "phantom") continue;
    SCOPED_TRACE(m.name);
    const auto planes = test::propertyTestPlanes(m.mesh.bounds(), 50);
    for (int i = 0; i < 50; ++i) {
      const Plane plane{planes[i].first, planes[i].second};
      SCOPED_TRACE(i);
      try {
        const PlaneCutResult r = cut::cutByPlane(m.mesh, plane, {0.05, true});
        EXPECT_FALSE(r.report.capped);
        expectPromises(m.mesh, plane, 0.05, r);
        settled += r.report.diagnostics.settledVertices, near += r.report.newVerticesNearInput, ++cuts;
      } catch (const cut::CutError& e) {
        // why: an open cut caps nothing, so no cap can cross the surface: only a miss is refused.
        EXPECT_NE(std::string(e.what()).find("miss"), std::string::npos) << e.what();
      }
    }
  }
  std::printf("%zu open cuts: %zu split points settled, %zu new vertices near input ones\n", cuts, settled, near);
  EXPECT_GT(cuts, 80u);
  EXPECT_GT(settled, 0u);  // why: some split points come within rho of a vertex on the plane
}

TEST(PlaneCut, PlaneBetweenTwoComponentsSeparatesThemWithoutCaps) {
  // Regression: a plane that separates two components but touches no triangle crashed the capping
  // (an empty section); and vertices that no triangle uses made a missing plane look like a cut.
  TriMesh m = test::box(Vec3(0.0), Vec3(1.0));
  const TriMesh other = test::box(Vec3(2.0, 0.0, 0.0), Vec3(3.0, 1.0, 1.0));
  for (const Tri& t : other.triangles) m.triangles.push_back({t[0] + 8, t[1] + 8, t[2] + 8});
  m.positions.insert(m.positions.end(), other.positions.begin(), other.positions.end());
  const PlaneCutResult r = cut::cutByPlane(m, {Vec3(1.5, 0, 0), Vec3(1, 0, 0)}, {1e-3});
  EXPECT_EQ(r.report.piecesAbove, 1u);
  EXPECT_EQ(r.report.piecesBelow, 1u);
  EXPECT_EQ(r.report.capTriangles, 0u);
  EXPECT_NEAR(r.report.volumeAbove, 1.0, 1e-12);
  TriMesh stray = test::box(Vec3(0.0), Vec3(1.0));
  stray.positions.push_back(Vec3(5.0, 0, 0));  // used by no triangle
  EXPECT_THROW(cut::cutByPlane(stray, {Vec3(2.0, 0, 0), Vec3(1, 0, 0)}, {1e-3}), cut::CutError);
}

TEST(PlaneCut, InsideOutInputIsCutWithItsOwnOrientation) {
  // Regression: libcgal-demo's tetrahedron.off is closed and consistent but faces inward (volume
  // -1/6); the cap was stitched facing the wrong way and the cut refused. Its pieces now keep the
  // input's orientation, and their volumes add up to its negative volume.
  const TriMesh tet = readMesh(test::cgalDataDir() + "/meshes/tetrahedron.off");
  ASSERT_LT(signedVolume(tet), 0.0);
  const Plane plane{Vec3(0.1), Vec3(1, 1, 0.3)};
  const PlaneCutResult r = cut::cutByPlane(tet, plane, {1e-3});
  expectPromises(tet, plane, 1e-3, r);
  for (const auto& piece : r.pieces) EXPECT_LT(piece.volume, 0.0);
}

TEST(PlaneCut, RefusesNonManifoldInputAndLeavesItUnchanged) {
  TriMesh m = test::box(Vec3(0.0), Vec3(1.0));
  m.positions.push_back(Vec3(0.5, -1, 0.5));
  m.triangles.push_back({0, 1, 8});  // a fin on the edge 0-1: an edge of three triangles
  const TriMesh before = m;
  EXPECT_THROW(cut::cutByPlane(m, {Vec3(0.5), Vec3(1, 0, 0)}), cut::CutError);
  EXPECT_EQ(m, before);
}

TEST(PlaneCut, ASkullSectionHasSeveralLoopsAndPieces) {
  // A horizontal plane low through the CT skull meets the face and the jaw: several loops.
  const TriMesh skull = defaultSkullMesh();
  const Aabb b = skull.bounds();
  const Plane plane{b.lo + Vec3(0.5, 0.5, 0.3) * b.size(), Vec3(0, 0, 1)};
  const PlaneCutResult r = cut::cutByPlane(skull, plane, {0.05});
  expectPromises(skull, plane, 0.05, r);
  std::printf("skull at 30%% height: %zu loops, %zu pieces above, %zu below\n", r.report.borderLoops,
              r.report.piecesAbove, r.report.piecesBelow);
  EXPECT_GT(r.report.borderLoops, 2u);
}

// Regression: a cavity (an inward-facing shell nested in the solid, like the CT skull's inner table)
// that the plane does not reach came out as a piece of its own, of negative volume.
TEST(PlaneCut, ACavityThePlaneMissesStaysWithItsSolid) {
  TriMesh m = test::box(Vec3(0.0), Vec3(10.0));
  TriMesh cavity = test::box(Vec3(6.0), Vec3(8.0));
  const uint32_t base = uint32_t(m.positions.size());
  m.positions.insert(m.positions.end(), cavity.positions.begin(), cavity.positions.end());
  for (const Tri& t : cavity.triangles) m.triangles.push_back({base + t[0], base + t[2], base + t[1]});  // inward
  ASSERT_NEAR(signedVolume(m), 1000.0 - 8.0, 1e-9);
  const cut::PlaneCutResult r = cut::cutByPlane(m, {{0.0, 0.0, 3.0}, {0.0, 0.0, 1.0}}, {0.01});
  ASSERT_EQ(r.pieces.size(), 2u);  // one solid each side, the cavity inside the upper one
  EXPECT_EQ(r.report.piecesAbove, 1u);
  EXPECT_NEAR(r.pieces[0].volume, 700.0 - 8.0, 1e-9);
  EXPECT_NEAR(r.pieces[1].volume, 300.0, 1e-9);
  EXPECT_EQ(r.pieces[0].parentTriangle().size(), r.pieces[0].mesh().nTriangles());
  const MeshAdjacency a(r.pieces[0].mesh());
  EXPECT_TRUE(a.isClosed());
  EXPECT_EQ(connectedComponents(r.pieces[0].mesh(), a).count, 2u);
}

// A target with the fragment's tree finds the section through the tree instead of a scan of every
// vertex: the cut must come out the same, bit for bit, whichever way the section was found.
TEST(PlaneCut, TheTreeFindsTheSameSectionAsAScan) {
  const TriMesh skull = defaultSkullMesh();
  const AabbTree tree(skull);
  const cut::CutTarget target(skull, &tree);
  const Aabb box = skull.bounds();
  test::Random random(7);
  for (int i = 0; i < 8; ++i) {
    const auto [point, normal] = random.plane(box, 0.2, 0.8);
    const Plane plane{point, normal};
    SCOPED_TRACE(i);
    const PlaneCutResult scanned = cut::cutByPlane(skull, plane, {0.05});
    const PlaneCutResult viaTree = cut::cutByPlane(target, plane, {0.05});
    ASSERT_EQ(scanned.pieces.size(), viaTree.pieces.size());
    EXPECT_EQ(scanned.report.straddlingTriangles, viaTree.report.straddlingTriangles);
    for (size_t p = 0; p < scanned.pieces.size(); ++p) {
      EXPECT_EQ(scanned.pieces[p].mesh(), viaTree.pieces[p].mesh());
      EXPECT_EQ(scanned.pieces[p].parentTriangle(), viaTree.pieces[p].parentTriangle());
      EXPECT_EQ(scanned.pieces[p].volume, viaTree.pieces[p].volume);
    }
  }
}

// The largest piece of a prepared cut (and another as large as a quarter of the input) is marks on the
// input until asked for; then it is the same mesh as the one-shot call's (which compacts before it
// returns), once, whichever thread asks first.
TEST(PlaneCut, TheLargestPieceSharesTheInputUntilAskedFor) {
  const TriMesh skull = defaultSkullMesh();
  const AabbTree tree(skull);
  const cut::CutTarget target(skull, &tree);
  const Aabb box = skull.bounds();
  for (double height : {0.9, 0.5}) {
    SCOPED_TRACE(height);
    const Plane plane{box.lo + Vec3(0.5, 0.5, height) * box.size(), Vec3(0.1, 0.05, 1.0)};
    const PlaneCutResult prepared = cut::cutByPlane(target, plane, {0.05});
    const PlaneCutResult oneShot = cut::cutByPlane(skull, plane, {0.05});
    ASSERT_EQ(prepared.pieces.size(), oneShot.pieces.size());
    size_t lazy = 0, large = 0, largest = 0;
    for (size_t p = 0; p < prepared.pieces.size(); ++p) {
      if (prepared.pieces[p].sharesInput()) ++lazy, largest = p;
      large += oneShot.pieces[p].mesh().nTriangles() > skull.nTriangles() / 4;
    }
    // why: the largest piece and any other holding more than a quarter of the input stay marks (none
    // near that quarter on these planes); the cut compacts the others
    EXPECT_EQ(lazy, std::max<size_t>(large, 1));
    for (const cut::PlaneCutPiece& p : oneShot.pieces) EXPECT_FALSE(p.sharesInput());
    const cut::PlaneCutPiece copy = prepared.pieces[largest];  // copies share one mesh
    const TriMesh* seen[2] = {nullptr, nullptr};
    std::thread other([&] { seen[1] = &prepared.pieces[largest].mesh(); });
    seen[0] = &copy.mesh();
    other.join();
    EXPECT_EQ(seen[0], seen[1]);
    for (size_t p = 0; p < prepared.pieces.size(); ++p) {
      EXPECT_EQ(prepared.pieces[p].mesh(), oneShot.pieces[p].mesh());
      EXPECT_EQ(prepared.pieces[p].parentTriangle(), oneShot.pieces[p].parentTriangle());
      EXPECT_FALSE(prepared.pieces[p].sharesInput());
    }
    expectPromises(skull, plane, 0.05, prepared);
  }
}

// The patches the searches take whole: a partition of the triangles into connected patches of at most
// kPatchSize, each listing exactly the outside triangles across its edges.
TEST(PlaneCut, PatchesPartitionTheMeshIntoConnectedPatches) {
  const TriMesh skull = defaultSkullMesh();
  const cut::CutTarget target(skull);
  const cut::CutTarget::Patches& patches = target.patches();
  ASSERT_EQ(patches.of.size(), skull.nTriangles());
  ASSERT_EQ(patches.triangles.size(), skull.nTriangles());
  EXPECT_GT(patches.count(), skull.nTriangles() / cut::CutTarget::kPatchSize);
  EXPECT_LT(patches.count(), 4 * skull.nTriangles() / cut::CutTarget::kPatchSize);  // why: mostly full patches
  std::vector<uint8_t> seen(skull.nTriangles(), 0);
  const MeshAdjacency& adjacency = target.adjacency();
  for (uint32_t p = 0; p < patches.count(); ++p) {
    ASSERT_GE(patches.size(p), 1u);
    ASSERT_LE(patches.size(p), cut::CutTarget::kPatchSize);
    std::set<uint32_t> inside, around;
    for (uint32_t k = patches.begin[p]; k < patches.begin[p + 1]; ++k) {
      const uint32_t t = patches.triangles[k];
      EXPECT_EQ(patches.of[t], p);
      EXPECT_EQ(seen[t]++, 0);
      inside.insert(t);
    }
    // Connected: a search over the patch's own triangles from its first reaches them all.
    std::set<uint32_t> reached{patches.triangles[patches.begin[p]]};
    std::vector<uint32_t> stack(reached.begin(), reached.end());
    while (!stack.empty()) {
      const uint32_t t = stack.back();
      stack.pop_back();
      for (uint32_t i = 0; i < 3; ++i) {
        const uint32_t o = adjacency.opposite(3 * t + i);
        if (o >= engine::kNonManifold) continue;
        const uint32_t u = engine::triangleOf(o);
        if (inside.count(u) ? reached.insert(u).second : (around.insert(u), false)) stack.push_back(u);
      }
    }
    EXPECT_EQ(reached.size(), inside.size());
    const std::set<uint32_t> listed(patches.boundary.begin() + patches.boundaryBegin[p],
                                    patches.boundary.begin() + patches.boundaryBegin[p + 1]);
    EXPECT_EQ(listed, around);
  }
}

// Each patch's vertex list, which the copy of a region reads instead of the mesh: its corners name the
// triangles' vertices, each vertex once per patch, flagged shared exactly when another patch uses it,
// and the ordered numbering is a permutation of the vertices the triangles use. A mesh with a vertex no
// triangle uses (appended here) shows that such a vertex gets no ordered id.
TEST(PlaneCut, PatchVertexListsNameEachTrianglesCorners) {
  TriMesh skull = defaultSkullMesh();
  skull.positions.push_back(skull.positions[0]);  // unreferenced
  const cut::CutTarget target(skull);
  const cut::CutTarget::Patches& patches = target.patches();
  ASSERT_EQ(patches.vertexBegin.size(), patches.count() + 1);
  ASSERT_EQ(patches.corners.size(), 3 * skull.nTriangles());
  ASSERT_EQ(patches.sharedVertex.size(), patches.vertices.size());
  ASSERT_EQ(patches.orderOf.size(), skull.nVertices());
  EXPECT_EQ(patches.inputOf.size(), skull.nVertices() - 1);  // why: all but the appended one are used
  EXPECT_EQ(patches.orderOf.back(), 0xffffffffu);
  for (uint32_t k = 0; k < patches.inputOf.size(); ++k) ASSERT_EQ(patches.orderOf[patches.inputOf[k]], k);
  std::vector<std::set<uint32_t>> patchesOf(skull.nVertices());
  for (uint32_t p = 0; p < patches.count(); ++p)
    for (uint32_t k = patches.begin[p]; k < patches.begin[p + 1]; ++k)
      for (uint32_t v : skull.triangles[patches.triangles[k]]) patchesOf[v].insert(p);
  size_t shared = 0;
  for (uint32_t p = 0; p < patches.count(); ++p) {
    const uint32_t first = patches.vertexBegin[p], count = patches.vertexBegin[p + 1] - first;
    std::set<uint32_t> listed;
    for (uint32_t j = first; j < first + count; ++j) {
      const uint32_t v = patches.inputOf[patches.vertices[j]];
      EXPECT_TRUE(listed.insert(v).second) << "patch " << p << " lists vertex " << v << " twice";
      EXPECT_EQ(patches.sharedVertex[j] != 0, patchesOf[v].size() > 1) << "vertex " << v;
      shared += patches.sharedVertex[j];
    }
    std::set<uint32_t> used;
    for (uint32_t k = patches.begin[p]; k < patches.begin[p + 1]; ++k)
      for (int i = 0; i < 3; ++i) {
        const uint8_t corner = patches.corners[3 * size_t(k) + i];
        ASSERT_LT(corner, count);
        EXPECT_EQ(patches.inputOf[patches.vertices[first + corner]], skull.triangles[patches.triangles[k]][i]);
        used.insert(skull.triangles[patches.triangles[k]][i]);
      }
    EXPECT_EQ(listed, used);
  }
  // why: patches of about 64 triangles on a closed surface share their rim, roughly half their vertices
  EXPECT_GT(shared, patches.vertices.size() / 4);
  EXPECT_LT(shared, patches.vertices.size());
}

// Section 3.3.6: the searches from both sides run in turns (by solid and side while the section is
// cut, then by piece) and stop when only the largest piece's is left, so a cut taking a small piece
// off searches about twice that piece, not the whole skull.
TEST(PlaneCut, TheSearchesFollowTheSmallerPiece) {
  const TriMesh skull = defaultSkullMesh();
  const Aabb box = skull.bounds();
  const cut::CutTarget target(skull);
  const cut::CutTarget::Patches& patches = target.patches();
  size_t maxBoundary = 0;
  for (uint32_t p = 0; p < patches.count(); ++p)
    maxBoundary = std::max<size_t>(maxBoundary, patches.boundaryBegin[p + 1] - patches.boundaryBegin[p]);
  for (double height : {0.93, 0.85, 0.5}) {
    SCOPED_TRACE(height);
    const Plane plane{box.lo + Vec3(0.5, 0.5, height) * box.size(), Vec3(0.1, 0.05, 1.0)};
    const PlaneCutResult r = cut::cutByPlane(skull, plane, {0.05});
    expectPromises(skull, plane, 0.05, r);
    size_t largest = 0;
    for (const cut::PlaneCutPiece& p : r.pieces) largest = std::max(largest, p.mesh().nTriangles());
    const size_t others = skull.nTriangles() - std::min(skull.nTriangles(), largest);
    std::printf("plane at %.2f of the height: %zu of %zu triangles searched, %zu outside the largest piece\n", height,
                r.report.diagnostics.searchedTriangles, skull.nTriangles(), others);
    // why: the searches of both sides run in turns of 256 triangles each, the last patch of a turn
    // taking at most its neighbours whole, and stop when only the largest piece's runs; so that one
    // takes at most what the others took plus a turn each, never the whole mesh.
    const size_t turn = 256 + cut::CutTarget::kPatchSize * maxBoundary;
    EXPECT_LE(r.report.diagnostics.searchedTriangles, 2 * others + turn * (r.pieces.size() + 2 * r.report.borderLoops));
    if (height > 0.9) {
      EXPECT_LT(r.report.diagnostics.searchedTriangles, skull.nTriangles() / 4);
    }
  }
}

// Regression: a triangle wholly within rho of the plane that the border ran around (two of its edges border
// edges) left its third edge a chord between two border vertices that the cap could not do without, and
// the chord, shorter than 2 rho, was split at its midpoint: the CT skull and the property test's plane 16,
// written out, left 1 new vertex near an input one. The triangle, on the plane either way, now goes to the
// other side and the border runs along the chord: none near.
TEST(PlaneCut, AFlatEarOfTheBorderGoesToTheOtherSide) {
  const TriMesh m = defaultSkullMesh();
  const Plane plane{Vec3(173.74235741236612, 88.214779287918972, 125.57442604593651),
                    Vec3(0.29305924100694486, 0.82373305632571259, 1.6229204963417745)};
  const double rho = 0.05;  // as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_EQ(r.report.diagnostics.flatEarsMoved, 1u);
  EXPECT_EQ(r.report.diagnostics.releasedVertices, 0u);
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
}

// Regression: a split point within rho of another input vertex moved only to the nearest place on its edge
// rho from every input vertex, and stayed where the cap did not hold it there: handle.off and the property
// test's plane 33, written out, left 1 new vertex near an input one. It now tries the nearest such place on
// the other side of it too, which the cap holds: 1 moved, none near.
TEST(PlaneCut, ASplitPointTakesThePlaceOnItsOtherSideWhereTheNearerFails) {
  const TriMesh m = readMesh(test::cgalDataDir() + "/meshes/handle.off");
  const Plane plane{Vec3(0.034032186785397878, -0.059299079958367418, 0.14025054020287264),
                    Vec3(0.14697470129877119, 2.2733451340715694, -0.73454766728706533)};
  const double rho = 0.0013337020986712138;  // 1e-3 of the bounding box's diagonal, as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_EQ(r.report.diagnostics.releasedVertices, 0u);
  EXPECT_EQ(r.report.diagnostics.settledVertices, 1u);
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
}

// The promise no cut can keep: femur.off and the property test's plane 37, written out. An edge from 3.5 rho
// below the plane to 1.7 rho above it must be split within rho of the plane, and every point of it there
// lies within rho of another input vertex (the input is finer than rho there): 1 new vertex near an input
// one, counted as unavoidable, with the target's tree and without it.
TEST(PlaneCut, AnEdgeWhosePlacesNearThePlaneAreAllNearInputVerticesIsUnavoidablyNear) {
  const TriMesh m = readMesh(test::cgalDataDir() + "/meshes/femur.off");
  const Plane plane{Vec3(-0.053982256894481634, 0.12241348721513526, 0.19817502412389199),
                    Vec3(1.5465366890524506, 2.118886285789003, -0.34890118609181336)};
  const double rho = 0.0011282796750664262;  // 1e-3 of the bounding box's diagonal, as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_EQ(r.report.newVerticesNearInput, 1u);
  EXPECT_EQ(r.report.unavoidablyNearInput, 1u);
  const AabbTree tree(m);
  const cut::CutTarget target(m, &tree);
  const PlaneCutResult prepared = cut::cutByPlane(target, plane, {rho});
  EXPECT_EQ(prepared.report.newVerticesNearInput, 1u);
  EXPECT_EQ(prepared.report.unavoidablyNearInput, 1u);
}

// Regression: a split point within rho of a corner of its triangles on the plane had a place on its edge rho
// from every input vertex, but there the border folded over that corner: bull.off and the property test's
// plane 4, written out, left 1 new vertex near an input one. A second cut now releases that corner (cut as
// above or below), which frees the point: 1 released, 2 attempts in all (one per cut), none near.
TEST(PlaneCut, ASplitPointNoPlaceHeldIsFreedByReleasingTheCornerNearIt) {
  const TriMesh m = readMesh(test::cgalDataDir() + "/meshes/bull.off");
  const Plane plane{Vec3(-0.02658968109778781, 0.26326805250527502, -0.075351455483764207),
                    Vec3(-0.29339910595939322, 0.83246186992667026, 0.41701112085036396)};
  const double rho = 0.0014511856008119705;  // 1e-3 of the bounding box's diagonal, as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_EQ(r.report.diagnostics.releasedVertices, 1u);
  EXPECT_EQ(r.report.diagnostics.attempts, 2u);
  EXPECT_GT(r.report.diagnostics.settledVertices, 0u);
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
}

// Regression: where the section's solids overlap (bones.off holds bones that touch), each is capped on its
// own, but a split point's move out of its cap was refused when another solid's border vertex lay in what
// its cap gained: the property test's plane 40, written out, left 1 new vertex near an input one. Only its
// own solid's border counts now: 1 moved, none near.
TEST(PlaneCut, AnotherSolidsBorderDoesNotHoldASplitPointInPlace) {
  const TriMesh m = readMesh(test::cgalDataDir() + "/meshes/bones.off");
  const Plane plane{Vec3(-1.5993933492355552, -0.60935933715267421, -0.83566428409755322),
                    Vec3(-0.66694335752937073, 1.7789243360910374, 0.44977402538745631)};
  const double rho = 0.012603420529879974;  // 1e-3 of the bounding box's diagonal, as in the property test
  const PlaneCutResult r = cutKeepingPromises(m, plane, rho);
  EXPECT_EQ(r.report.diagnostics.releasedVertices, 0u);
  EXPECT_EQ(r.report.diagnostics.settledVertices, 1u);
  EXPECT_EQ(r.report.newVerticesNearInput, 0u);
}
