// checkMesh on the damaged corpus (damaged_meshes.h): each flaw is named, and only that flaw; clean real
// meshes and the CT skull report nothing.
#include "cut/mesh_check.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "damaged_meshes.h"
#include "engine/default_data.h"
#include "engine/mesh_topology.h"
#include "test_support.h"

namespace {

using cut::MeshProblemKind;
using cut::MeshTool;
using Kinds = std::vector<MeshProblemKind>;

std::string names(const Kinds& kinds) {
  std::string s;
  for (MeshProblemKind k : kinds) s += cut::problemKindName(k) + " ";
  return s;
}

void expectKinds(const engine::TriMesh& mesh, const Kinds& expected, const std::string& what) {
  const cut::MeshDiagnosis d = cut::checkMesh(mesh);
  std::string words;
  for (const cut::MeshProblem& p : d.problems) words += "\n  " + p.words;
  EXPECT_EQ(d.kinds(), expected) << what << ": got " << names(d.kinds()) << ", expected " << names(expected) << words;
  for (const cut::MeshProblem& p : d.problems) {
    EXPECT_GT(p.count, 0u) << what << " " << cut::problemKindName(p.kind);
    EXPECT_FALSE(p.words.empty());
    EXPECT_FALSE(p.bbox.empty()) << what << " " << cut::problemKindName(p.kind);
    // The box of a problem lies within the mesh's box.
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(p.bbox.lo[a], d.bbox.lo[a]);
      EXPECT_LE(p.bbox.hi[a], d.bbox.hi[a]);
    }
  }
  EXPECT_EQ(d.tools.size(), 5u);
}

// The count of a problem, 0 when it is not reported (so a missing problem fails, never crashes).
size_t countOf(const cut::MeshDiagnosis& d, MeshProblemKind kind) {
  const cut::MeshProblem* p = d.find(kind);
  return p ? p->count : 0;
}

const engine::TriMesh& elephant() {
  static const engine::TriMesh m = test::loadCgalMesh("elephant");
  return m;
}

}  // namespace

TEST(MeshCheck, CleanRealMeshesReportNothingAndEveryToolWorks) {
  for (const char* name : {"elephant", "fandisk", "sphere966", "cube-meshed", "bunny00", "femur"}) {
    SCOPED_TRACE(name);
    const cut::MeshDiagnosis d = cut::checkMesh(test::loadCgalMesh(name));
    EXPECT_TRUE(d.clean()) << names(d.kinds());
    EXPECT_EQ(d.components, 1u);
    for (const cut::ToolVerdict& v : d.tools) EXPECT_TRUE(v.usable) << cut::toolName(v.tool) << ": " << v.reason;
  }
}

TEST(MeshCheck, TheCtSkullIsClean) {
  const engine::TriMesh skull = engine::defaultSkullMesh();
  const cut::MeshDiagnosis d = cut::checkMesh(skull);
  std::printf("CT skull: %zu triangles, %zu components, check %.0f ms\n", d.triangles, d.components, d.ms);
  EXPECT_TRUE(d.clean()) << names(d.kinds());
  EXPECT_TRUE(d.verdict(MeshTool::PlaneCutSolid).usable);
  EXPECT_TRUE(d.verdict(MeshTool::Printing3d).usable);
}

TEST(MeshCheck, EmptyMeshIsOneProblemAndNoTool) {
  const cut::MeshDiagnosis d = cut::checkMesh(engine::TriMesh{});
  EXPECT_EQ(d.kinds(), Kinds{MeshProblemKind::Empty});
  for (const cut::ToolVerdict& v : d.tools) EXPECT_FALSE(v.usable);
}

TEST(MeshCheck, PunchedHoleIsASmallHole) {
  // 12 triangles of the elephant's ~5.5k: a loop about 7 % of the diagonal across, below the 10 % limit.
  const engine::TriMesh m = test::punchHole(elephant(), 100, 12);
  expectKinds(m, {MeshProblemKind::SmallHoles}, "hole");
  const cut::MeshDiagnosis d = cut::checkMesh(m);
  EXPECT_EQ(countOf(d, MeshProblemKind::SmallHoles), 1u);
  EXPECT_FALSE(d.verdict(MeshTool::PlaneCutSolid).usable);
  EXPECT_TRUE(d.verdict(MeshTool::PlaneCutSurface).usable);  // an open surface can still be cut as a surface
  EXPECT_TRUE(d.verdict(MeshTool::ContourCut).usable);
  EXPECT_FALSE(d.verdict(MeshTool::Haptics).usable);
  EXPECT_FALSE(d.verdict(MeshTool::Printing3d).usable);
}

TEST(MeshCheck, RealOpenSurfaceHasLargeOpenings) {
  // mushroom: libcgal-demo's open cap, one border as wide as the mesh.
  const cut::MeshDiagnosis d = cut::checkMesh(test::loadCgalMesh("mushroom"));
  EXPECT_TRUE(d.has(MeshProblemKind::LargeOpenings)) << names(d.kinds());
  EXPECT_FALSE(d.has(MeshProblemKind::SmallHoles));
  EXPECT_FALSE(d.verdict(MeshTool::PlaneCutSolid).usable);
}

TEST(MeshCheck, DuplicatedTrianglesAreCountedOnce) {
  const engine::TriMesh m = test::duplicateTriangles(elephant(), 100);
  const size_t added = m.nTriangles() - elephant().nTriangles();
  expectKinds(m, {MeshProblemKind::DuplicateTriangles}, "duplicates");
  const cut::MeshDiagnosis d = cut::checkMesh(m);
  EXPECT_EQ(countOf(d, MeshProblemKind::DuplicateTriangles), added);
  EXPECT_FALSE(d.verdict(MeshTool::PlaneCutSurface).usable);  // the double layer makes edges of 4 triangles
}

TEST(MeshCheck, ReversedComponentFacesInward) {
  expectKinds(test::withFlippedComponent(elephant()), {MeshProblemKind::InwardComponents}, "flipped");
  const cut::MeshDiagnosis d = cut::checkMesh(test::withFlippedComponent(elephant()));
  EXPECT_EQ(countOf(d, MeshProblemKind::InwardComponents), 1u);
  EXPECT_EQ(d.components, 2u);
  EXPECT_FALSE(d.verdict(MeshTool::Haptics).usable);
}

TEST(MeshCheck, CavityIsNotInward) {
  // A shrunken reversed copy inside the (convex) sphere is an air pocket, not a flaw. At 50 % scale about
  // the centre it is 1/8 of the volume, far above the island limit, and crosses nothing.
  const engine::TriMesh sphere = test::loadCgalMesh("sphere966");
  engine::TriMesh inner = test::reversed(sphere);
  const engine::Vec3 c = sphere.bounds().center();
  for (engine::Vec3& p : inner.positions) p = c + 0.5 * (p - c);
  const cut::MeshDiagnosis d = cut::checkMesh(test::appended(sphere, inner));
  EXPECT_TRUE(d.clean()) << names(d.kinds());
  EXPECT_FALSE(d.has(MeshProblemKind::InwardComponents)) << names(d.kinds());
}

TEST(MeshCheck, TwinsSharingAVertexAreNonManifoldAtThatVertex) {
  const engine::TriMesh m = test::mirroredTwin(elephant(), false);
  expectKinds(m, {MeshProblemKind::NonManifoldVertices}, "vertex twin");
  EXPECT_EQ(countOf(cut::checkMesh(m), MeshProblemKind::NonManifoldVertices), 1u);
  EXPECT_FALSE(cut::checkMesh(m).verdict(MeshTool::Printing3d).usable);
}

TEST(MeshCheck, TwinsSharingAnEdgeAreNonManifoldAtThatEdge) {
  const engine::TriMesh m = test::mirroredTwin(elephant(), true);
  const cut::MeshDiagnosis d = cut::checkMesh(m);
  ASSERT_TRUE(d.has(MeshProblemKind::NonManifoldEdges)) << names(d.kinds());
  EXPECT_EQ(countOf(d, MeshProblemKind::NonManifoldEdges), 1u);
  // why: the edge's two ends are pinched too (their triangles form two fans joined only by that edge).
  expectKinds(m, {MeshProblemKind::NonManifoldEdges, MeshProblemKind::NonManifoldVertices}, "edge twin");
  EXPECT_EQ(countOf(d, MeshProblemKind::NonManifoldVertices), 2u);
  EXPECT_FALSE(d.verdict(MeshTool::PlaneCutSolid).usable);
  EXPECT_FALSE(d.verdict(MeshTool::ContourCut).usable);
}

TEST(MeshCheck, SpikeThroughTheSurfaceIntersectsItself) {
  const engine::TriMesh m = test::spikeThroughSurface(elephant());
  expectKinds(m, {MeshProblemKind::SelfIntersections}, "spike");
  EXPECT_FALSE(cut::checkMesh(m).verdict(MeshTool::Printing3d).usable);
  EXPECT_TRUE(cut::checkMesh(m).verdict(MeshTool::ContourCut).usable);  // topology is fine
}

TEST(MeshCheck, FoldedVertexIntersectsItself) {
  expectKinds(test::foldVertex(elephant(), 2000), {MeshProblemKind::SelfIntersections}, "fold");
}

TEST(MeshCheck, OverlappingCopiesIntersectAndTheCapIsBounded) {
  const engine::TriMesh m = test::overlappingCopy(elephant());
  expectKinds(m, {MeshProblemKind::SelfIntersections}, "overlap");
  cut::MeshCheckParams params;
  params.maxIntersectionPairs = 10;
  const cut::MeshDiagnosis d = cut::checkMesh(m, params);
  ASSERT_TRUE(d.has(MeshProblemKind::SelfIntersections));
  EXPECT_EQ(countOf(d, MeshProblemKind::SelfIntersections), 10u);
  EXPECT_TRUE(d.has(MeshProblemKind::SelfIntersections) && d.find(MeshProblemKind::SelfIntersections)->atLeast);
}

TEST(MeshCheck, NeedlesAreDegenerate) {
  const engine::TriMesh m = test::withNeedles(elephant(), 5);
  expectKinds(m, {MeshProblemKind::DegenerateTriangles}, "needles");
  EXPECT_EQ(countOf(cut::checkMesh(m), MeshProblemKind::DegenerateTriangles), 5u);
}

TEST(MeshCheck, StlSoupIsUnweldedAndNothingElse) {
  const engine::TriMesh m = test::unweldedSoup(elephant());
  expectKinds(m, {MeshProblemKind::UnweldedVertices}, "soup");
  const cut::MeshDiagnosis d = cut::checkMesh(m);
  // why: 3 corners per triangle, of which one per distinct vertex is kept.
  EXPECT_EQ(countOf(d, MeshProblemKind::UnweldedVertices), 3 * elephant().nTriangles() - elephant().nVertices());
  EXPECT_FALSE(d.verdict(MeshTool::PlaneCutSolid).usable);
  EXPECT_FALSE(d.verdict(MeshTool::ContourCut).usable);
}

TEST(MeshCheck, FlippedTrianglesAreInconsistent) {
  const engine::TriMesh m = test::flipSomeTriangles(elephant(), 500);
  expectKinds(m, {MeshProblemKind::InconsistentOrientation}, "flips");
  // why: each flipped triangle (none adjacent at this stride... nearly) disagrees with its 3 neighbours.
  EXPECT_GE(countOf(cut::checkMesh(m), MeshProblemKind::InconsistentOrientation), 3u);
  for (const std::string& path : test::inconsistentlyOrientedMeshPaths()) {
    SCOPED_TRACE(path);
    EXPECT_TRUE(cut::checkMesh(engine::readMesh(path)).has(MeshProblemKind::InconsistentOrientation));
  }
}

TEST(MeshCheck, SpeckBesideTheMeshIsATinyIsland) {
  const engine::TriMesh m = test::withTinyIsland(elephant());
  expectKinds(m, {MeshProblemKind::TinyIslands}, "speck");
  EXPECT_EQ(countOf(cut::checkMesh(m), MeshProblemKind::TinyIslands), 1u);
}

TEST(MeshCheck, RealNonManifoldMeshIsNamed) {
  for (const std::string& path : test::nonManifoldMeshPaths()) {
    SCOPED_TRACE(path);
    const cut::MeshDiagnosis d = cut::checkMesh(engine::readMesh(path));
    EXPECT_TRUE(d.has(MeshProblemKind::NonManifoldVertices) || d.has(MeshProblemKind::NonManifoldEdges))
        << names(d.kinds());
  }
}
