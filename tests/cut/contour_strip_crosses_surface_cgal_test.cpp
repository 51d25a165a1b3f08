// Regression: the gap strip of a solid blade cut (the Fuchs-Kedem-Uselton minimum-area strip between the
// outer and the inner loop) can pass through the bone surface next to the cut, so that the plug or the
// skull around the hole intersects itself and later plane cuts through that part are refused as "the
// section crosses itself". Every solid cut either gives parts that CGAL finds free of self-intersection,
// or is refused with the strip's reason and changes nothing.
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <random>

#include "cgal_support.h"
#include "cut/contour_cut.h"
#include "cut/scene_cut.h"
#include "engine/default_data.h"
#include "engine/isosurface.h"
#include "engine/mesh_topology.h"
#include "engine/volume_io.h"
#include "test_support.h"

namespace PMP = CGAL::Polygon_mesh_processing;
using namespace engine;

TEST(ContourStripCrossesSurface, SolidBladeCutsOnTheCtSkullGivePartsFreeOfSelfIntersection) {
  // The mixed sequences' blade: circles of 6-12 mm traced at 96 points, tau = 0.5 mm, through the wall
  // along the inward normal, at random places of the CT skull meshed as in cut_sequence_test.
  const TriMesh skull = extractIsosurface(readVolume(test::skullCtPath()), {kDefaultSkullIso, 2});
  const auto geometry = FragmentGeometry::make(skull);
  Scene scene;
  const FragmentId id = scene.add({"bone", "skull (CT)", geometry, Pose{}, {}}, "load");
  const FragmentState& bone = scene.fragment(id);
  const cut::CutTarget target(skull);
  const Aabb box = skull.bounds();
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  size_t cuts = 0, stripRefused = 0, rerouted = 0;
  for (int i = 0; i < 120; ++i) {
    const Vec3 around = box.lo + box.size() * Vec3(u(rng), u(rng), u(rng));
    const double radius = 6.0 + 6.0 * u(rng);
    Vec3 inward;
    const std::vector<Vec3> circle = cut::circleOnSurface(bone, around, radius, 96, &inward);
    cut::ContourCutParams params;
    params.tau = 0.5;
    params.solid = true;
    params.direction = inward;
    cut::ContourCutResult r;
    try {
      r = cut::cutByContour(target, geometry->tree(), circle, params);
    } catch (const cut::CutError& e) {
      const std::string what = e.what();
      stripRefused += what.find("gap") != std::string::npos;
      continue;  // the other refusals (a wall too thin, a fold) are the contour tests' business
    }
    SCOPED_TRACE("cut " + std::to_string(i) + " around " + std::to_string(around.x) + "," + std::to_string(around.y) +
                 "," + std::to_string(around.z));
    ++cuts;
    rerouted += r.report.diagnostics.stripReroutes > 0;
    EXPECT_FALSE(PMP::does_self_intersect(test::toCgal(r.fragment)));
    Vec3 centre(0.0);
    for (const Vec3& p : circle) centre += p / double(circle.size());
    cut::compactMesh(r.remainder);
    const TriMesh rim = engine::trianglesAround(r.remainder, centre, 2 * radius + 10.0);
    EXPECT_FALSE(PMP::does_self_intersect(test::toCgal(rim)));
  }
  std::printf("  %zu solid cuts (%zu with a re-routed strip), %zu refused for the strip\n", cuts, rerouted,
              stripRefused);
  EXPECT_GE(cuts, 20u);
}
