// repairMesh on the damaged corpus: every case comes out closed, manifold, outward, without
// self-intersection (by our exact test; CGAL referees in mesh_repair_cgal_test.cpp), within its stated
// distance of the input; the local repairs do the work unless a case needs the wrap.
#include "cut/mesh_repair.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>

#include "damaged_meshes.h"
#include "engine/default_data.h"
#include "engine/error.h"
#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"
#include "test_support.h"

namespace {

std::string names(const cut::MeshDiagnosis& d) {
  std::string s;
  for (const cut::MeshProblem& p : d.problems) s += cut::problemKindName(p.kind) + " ";
  return s;
}

// The promise, checked with engine code independent of the repair steps.
void expectSolid(const engine::TriMesh& m, const std::string& what) {
  ASSERT_FALSE(m.empty()) << what;
  m.validate();
  const engine::MeshAdjacency adj(m);
  EXPECT_TRUE(adj.isClosed()) << what;
  EXPECT_TRUE(adj.isManifold()) << what;
  EXPECT_TRUE(adj.isConsistentlyOriented()) << what;
  engine::TriMesh oriented = m;
  EXPECT_EQ(engine::orientOutward(oriented).flipped, 0u) << what << ": some part faced inward";
  EXPECT_GT(engine::signedVolume(m), 0.0) << what;
  EXPECT_TRUE(cut::selfIntersectingPairs(m, 1).empty()) << what;
  EXPECT_EQ(engine::nDegenerateTriangles(m), 0u) << what;
}

size_t stepCount(const cut::RepairReport& r, const std::string& name) {
  for (const cut::RepairStep& s : r.steps)
    if (s.name == name) return s.count;
  return 0;
}

}  // namespace

TEST(MeshRepair, EveryDamagedCaseBecomesACleanSolid) {
  for (const test::DamagedMesh& c : test::damagedCorpus()) {
    SCOPED_TRACE(c.name);
    cut::RepairParams params;
    params.alpha = c.alphaFraction * glm::length(c.mesh.bounds().size());
    const cut::RepairResult r = cut::repairMesh(c.mesh, params);
    std::string phases;
    for (const auto& [phase, ms] : r.report.timingsMs) phases += " " + phase + " " + std::to_string(int(ms));
    std::printf("%-24s %6zu -> %6zu triangles  %s  out->in %.3g  in->out %.3g  stated %.3g  ms:%s\n", c.name.c_str(),
                c.mesh.nTriangles(), r.mesh.nTriangles(), r.report.wrapped ? "wrapped" : "local  ",
                r.report.outputToInput, r.report.inputToOutput, r.report.statedDistance, phases.c_str());
    EXPECT_FALSE(r.report.before.clean()) << "the damage was not seen";
    EXPECT_TRUE(r.report.after.clean() || r.report.after.kinds() == std::vector{cut::MeshProblemKind::TinyIslands})
        << names(r.report.after);
    expectSolid(r.mesh, c.name);
    EXPECT_EQ(r.report.wrapped, c.needsWrap);
    EXPECT_LE(r.report.outputToInput, r.report.statedDistance + 1e-12) << "left its stated distance";
    EXPECT_TRUE(r.report.after.verdict(cut::MeshTool::PlaneCutSolid).usable);
    EXPECT_TRUE(r.report.after.verdict(cut::MeshTool::Printing3d).usable);
    if (!c.needsWrap) {
      // A local repair keeps the solid: volume within 1 % of the clean mesh it came from (times the copies).
      const double v = engine::signedVolume(c.clean), got = engine::signedVolume(r.mesh);
      const double copies = std::round(got / v);
      EXPECT_GE(copies, 1.0);
      EXPECT_NEAR(got, copies * v, 0.01 * copies * v);
    }
  }
}

TEST(MeshRepair, StepsCountWhatWasWrong) {
  const engine::TriMesh elephant = test::loadCgalMesh("elephant");
  // why: 1 in 100 of the elephant's triangles was copied, and the copies are what goes.
  const engine::TriMesh dup = test::duplicateTriangles(elephant, 100);
  EXPECT_EQ(stepCount(cut::repairMesh(dup).report, "duplicates"), dup.nTriangles() - elephant.nTriangles());
  // why: the soup's 3 corners per triangle collapse onto the elephant's vertices.
  const cut::RepairResult soup = cut::repairMesh(test::unweldedSoup(elephant));
  EXPECT_EQ(stepCount(soup.report, "weld"), 3 * elephant.nTriangles() - elephant.nVertices());
  EXPECT_EQ(soup.mesh.nTriangles(), elephant.nTriangles());
  EXPECT_EQ(soup.report.outputToInput, 0.0);  // nothing moved
  // why: one hole, filled by one patch.
  EXPECT_EQ(stepCount(cut::repairMesh(test::punchHole(elephant, 100, 12)).report, "fill_holes"), 1u);
  // why: the twin is reversed as a whole: all of its triangles flip.
  EXPECT_EQ(stepCount(cut::repairMesh(test::withFlippedComponent(elephant)).report, "orient"), elephant.nTriangles());
  // why: each needle collapses with one of the two halves of its split triangle.
  EXPECT_EQ(stepCount(cut::repairMesh(test::withNeedles(elephant, 5)).report, "degenerate"), 10u);
  EXPECT_EQ(stepCount(cut::repairMesh(test::withTinyIsland(elephant)).report, "tiny_islands"), 1u);
  // why: the fold is local, CGAL's removal re-meshes it without losing volume, so no wrap is needed.
  const cut::RepairResult fold = cut::repairMesh(test::foldVertex(elephant, 2000));
  EXPECT_GT(stepCount(fold.report, "self_intersections"), 0u);
  EXPECT_FALSE(fold.report.wrapped);
  // why: the shared vertex gets one copy, and both copies move apart.
  const cut::RepairResult twins = cut::repairMesh(test::mirroredTwin(elephant, false));
  EXPECT_EQ(stepCount(twins.report, "non_manifold_vertices"), 1u);
  EXPECT_EQ(stepCount(twins.report, "separate_copies"), 2u);
}

TEST(MeshRepair, CleanMeshComesBackUnchanged) {
  const engine::TriMesh fandisk = test::loadCgalMesh("fandisk");
  const cut::RepairResult r = cut::repairMesh(fandisk);
  EXPECT_FALSE(r.report.wrapped);
  for (const cut::RepairStep& s : r.report.steps) EXPECT_EQ(s.count, 0u) << s.name;
  EXPECT_EQ(r.mesh, fandisk);  // why: a clean mesh is returned as it is
  EXPECT_TRUE(r.report.after.clean());
  EXPECT_EQ(r.report.outputToInput, 0.0);
  EXPECT_EQ(r.report.inputToOutput, 0.0);
}

TEST(MeshRepair, ForcedWrapUsesTheGivenParametersAndStaysWithinOffset) {
  const engine::TriMesh fandisk = test::loadCgalMesh("fandisk");
  cut::RepairParams params;
  params.forceWrap = true;
  const double diagonal = glm::length(fandisk.bounds().size());
  params.alpha = diagonal / 50.0;
  params.offset = diagonal / 600.0;
  const cut::RepairResult r = cut::repairMesh(fandisk, params);
  EXPECT_TRUE(r.report.wrapped);
  EXPECT_EQ(r.report.alpha, params.alpha);
  EXPECT_EQ(r.report.offset, params.offset);
  expectSolid(r.mesh, "fandisk wrap");
  // why: wrap vertices sit on the offset surface; a closed input is inside the wrap, every input vertex
  // within about alpha of it (the wrap cannot enter gaps narrower than alpha).
  EXPECT_LE(r.report.outputToInput, 1.01 * params.offset);
  EXPECT_GE(r.report.outputToInput, 0.5 * params.offset);
  EXPECT_LE(r.report.inputToOutput, params.alpha + params.offset);
}

TEST(MeshRepair, WithoutWrappingAnOpenSurfaceIsRefused) {
  cut::RepairParams params;
  params.allowWrap = false;
  EXPECT_THROW(cut::repairMesh(test::loadCgalMesh("mushroom"), params), engine::GeometryError);
}

TEST(MeshRepair, EmptyMeshIsRefused) {
  EXPECT_THROW(cut::repairMesh(engine::TriMesh{}), engine::GeometryError);
  engine::TriMesh points;
  points.positions = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_THROW(cut::repairMesh(points), engine::GeometryError);
}

TEST(MeshRepair, CtSkullComesBackAsItWas) {
  const engine::TriMesh skull = engine::defaultSkullMesh();
  const cut::RepairResult r = cut::repairMesh(skull);
  std::printf("CT skull: %zu triangles, repair %.0f ms (check %.0f ms)\n", skull.nTriangles(),
              r.report.timingsMs.at("total"), r.report.timingsMs.at("check"));
  EXPECT_FALSE(r.report.wrapped);
  EXPECT_EQ(r.mesh.nTriangles(), skull.nTriangles());
  EXPECT_EQ(r.report.outputToInput, 0.0);
}
