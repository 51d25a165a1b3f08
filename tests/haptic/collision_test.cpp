#include "haptic/collision.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>

#include "engine/default_data.h"
#include "engine/isosurface.h"
#include "test_shapes.h"

namespace {

using namespace haptic;

const engine::TriMesh& ctSkull() {
  static const engine::TriMesh mesh =
      engine::extractIsosurface(engine::loadVolumeInput("skull-ct"), {engine::kDefaultSkullIso, 2});
  return mesh;
}

struct Scene {
  std::shared_ptr<const CollisionModel> skull, ball;
  Vec3 top{0.0}, normal{0.0};  // a point on the vault and the outward normal there
};

const Scene& scene() {
  static const Scene s = [] {
    Scene out;
    out.skull = CollisionModel::build(engine::FragmentGeometry::make(ctSkull()));
    out.ball = CollisionModel::build(engine::FragmentGeometry::make(test::icosphere(3, 6.0)));
    const engine::Aabb box = out.skull->geometry().bounds();
    const Vec3 from{box.center().x, box.center().y, box.hi.z + 20.0};
    const auto hit = out.skull->geometry().tree().rayCast(from, {0.0, 0.0, -1.0});
    out.top = from + Vec3(0.0, 0.0, -hit->t);
    uint32_t warm = kNoTriangle;
    CollisionModel::SignedClosest c;
    out.skull->closest(out.top + Vec3(0.0, 0.0, 0.01), warm, 1e300, false, c);
    out.normal = c.normal;
    return out;
  }();
  return s;
}

// The ball pressed `depth` mm into the vault along the inward normal.
CollisionResult press(CollisionSolver& solver, double depth, const Vec3& about, size_t count = 2000) {
  const Scene& s = scene();
  const Pose ballPose = Pose::translationBy(s.top + s.normal * (6.0 - depth));
  const PosedModel skull{s.skull.get(), &s.skull->geometry(), Pose{}, 1};
  return solver.step(*s.ball, ballPose, &skull, 1, about, count);
}

TEST(Collision, AFragmentPushedIntoTheSkullMeetsAForceAgainstThePenetrationThatGrowsWithDepth) {
  const Scene& s = scene();
  ASSERT_GT(s.normal.z, 0.5);  // the vault faces up
  CollisionSolver solver;
  const CollisionResult apart = press(solver, -1.0, s.top);
  EXPECT_EQ(apart.penetrating, 0u);
  EXPECT_EQ(glm::length(apart.force), 0.0);
  double previous = 0.0;
  for (double depth : {0.25, 0.5, 1.0, 2.0, 3.0}) {
    const CollisionResult r = press(solver, depth, s.top);
    const double along = glm::dot(r.force, s.normal);
    std::printf("depth %.2f mm: %u of %u points penetrate, force %.4f N along the normal, |F| %.4f N, max depth %.2f\n",
                depth, r.penetrating, r.tested, along, glm::length(r.force), r.maxDepth);
    EXPECT_GT(r.penetrating, 0u);
    EXPECT_GT(along, 0.0);                         // pushes the fragment back out
    EXPECT_GT(along, 0.8 * glm::length(r.force));  // mostly along the normal
    EXPECT_GT(along, previous * 1.2) << "grows with depth";
    EXPECT_NEAR(r.maxDepth, depth, 0.5);
    // The reported contact points are penetrating points: as many as penetrate (up to the cap),
    // each pushed out along the normal, none deeper than the deepest.
    EXPECT_EQ(r.nContacts, std::min<uint32_t>(r.penetrating, uint32_t(haptic::kMaxReportedContacts)));
    for (uint32_t i = 0; i < r.nContacts; ++i) {
      EXPECT_GT(glm::dot(r.contacts[i].force, s.normal), 0.0);
      EXPECT_LE(r.contacts[i].depth, r.maxDepth + 1e-12);
    }
    previous = along;
  }
}

TEST(Collision, TorqueIsAboutTheGivenPointAndTheForceDoesNotDependOnThePointCount) {
  const Scene& s = scene();
  CollisionSolver solver;
  const Vec3 centre = s.top + s.normal * 4.0;
  const CollisionResult atCentre = press(solver, 2.0, centre);
  // The springs push along the outward normal through the ball's lower cap: little torque about its axis.
  EXPECT_LT(glm::length(atCentre.torque), 0.2 * 6.0 * glm::length(atCentre.force));
  // About a point 30 mm to the side, the torque is about (centre - about) x F.
  const Vec3 side = glm::normalize(glm::cross(s.normal, Vec3(1.0, 0.0, 0.0)));
  const Vec3 about = centre + 30.0 * side;
  const CollisionResult offset = press(solver, 2.0, about);
  const Vec3 expected = atCentre.torque + glm::cross(centre - about, atCentre.force);
  EXPECT_LT(glm::length(offset.torque - expected), 1e-4 * glm::length(expected));
  EXPECT_GT(glm::length(offset.torque), 20.0 * glm::length(offset.force));
  // Each point stands for its share of the surface: 500 points give about the force of 2000.
  const CollisionResult few = press(solver, 2.0, centre, 500);
  EXPECT_NEAR(glm::length(few.force), glm::length(atCentre.force), 0.2 * glm::length(atCentre.force));
  EXPECT_EQ(few.tested, 500u);
}

TEST(Collision, ThePointCountAdaptsToTheTimeBudget) {
  CollisionParams tight;
  tight.budgetUs = 0.5;  // no step can be this fast: the count falls to the minimum
  CollisionSolver a(tight);
  for (int i = 0; i < 60; ++i) press(a, 1.0, scene().top, 0);
  EXPECT_EQ(a.adaptiveCount(), tight.minPoints);
  CollisionParams loose;
  loose.budgetUs = 1e7;  // any step is fast enough: the count grows to all samples
  CollisionSolver b(loose);
  for (int i = 0; i < 200; ++i) press(b, 1.0, scene().top, 0);
  EXPECT_EQ(b.adaptiveCount(), std::min(loose.maxPoints, scene().ball->samples().size()));
}

}  // namespace
