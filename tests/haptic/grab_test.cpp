#include "haptic/grab.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <random>

namespace {

using namespace haptic;

Pose randomPose(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> angle(-180.0, 180.0);
  const Vec3 axis = glm::normalize(Vec3(n(rng), n(rng), n(rng)) + Vec3(1e-9));
  return Pose{glm::angleAxis(glm::radians(angle(rng)), axis), Vec3(n(rng), n(rng), n(rng)) * 50.0};
}

TEST(Grab, TheContactPointStaysFixedOnTheFragmentAndInTheDevicesFrame) {
  std::mt19937 rng(9);
  for (int trial = 0; trial < 100; ++trial) {
    const Pose fragment0 = randomPose(rng), device0 = randomPose(rng);
    const Vec3 contact = device0.translation + Vec3(0.3, -0.2, 0.1);  // touched near the device point
    Grab grab;
    grab.begin(5, fragment0, device0, contact);
    ASSERT_TRUE(grab.active());
    EXPECT_EQ(grab.fragment(), 5u);
    // Before the device moves, the fragment does not move.
    const Pose still = grab.requestedPose(device0);
    EXPECT_LT(glm::length(still.apply(grab.contactLocal()) - contact), 1e-9);
    const Vec3 inDevice0 = device0.inverse().apply(contact);
    for (int step = 0; step < 10; ++step) {
      const Pose device = randomPose(rng);
      const Pose requested = grab.requestedPose(device);
      // The contact point, fixed on the fragment, is where it was relative to the device.
      const Vec3 contactNow = requested.apply(grab.contactLocal());
      EXPECT_LT(glm::length(device.inverse().apply(contactNow) - inDevice0), 1e-9);
      // The fragment moves rigidly: distances between its points are kept.
      const Vec3 a{1.0, 2.0, 3.0}, b{-4.0, 0.5, 2.0};
      EXPECT_NEAR(glm::length(requested.apply(a) - requested.apply(b)), glm::length(a - b), 1e-9);
    }
    // A pure translation of the device translates the fragment by the same vector.
    const Pose moved{device0.rotation, device0.translation + Vec3(3.0, -1.0, 2.0)};
    const Pose requested = grab.requestedPose(moved);
    EXPECT_LT(glm::length(requested.translation - (fragment0.translation + Vec3(3.0, -1.0, 2.0))), 1e-9);
    EXPECT_LT(glm::length(requested.rotation - fragment0.rotation), 1e-12);
    grab.end();
    EXPECT_FALSE(grab.active());
  }
}

}  // namespace
