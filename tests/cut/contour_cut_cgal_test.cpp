// CGAL as the referee of contour cuts: the parts of a solid cut (the bone plug closed by the
// minimum-area strip, and the skull around the hole) are free of self-intersections, closed and
// outward for CGAL, and their volumes, as CGAL measures them, add up to the input's.
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>

#include "cgal_support.h"
#include "cut/contour_cut.h"
#include "engine/aabb_tree.h"
#include "engine/default_data.h"
#include "engine/mesh_topology.h"
#include "engine/phantom.h"

namespace PMP = CGAL::Polygon_mesh_processing;
using namespace engine;

TEST(ContourCutCgal, SolidCutPartsDoNotSelfIntersectAndCgalAgreesOnTheirVolumes) {
  struct Case {
    std::string name;
    const TriMesh* mesh;
    Vec3 from;
    double radius;
  };
  const TriMesh skull = defaultSkullMesh(), phantom = skullPhantom({2.0});
  const std::vector<Case> cases = {{"phantom top", &phantom, phantom.bounds().center() + Vec3(0, 0, 200), 9.5},
                                   {"phantom side", &phantom, phantom.bounds().center() + Vec3(100, 0, 100), 6.0},
                                   {"skull top", &skull, skull.bounds().center() + Vec3(0, 0, 200), 9.5}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const AabbTree tree(*c.mesh);
    const Vec3 centre = tree.closestPoint(c.from)->point;
    Vec3 n(0.0);  // the outward normal around the centre
    for (const Tri& t : c.mesh->triangles) {
      const Vec3 a = c.mesh->positions[t[0]], b = c.mesh->positions[t[1]], d = c.mesh->positions[t[2]];
      if (glm::length((a + b + d) / 3.0 - centre) < c.radius) n += glm::cross(b - a, d - a);
    }
    n = glm::normalize(n);
    const Vec3 u = glm::normalize(glm::cross(n, Vec3(1, 0, 0))), v = glm::cross(n, u);
    std::vector<Vec3> path;
    for (int i = 0; i < 600; ++i) {
      const double a = 2 * M_PI * i / 600;
      path.push_back(tree.closestPoint(centre + c.radius * (std::cos(a) * u + std::sin(a) * v))->point);
    }
    cut::ContourCutParams params;
    params.solid = true;
    params.direction = -n;
    cut::ContourCutResult r = cut::cutByContour(*c.mesh, path, params);
    cut::compactMesh(r.remainder);
    double volume = 0;
    for (const TriMesh* part : {&r.fragment, &r.remainder}) {
      const test::CgalMesh sm = test::toCgal(*part);
      EXPECT_TRUE(CGAL::is_closed(sm));
      EXPECT_TRUE(PMP::is_outward_oriented(sm));
      volume += PMP::volume(sm);
    }
    const double v0 = PMP::volume(test::toCgal(*c.mesh));
    EXPECT_NEAR(volume, v0, 1e-9 * v0);
    // Self-intersections: the whole plug, and the skull within 10 mm of the hole (the rest is the input's).
    EXPECT_FALSE(PMP::does_self_intersect(test::toCgal(r.fragment)));
    EXPECT_FALSE(PMP::does_self_intersect(test::toCgal(engine::trianglesAround(r.remainder, centre, c.radius + 10.0))));
  }
}
