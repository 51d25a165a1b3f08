// CGAL as the referee of repairMesh and of checkMesh's self-intersection test: every repaired case is
// closed, vertex-manifold, bounds a volume (outward, cavities inward) and does not self-intersect by
// CGAL's own PMP functions; and our exact pair test agrees with CGAL's does_self_intersect.
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <glm/geometric.hpp>

#include "cgal_support.h"
#include "cut/mesh_check.h"
#include "cut/mesh_repair.h"
#include "damaged_meshes.h"

namespace PMP = CGAL::Polygon_mesh_processing;

TEST(MeshRepairCgal, RepairedCorpusPassesCgalsChecks) {
  for (const test::DamagedMesh& c : test::damagedCorpus()) {
    SCOPED_TRACE(c.name);
    cut::RepairParams params;
    // A coarse wrap (1/40 of the diagonal) where one is needed: the referee is about the result's
    // properties, and mesh_repair_test.cpp already runs the default alpha.
    params.alpha = (c.alphaFraction > 0 ? c.alphaFraction : 1.0 / 40) * glm::length(c.mesh.bounds().size());
    const cut::RepairResult r = cut::repairMesh(c.mesh, params);
    const test::CgalMesh sm = test::toCgal(r.mesh);
    EXPECT_TRUE(CGAL::is_closed(sm));
    EXPECT_TRUE(CGAL::is_triangle_mesh(sm));
    size_t pinched = 0;
    for (auto v : sm.vertices()) pinched += PMP::is_non_manifold_vertex(v, sm);
    EXPECT_EQ(pinched, 0u);
    EXPECT_FALSE(PMP::does_self_intersect(sm));
    EXPECT_TRUE(PMP::does_bound_a_volume(sm));
    EXPECT_GT(PMP::volume(sm), 0.0);
  }
}

TEST(MeshRepairCgal, OurSelfIntersectionTestAgreesWithCgal) {
  // On closed, manifold meshes (where CGAL's Surface_mesh takes them) both tests must say the same.
  const engine::TriMesh elephant = test::loadCgalMesh("elephant"), fandisk = test::loadCgalMesh("fandisk");
  const std::vector<std::pair<std::string, engine::TriMesh>> cases = {
      {"elephant", elephant},
      {"fandisk", fandisk},
      {"spike", test::spikeThroughSurface(elephant)},
      {"overlap", test::overlappingCopy(elephant)},
      {"flipped twin", test::withFlippedComponent(elephant)}};
  for (const auto& [name, m] : cases) {
    SCOPED_TRACE(name);
    const test::CgalMesh sm = test::toCgal(m);
    std::vector<std::pair<test::CgalMesh::Face_index, test::CgalMesh::Face_index>> cgalPairs;
    PMP::self_intersections(sm, std::back_inserter(cgalPairs));
    const auto ours = cut::selfIntersectingPairs(m, 1000000);
    EXPECT_EQ(ours.size(), cgalPairs.size());  // same pairs counted (faces are added in triangle order)
    std::vector<std::pair<uint32_t, uint32_t>> theirs;
    for (const auto& [f, g] : cgalPairs)
      theirs.emplace_back(std::min(uint32_t(f.idx()), uint32_t(g.idx())),
                          std::max(uint32_t(f.idx()), uint32_t(g.idx())));
    std::sort(theirs.begin(), theirs.end());
    EXPECT_EQ(ours, theirs);
  }
}
