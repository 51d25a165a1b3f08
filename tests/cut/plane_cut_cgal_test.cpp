// CGAL as the referee of planar cuts: pieces free of self-intersections, closed and outward for CGAL,
// and volumes that CGAL measures the same.
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <glm/geometric.hpp>
#include <set>
#include <tuple>

#include "cgal_support.h"
#include "cut/plane_cut.h"
#include "engine/default_data.h"
#include "engine/mesh_io.h"
#include "engine/phantom.h"
#include "test_support.h"

namespace PMP = CGAL::Polygon_mesh_processing;
using namespace engine;

namespace {

struct Case {
  std::string name;
  TriMesh mesh;
  double rho;
};

// The sample: the CT skull and the phantom with rho in mm, five libcgal-demo meshes with rho relative
// to their size (they are about unit-sized).
std::vector<Case> sample(double rhoMm, double rhoRelative) {
  std::vector<Case> cases = {{"skull (CT)", defaultSkullMesh(), rhoMm}, {"phantom", skullPhantom({2.0}), rhoMm}};
  for (const char* name : {"femur", "bunny00", "elephant", "knot1", "fandisk"}) {
    TriMesh m = readMesh(test::cgalDataDir() + "/meshes/" + name + ".off");
    const double rho = rhoRelative * glm::length(m.bounds().size());
    cases.push_back({name, std::move(m), rho});
  }
  return cases;
}

// Each piece of r closed, free of self-intersections, outward and of the volume it reports, for CGAL.
// Returns how many pieces it checked. inputPairs: the input's own self-intersections (pairs of input
// triangles, smaller first), which pieces of surface triangles from them may keep.
size_t expectPiecesCleanForCgal(const cut::PlaneCutResult& r, int plane,
                                const std::set<std::pair<uint32_t, uint32_t>>& inputPairs = {}) {
  for (const cut::PlaneCutPiece& piece : r.pieces) {
    const test::CgalMesh sm = test::toCgal(piece.mesh());
    EXPECT_TRUE(CGAL::is_closed(sm));
    std::vector<std::pair<test::CgalMesh::Face_index, test::CgalMesh::Face_index>> pairs;
    PMP::self_intersections(sm, std::back_inserter(pairs));
    size_t capCap = 0, capSurface = 0, surfaceSurface = 0;
    size_t fromInput = 0;
    for (const auto& [f, g2] : pairs) {
      const uint32_t pf = piece.parentTriangle()[f.idx()], pg = piece.parentTriangle()[g2.idx()];
      const bool a = pf == cut::kCapTriangle, b = pg == cut::kCapTriangle;
      (a && b ? capCap : (a || b ? capSurface : surfaceSurface))++;
      fromInput += !a && !b && inputPairs.count({std::min(pf, pg), std::max(pf, pg)});
    }
    EXPECT_EQ(pairs.size(), fromInput) << capCap << " cap-cap, " << capSurface << " cap-surface, " << surfaceSurface
                                       << " surface-surface pairs; plane " << plane;
    EXPECT_TRUE(PMP::is_outward_oriented(sm));
    EXPECT_NEAR(PMP::volume(sm), piece.volume, 1e-9 * std::abs(piece.volume));
  }
  return r.pieces.size();
}

// The pairs of m's triangles that intersect each other, for CGAL (smaller index first).
std::set<std::pair<uint32_t, uint32_t>> selfIntersectingPairs(const TriMesh& m) {
  const test::CgalMesh input = test::toCgal(m);
  std::vector<std::pair<test::CgalMesh::Face_index, test::CgalMesh::Face_index>> pairs;
  PMP::self_intersections(input, std::back_inserter(pairs));
  std::set<std::pair<uint32_t, uint32_t>> found;
  for (const auto& [f, g] : pairs) found.insert({std::min(f.idx(), g.idx()), std::max(f.idx(), g.idx())});
  return found;
}

void expectCleanForCgal(const std::vector<Case>& cases) {
  size_t checked = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const Aabb box = c.mesh.bounds();
    test::Random random(9);
    for (int i = 0; i < 4; ++i) {
      const auto [point, normal] = random.plane(box, 0.2, 0.8);
      const cut::Plane plane{point, normal};
      cut::PlaneCutResult r;
      try {
        r = cut::cutByPlane(c.mesh, plane, {c.rho});
      } catch (const cut::CutError&) {
        continue;  // the property test bounds how often this happens
      }
      checked += expectPiecesCleanForCgal(r, i);
    }
  }
  EXPECT_GT(checked, 40u);
}

}  // namespace

TEST(PlaneCutCgal, PiecesOfASampleOfCutsAreCleanSolidsForCgal) { expectCleanForCgal(sample(1e-5, 1e-7)); }

// Regression: with a rho band that catches vertices (rho = 0.05 mm on the 2 mm skull triangles),
// vertices left up to rho off the plane tilted the cap's triangles, and where the surface next to the
// border is shallow the cap crossed it (2 to 6 face pairs in about a quarter of the pieces). Such
// vertices are now released from the band (report.diagnostics.releasedVertices) and the cut is made again.
TEST(PlaneCutCgal, PiecesStayCleanWithAWideRhoBand) { expectCleanForCgal(sample(0.05, 1e-3)); }

namespace {

// The cuts of the sample by the property test's planes (rho 0.05 mm, or 1e-3 of the size) that keep
// takes (from the case and the result; keep also counts what it likes): their pieces are checked by
// expectPiecesCleanForCgal. Returns how many cuts and pieces it checked.
template <class Keep>
std::pair<size_t, size_t> checkPropertyCuts(const Keep& keep, const std::vector<Case>& cases = sample(0.05, 1e-3)) {
  size_t cuts = 0, pieces = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const auto planes = test::propertyTestPlanes(c.mesh.bounds(), 50);
    for (int i = 0; i < 50; ++i) {
      cut::PlaneCutResult r;
      try {
        r = cut::cutByPlane(c.mesh, {planes[i].first, planes[i].second}, {c.rho});
      } catch (const cut::CutError&) {
        continue;  // a plane that misses
      }
      if (!keep(c, r)) continue;
      pieces += expectPiecesCleanForCgal(r, i);
      ++cuts;
    }
  }
  return {cuts, pieces};
}

// The sample, and four more meshes whose property-test cuts make new fans (with rho as in that test).
std::vector<Case> sampleAndMore() {
  std::vector<Case> cases = sample(0.05, 1e-3);
  for (const char* name : {"armadillo", "bear", "dino", "refined_elephant"}) {
    TriMesh m = readMesh(test::cgalDataDir() + "/meshes/" + name + ".off");
    const double rho = 1e-3 * glm::length(m.bounds().size());
    cases.push_back({name, std::move(m), rho});
  }
  return cases;
}

// The cuts of cases (checkPropertyCuts) whose report counts something in field: how many cuts, how much
// they count in all, and how many pieces were checked.
struct Counted {
  size_t cuts = 0, count = 0, pieces = 0;
};
Counted checkCutsCounting(size_t cut::PlaneCutDiagnostics::*field,
                          const std::vector<Case>& cases = sample(0.05, 1e-3)) {
  Counted c;
  std::tie(c.cuts, c.pieces) = checkPropertyCuts(
      [&](const Case&, const cut::PlaneCutResult& r) {
        c.count += r.report.diagnostics.*field;
        return r.report.diagnostics.*field > 0;
      },
      cases);
  return c;
}

}  // namespace

// The cuts whose split points moved off the plane away from input vertices (report.diagnostics.settledVertices):
// their pieces stay clean solids, the caps tilted by up to rho at those points crossing neither
// themselves nor the surface.
TEST(PlaneCutCgal, CutsWithSettledSplitPointsGiveCleanSolids) {
  const Counted c = checkCutsCounting(&cut::PlaneCutDiagnostics::settledVertices);
  std::printf("%zu cuts with %zu settled split points, %zu pieces checked\n", c.cuts, c.count, c.pieces);
  EXPECT_GT(c.cuts, 8u);  // why: 12 of these cuts move split points (21 before the cap regions)
}

// The cuts in which cap triangles that crossed the surface next to them flipped an edge to the other
// diagonal of their quad (report.diagnostics.capFlips): the flipped triangles cross neither the rest of the cap nor
// the surface, and the pieces stay clean solids.
TEST(PlaneCutCgal, CutsWithCapFlipsGiveCleanSolids) {
  const Counted c = checkCutsCounting(&cut::PlaneCutDiagnostics::capFlips);
  std::printf("%zu cuts with %zu cap flips, %zu pieces checked\n", c.cuts, c.count, c.pieces);
  EXPECT_GT(c.cuts, 20u);  // why: 81 of these cuts flip 632 cap edges
}

// The cuts in which a split point's move would have turned its cap fan over or left it, so that the
// fan or the cap around it was triangulated anew (report.diagnostics.settledWithNewFan): the new triangles cross
// neither the rest of the cap nor the surface, and the pieces stay clean solids.
TEST(PlaneCutCgal, CutsWithNewCapFansGiveCleanSolids) {
  const Counted c = checkCutsCounting(&cut::PlaneCutDiagnostics::settledWithNewFan, sampleAndMore());
  std::printf("%zu cuts with %zu new cap fans, %zu pieces checked\n", c.cuts, c.count, c.pieces);
  // why: 3 of these cuts triangulate 3 fans or regions anew (6 before the cap regions made more releases
  // needless; in the sample alone, 51 cuts and 202 fans before the cap flips)
  EXPECT_GT(c.cuts, 1u);
}

// The cuts with chords (edges inside one side between two border vertices) left whole, where the cap
// does not take them or takes the other diagonal of its two triangles at them (report.diagnostics.chordsKeptWhole,
// chordsFlipped): no edge has three triangles or four, and the flipped cap triangles cross nothing.
TEST(PlaneCutCgal, CutsWithChordsKeptWholeGiveCleanSolids) {
  size_t chords = 0, flipped = 0;
  const auto [cuts, pieces] = checkPropertyCuts([&](const Case&, const cut::PlaneCutResult& r) {
    chords += r.report.diagnostics.chordsKeptWhole, flipped += r.report.diagnostics.chordsFlipped;
    return r.report.diagnostics.chordsKeptWhole > 0;
  });
  std::printf("%zu cuts with %zu chords kept whole (%zu flipped), %zu pieces checked\n", cuts, chords, flipped, pieces);
  EXPECT_GT(cuts, 5u);     // why: 27 of these cuts keep 44 chords whole
  EXPECT_GT(flipped, 0u);  // why: 16 of them by the other diagonal
}

// man.off and the property test's plane 23 (plane_cut_test.cpp's
// ANewFanThatWouldCrossTheSurfaceTakesAnotherTriangulation): the fan triangulated anew off the surface
// leaves clean solids.
TEST(PlaneCutCgal, FansTriangulatedOffTheSurfaceGiveCleanSolids) {
  const TriMesh m = readMesh(test::cgalDataDir() + "/meshes/man.off");
  const cut::Plane plane{Vec3(-0.01762247228311864, 0.0073343177275981275, 0.14456436582646559),
                         Vec3(1.2317783680085328, 2.1587285288067357, -1.4264788954012206)};
  const cut::PlaneCutResult r = cut::cutByPlane(m, plane, {0.001125075905288172});
  EXPECT_GE(r.report.diagnostics.settledWithNewFan, 1u);  // why: the case this test takes to CGAL
  // man.off intersects itself: its pieces may keep those pairs of its triangles, and no others.
  const auto inputPairs = selfIntersectingPairs(m);
  EXPECT_FALSE(inputPairs.empty());
  EXPECT_GE(expectPiecesCleanForCgal(r, 23, inputPairs), 2u);
}

// The cuts in which a crossing no flip held took the cap triangles around it anew (report.diagnostics.capRegions):
// the new triangles cross neither the rest of the cap nor the surface, and the pieces stay clean solids.
TEST(PlaneCutCgal, CutsWithCapRegionsGiveCleanSolids) {
  const Counted c = checkCutsCounting(&cut::PlaneCutDiagnostics::capRegions, sampleAndMore());
  std::printf("%zu cuts with %zu cap regions, %zu pieces checked\n", c.cuts, c.count, c.pieces);
  EXPECT_GT(c.cuts, 10u);  // why: 18 of these cuts take 21 regions anew
}

// The cuts in which an edge too short for a split point rho from both its ends was split at its released
// end (report.diagnostics.collapsedEdges): the border runs through that vertex, up to rho off the plane, and the
// pieces stay clean solids.
TEST(PlaneCutCgal, CutsWithEdgesSplitAtTheirEndGiveCleanSolids) {
  const Counted c = checkCutsCounting(&cut::PlaneCutDiagnostics::collapsedEdges, sampleAndMore());
  std::printf("%zu cuts with %zu edges split at their end, %zu pieces checked\n", c.cuts, c.count, c.pieces);
  EXPECT_GT(c.cuts, 0u);  // why: 1 of these cuts splits 1 edge at its end
}

// The bench's small piece off the CT skull meshed at 330^3 (plane_cut_test.cpp's
// AnEdgeTooShortForASplitPointIsSplitAtItsReleasedEnd): both sides, the 1M-triangle one included, are
// clean solids with the edge split at its released end.
TEST(PlaneCutCgal, TheBenchsSmallPieceWithAnEdgeSplitAtItsEndIsClean) {
  const TriMesh m = test::benchSkullMesh();
  const auto [point, normal] = test::benchCutPlane(m, true);
  const cut::PlaneCutResult r = cut::cutByPlane(m, {point, normal}, {1e-4 * glm::length(m.bounds().size())});
  EXPECT_GE(r.report.diagnostics.collapsedEdges, 1u);  // why: the case this test takes to CGAL
  EXPECT_GE(expectPiecesCleanForCgal(r, -1), 2u);
}

// The cuts in which a triangle wholly within rho of the plane, an ear of the border, went to the other side
// so that the border runs along its third edge (report.diagnostics.flatEarsMoved): the pieces stay clean solids.
TEST(PlaneCutCgal, CutsWithFlatEarsMovedGiveCleanSolids) {
  const Counted c = checkCutsCounting(&cut::PlaneCutDiagnostics::flatEarsMoved, sampleAndMore());
  std::printf("%zu cuts with %zu flat ears moved, %zu pieces checked\n", c.cuts, c.count, c.pieces);
  EXPECT_GT(c.cuts, 5u);  // why: 10 of these cuts move 16 ears
}

// bull.off and the property test's plane 4 (plane_cut_test.cpp's
// ASplitPointNoPlaceHeldIsFreedByReleasingTheCornerNearIt): the second cut, with the corner released, leaves
// clean solids. bull.off intersects itself (three pairs of triangles, which a piece keeps), and nowhere else.
TEST(PlaneCutCgal, ASecondCutWithACornerReleasedGivesCleanSolids) {
  const TriMesh m = readMesh(test::cgalDataDir() + "/meshes/bull.off");
  const cut::Plane plane{Vec3(-0.02658968109778781, 0.26326805250527502, -0.075351455483764207),
                         Vec3(-0.29339910595939322, 0.83246186992667026, 0.41701112085036396)};
  const cut::PlaneCutResult r = cut::cutByPlane(m, plane, {0.0014511856008119705});
  EXPECT_GT(r.report.diagnostics.attempts, 1u);  // why: the second cut, the case this test takes to CGAL
  const auto inputPairs = selfIntersectingPairs(m);
  EXPECT_FALSE(inputPairs.empty());  // why: bull.off crosses itself; the pieces may keep those pairs only
  EXPECT_GE(expectPiecesCleanForCgal(r, 4, inputPairs), 2u);
}

// The random-plane property test lets four meshes refuse planes that cut them, because "the surface
// intersects itself at the plane". Each such refusal must be true for CGAL: a pair of the mesh's
// triangles that intersect each other, both reaching into the band rho about the plane.
TEST(PlaneCutCgal, EveryRefusedPropertyPlaneMeetsASelfIntersectionWithinRho) {
  size_t refusals = 0;
  for (const char* name : {"cow", "man", "elk", "diplodocus"}) {
    SCOPED_TRACE(name);
    const TriMesh m = readMesh(test::cgalDataDir() + "/meshes/" + name + ".off");
    const std::set<std::pair<uint32_t, uint32_t>> pairs = selfIntersectingPairs(m);
    EXPECT_FALSE(pairs.empty());
    const Aabb box = m.bounds();
    const double rho = 1e-3 * glm::length(box.size());  // as in the property test
    const auto planes = test::propertyTestPlanes(box, 50);
    for (int i = 0; i < 50; ++i) {
      SCOPED_TRACE(i);
      const Vec3 n = glm::normalize(planes[i].second);
      const double offset = glm::dot(n, planes[i].first);
      try {
        cut::cutByPlane(m, {planes[i].first, planes[i].second}, {rho});
        continue;
      } catch (const cut::CutError& e) {
        if (std::string(e.what()).find("miss") != std::string::npos) continue;
      }
      ++refusals;
      const auto inBand = [&](uint32_t t) {
        double lo = 1e300, hi = -1e300;
        for (uint32_t v : m.triangles[t]) {
          const double d = glm::dot(n, m.positions[v]) - offset;
          lo = std::min(lo, d), hi = std::max(hi, d);
        }
        return lo <= rho && hi >= -rho;
      };
      bool found = false;
      for (const auto& [f, g] : pairs) found |= inBand(f) && inBand(g);
      EXPECT_TRUE(found) << "refused, but no self-intersecting pair comes within rho of the plane";
    }
  }
  // why: these meshes cross themselves in many places; the property test bounds the count.
  EXPECT_GT(refusals, 0u);
}
