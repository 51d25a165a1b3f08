// Sequences of cuts (issue 8): random plane cuts and solid blade cuts of random fragments, some moved
// first, many through earlier caps (wedges, re-cuts, blade cuts across a plane cut's cap), on the CT
// skull and the phantom. After every step each fragment is closed, manifold and
// oriented and the total volume is the input's; a refused cut changes nothing; undoing every step gives
// back the input bit for bit.
#include <gtest/gtest.h>

#include <random>

#include "cut/contour_cut.h"
#include "cut/scene_cut.h"
#include "engine/default_data.h"
#include "engine/isosurface.h"
#include "engine/mesh_topology.h"
#include "engine/phantom.h"
#include "engine/volume_io.h"
#include "test_support.h"

namespace {

using namespace engine;

struct Named {
  std::string name;
  TriMesh mesh;
};

std::vector<Named> inputs() {
  return {{"skull (CT)", extractIsosurface(readVolume(test::skullCtPath()), {kDefaultSkullIso, 2})},
          {"phantom", skullPhantom({2.0})}};
}

void expectSolid(const FragmentState& f) {
  const MeshAdjacency a(f.geometry->mesh());
  EXPECT_TRUE(a.isClosed()) << f.name;
  EXPECT_TRUE(a.isManifold()) << f.name;
  EXPECT_TRUE(a.isConsistentlyOriented()) << f.name;
  EXPECT_GT(f.geometry->volume(), 0.0) << f.name;
}

struct Counts {
  size_t cuts = 0, refused = 0, moves = 0, blades = 0, bladeRefused = 0;
};

// 100 sequences of ten steps on each input; bladeShare of the steps are solid blade cuts.
void runSequences(double bladeShare, std::vector<Counts>& counts) {
  for (const Named& input : inputs()) {
    SCOPED_TRACE(input.name);
    const auto geometry = FragmentGeometry::make(input.mesh);
    const double v0 = geometry->volume();
    size_t cuts = 0, refused = 0, moves = 0, blades = 0, bladeRefused = 0;  // plane refusals other than misses
    for (unsigned seed = 0; seed < 100; ++seed) {
      SCOPED_TRACE("seed " + std::to_string(seed));
      std::mt19937 rng(seed);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      std::normal_distribution<double> g(0.0, 1.0);
      Scene scene;
      scene.add({"bone", input.name, geometry, Pose{}, {}}, "load");
      const auto initial = scene.snapshot();
      std::vector<cut::Plane> planes;
      for (int step = 0; step < 10; ++step) {
        const auto& fragments = scene.current().fragments;
        const FragmentState f = fragments[size_t(u(rng) * double(fragments.size())) % fragments.size()];
        if (u(rng) < 0.2) {  // move it first: later cuts go through a posed fragment
          const Pose moved =
              Pose::translationBy({g(rng) * 5.0, g(rng) * 5.0, g(rng) * 5.0}) *
              Pose::rotationAbout(f.geometry->bounds().center(), {g(rng), g(rng), g(rng) + 1e-3}, g(rng) * 20.0) *
              f.pose;
          scene.setPose(f.id, moved, "move");
          ++moves;
          continue;
        }
        SceneSnapshot one;
        one.fragments.push_back(scene.fragment(f.id));
        const Aabb box = one.worldBounds();
        if (u(rng) < bladeShare) {
          // A solid blade cut: a circle traced on the surface, through the bone wall along the inward
          // normal; near an earlier plane half of the time, so it crosses that cut's cap.
          Vec3 around = box.lo + box.size() * Vec3(u(rng), u(rng), u(rng));
          if (!planes.empty() && u(rng) < 0.5)
            around = planes[size_t(u(rng) * double(planes.size())) % planes.size()].point;
          Vec3 inward;
          const std::vector<Vec3> circle =
              cut::circleOnSurface(scene.fragment(f.id), around, 6.0 + 6.0 * u(rng), 96, &inward);
          cut::ContourCutParams params;
          params.tau = 0.5;
          params.solid = true;
          params.direction = inward;
          const auto before = scene.snapshot();
          try {
            cut::cutFragmentByContour(scene, f.id, circle, params);
            ++blades;
          } catch (const cut::CutError&) {
            ++bladeRefused;  // a wall too thin or a fold: refused, and nothing changed
            EXPECT_EQ(scene.snapshot(), before);
          }
          double total = 0.0;
          for (const FragmentState& h : scene.current().fragments) {
            expectSolid(h);
            total += h.geometry->volume();
          }
          ASSERT_NEAR(total, v0, 1e-9 * v0 * double(cuts + blades + 1));
          continue;
        }
        cut::Plane plane;
        if (!planes.empty() && u(rng) < 0.3) {
          // Near an earlier plane, tilted: the new cut crosses that cut's cap (a wedge, a re-cut).
          plane = planes[size_t(u(rng) * double(planes.size())) % planes.size()];
          plane.point += Vec3(g(rng), g(rng), g(rng)) * 2.0;
          plane.normal = glm::normalize(plane.normal) + Vec3(g(rng), g(rng), g(rng)) * 0.3;
        } else {
          plane.point = box.lo + box.size() * Vec3(0.2 + 0.6 * u(rng), 0.2 + 0.6 * u(rng), 0.2 + 0.6 * u(rng));
          plane.normal = Vec3(g(rng), g(rng), g(rng));
        }
        const auto before = scene.snapshot();
        try {
          cut::cutFragmentByPlane(scene, f.id, plane, {0.05});
          planes.push_back(plane);
          ++cuts;
        } catch (const cut::CutError& e) {
          // A plane through the fragment's box may miss the bone itself: that refusal is right. Any
          // other must be rare (the cap would cross the surface next to it, tangent planes).
          if (std::string(e.what()).find("miss") == std::string::npos) {
            ++refused;
            std::printf("refused: %s\n", e.what());
          }
          EXPECT_EQ(scene.snapshot(), before);  // refused: the very same scene
        }
        double total = 0.0;
        for (const FragmentState& h : scene.current().fragments) {
          expectSolid(h);
          total += h.geometry->volume();
        }
        ASSERT_NEAR(total, v0, 1e-9 * v0 * double(cuts + 1));
      }
      while (scene.undoLabels().size() > 1) scene.undo();  // every step but the load
      ASSERT_TRUE(scene.current().sameContent(*initial));
      EXPECT_EQ(scene.current().fragments[0].geometry->mesh(), input.mesh);  // bit for bit
      EXPECT_EQ(scene.current().fragments[0].pose, Pose{});
    }
    std::printf(
        "%s: %zu plane cuts, %zu refused (other than missing the bone), %zu solid blade cuts (%zu refused), "
        "%zu moves over 100 sequences\n",
        input.name.c_str(), cuts, refused, blades, bladeRefused, moves);
    counts.push_back({cuts, refused, moves, blades, bladeRefused});
  }
}

TEST(CutSequence, TenRandomPlaneCutsKeepEveryFragmentSolidAndUndoRestoresTheInput) {
  std::vector<Counts> counts;
  runSequences(0.0, counts);
  for (const Counts& c : counts) {
    EXPECT_GT(c.cuts, 500u);
    EXPECT_LE(c.refused, c.cuts / 100);  // plane cuts of clean solids are refused only when they miss
  }
}

// With solid blade cuts in the mix (a third of the steps, half of them across an earlier plane cut's
// cap). Every cut gives closed solids or is refused and changes nothing, and undo restores the input.
// Known (issue 4): the gap strip of a solid cut is not checked against the surface, and some later plane
// cuts through such a fragment are refused as crossing itself; they are counted, not hidden.
TEST(CutSequence, PlaneAndBladeCutsMixedNeverLeaveAnOpenPartAndUndoRestoresTheInput) {
  std::vector<Counts> counts;
  runSequences(0.3, counts);
  for (const Counts& c : counts) {
    EXPECT_GT(c.cuts, 400u);
    EXPECT_GT(c.blades, 50u);
  }
}

}  // namespace
