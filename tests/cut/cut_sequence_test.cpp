// Sequences of cuts: random plane cuts and solid blade cuts of random fragments, some moved first, many
// through earlier caps (wedges, re-cuts, blade cuts across a plane cut's cap), on the CT skull and the
// phantom. After every step each fragment is closed, manifold and oriented and the total volume is the
// input's; a refused cut changes nothing; undoing the steps one by one gives back each earlier scene,
// compared against deep copies of its meshes, down to the input bit for bit.
#include <gtest/gtest.h>

#include <tuple>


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

// A deep copy of what a scene shows: each fragment's name, pose and mesh by value, so that a cut that
// changed a mesh shared with an earlier state would be seen (the scene itself compares by identity).
struct Frozen {
  std::vector<std::tuple<std::string, Pose, TriMesh>> fragments;
  explicit Frozen(const SceneSnapshot& s) {
    for (const FragmentState& f : s.fragments) fragments.emplace_back(f.name, f.pose, f.geometry->mesh());
  }
  bool operator==(const Frozen&) const = default;
};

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
      // Each vector's components, and the parts of a move, are drawn in the order these sequences were
      // first measured in (test::Random::vector: z first).
      test::Random random(seed);
      const auto u = [&random] { return random.canonical(); };
      const auto g = [](test::Random& r) { return r.normal(); };
      Scene scene;
      scene.add({"bone", input.name, geometry, Pose{}, {}}, "load");
      std::vector<Frozen> states{Frozen(scene.current())};  // after the load and after each change
      size_t changes = 0;  // of this sequence: each may add rounding to the total volume
      std::vector<cut::Plane> planes;
      for (int step = 0; step < 10; ++step) {
        const auto& fragments = scene.current().fragments;
        const FragmentState f = fragments[size_t(u() * double(fragments.size())) % fragments.size()];
        if (u() < 0.2) {  // move it first: later cuts go through a posed fragment
          const double angle = random.normal() * 20.0;
          const double ax = random.normal(), ay = random.normal(), az = random.normal() + 1e-3;
          const double tx = random.normal() * 5.0, ty = random.normal() * 5.0, tz = random.normal() * 5.0;
          const Pose moved = Pose::translationBy({tx, ty, tz}) *
                             Pose::rotationAbout(f.geometry->bounds().center(), {ax, ay, az}, angle) * f.pose;
          scene.setPose(f.id, moved, "move");
          states.emplace_back(scene.current());
          ++moves;
          continue;
        }
        SceneSnapshot one;
        one.fragments.push_back(scene.fragment(f.id));
        const Aabb box = one.worldBounds();
        if (u() < bladeShare) {
          // A solid blade cut: a circle traced on the surface, through the bone wall along the inward
          // normal; near an earlier plane half of the time, so it crosses that cut's cap.
          Vec3 around = box.lo + box.size() * random.vector([](test::Random& r) { return r.canonical(); });
          if (!planes.empty() && u() < 0.5) around = planes[size_t(u() * double(planes.size())) % planes.size()].point;
          Vec3 inward;
          const std::vector<Vec3> circle =
              cut::circleOnSurface(scene.fragment(f.id), around, 6.0 + 6.0 * u(), 96, &inward);
          cut::ContourCutParams params;
          params.tau = 0.5;
          params.solid = true;
          params.direction = inward;
          const auto before = scene.snapshot();
          try {
            cut::cutFragmentByContour(scene, f.id, circle, params);
            states.emplace_back(scene.current());
            ++blades, ++changes;
          } catch (const cut::CutError&) {
            ++bladeRefused;
            EXPECT_EQ(scene.snapshot(), before);
          }
        } else {
          cut::Plane plane;
          if (!planes.empty() && u() < 0.3) {
            // Near an earlier plane, tilted: the new cut crosses that cut's cap (a wedge, a re-cut).
            plane = planes[size_t(u() * double(planes.size())) % planes.size()];
            plane.point += random.vector(g) * 2.0;
            plane.normal = glm::normalize(plane.normal) + random.vector(g) * 0.3;
          } else {
            plane.point =
                box.lo + box.size() * random.vector([](test::Random& r) { return 0.2 + 0.6 * r.canonical(); });
            plane.normal = random.vector(g);
          }
          const auto before = scene.snapshot();
          try {
            cut::cutFragmentByPlane(scene, f.id, plane, {0.05});
            states.emplace_back(scene.current());
            planes.push_back(plane);
            ++cuts, ++changes;
          } catch (const cut::CutError& e) {
            // A plane through the fragment's box may miss the bone itself: that refusal is right. Any
            // other must be rare (the cap would cross the surface next to it, tangent planes).
            if (std::string(e.what()).find("miss") == std::string::npos) {
              ++refused;
              std::printf("refused: %s\n", e.what());
            }
            EXPECT_EQ(scene.snapshot(), before);  // refused: the very same scene
          }
        }
        double total = 0.0;
        for (const FragmentState& h : scene.current().fragments) {
          expectSolid(h);
          total += h.geometry->volume();
        }
        // why: each cut's parts add up to its input to 1e-9 of it (the planar and contour promises).
        ASSERT_NEAR(total, v0, 1e-9 * v0 * double(changes + 1));
      }
      // Undo one step at a time: each scene on the way is the one that stood there, mesh for mesh.
      ASSERT_EQ(scene.undoLabels().size(), states.size());  // why: the load and every change are one step each
      for (size_t i = states.size() - 1; i > 0; --i) {
        ASSERT_TRUE(Frozen(scene.current()) == states[i]) << "after undoing to step " << i;
        scene.undo();
      }
      ASSERT_TRUE(Frozen(scene.current()) == states[0]);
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
TEST(CutSequence, PlaneAndBladeCutsMixedNeverLeaveAnOpenPartAndUndoRestoresTheInput) {
  std::vector<Counts> counts;
  runSequences(0.3, counts);
  for (const Counts& c : counts) {
    EXPECT_GT(c.cuts, 400u);
    EXPECT_GT(c.blades, 50u);
    // why: a solid cut whose loop lies on clean bone is to be made; today the gap strip or the walk is
    // refused on most of these small circles (a thin wall, a fold near an earlier cap). The bound holds
    // that share from growing until the blade's exact path takes it to zero.
    EXPECT_LE(c.bladeRefused, 3 * (c.blades + c.bladeRefused) / 4);
  }
}

}  // namespace
