#include "haptic/force_limiter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <random>

namespace {

using namespace haptic;

DeviceInfo touch() {
  DeviceInfo info;
  info.maxForce = 3.3;
  info.maxTorque = 0.0;
  info.maxStiffness = 1.0;
  info.maxDamping = 0.005;
  return info;
}

// Runs the limiter long enough for the start-up ramp (rampTime) to finish.
void settle(ForceLimiter& limiter) {
  for (int i = 0; i < 200; ++i) limiter.apply(Vec3(0.0), Vec3(0.0), 0.001, false);
}

TEST(ForceLimiter, ClampsForceAndTorqueToTheDeviceLimits) {
  ForceLimiter limiter(touch());
  settle(limiter);
  const auto out = limiter.apply({10.0, 0.0, 0.0}, {0.0, 5.0, 0.0}, 0.001, false);
  EXPECT_TRUE(out.clamped);
  EXPECT_NEAR(glm::length(out.force), 3.3, 1e-12);  // scaled down along its own direction
  EXPECT_GT(out.force.x, 0.0);
  EXPECT_EQ(glm::length(out.torque), 0.0);  // a 3-DOF device renders no torque
  const auto small = limiter.apply({1.0, 1.0, 0.0}, Vec3(0.0), 0.001, false);
  EXPECT_FALSE(small.clamped);
  EXPECT_DOUBLE_EQ(small.force.y, 1.0);
  EXPECT_DOUBLE_EQ(limiter.stiffness(5.0), 1.0);
  EXPECT_DOUBLE_EQ(limiter.stiffness(0.3), 0.3);
  EXPECT_DOUBLE_EQ(limiter.damping(std::numeric_limits<double>::quiet_NaN()), 0.0);
}

TEST(ForceLimiter, StartsAtZeroAndRampsUp) {
  ForceLimiter limiter(touch(), {0.05, 0.1});
  // The first output is not the full force: the loop starts gently.
  const auto first = limiter.apply({2.0, 0.0, 0.0}, Vec3(0.0), 0.001, false);
  EXPECT_LT(glm::length(first.force), 0.1);
  double previous = 0.0;
  for (int i = 0; i < 49; ++i) {
    const double f = glm::length(limiter.apply({2.0, 0.0, 0.0}, Vec3(0.0), 0.001, false).force);
    EXPECT_GE(f, previous - 1e-12);
    previous = f;
  }
  EXPECT_NEAR(previous, 2.0, 1e-9);  // 50 ms = rampTime later
}

TEST(ForceLimiter, FaultRampsToZeroThenHoldsThenRecovers) {
  ForceLimiter limiter(touch(), {0.05, 0.1});
  settle(limiter);
  const Vec3 f{0.0, 0.0, 3.0};
  EXPECT_NEAR(limiter.apply(f, Vec3(0.0), 0.001, false).force.z, 3.0, 1e-12);
  double previous = 3.0;
  int steps = 0;
  for (; steps < 100; ++steps) {
    const double z = limiter.apply(f, Vec3(0.0), 0.001, true).force.z;
    EXPECT_LE(z, previous + 1e-12);  // never rises during a fault
    EXPECT_GE(previous - z, 0.0);
    EXPECT_LE(previous - z, 3.0 / 50.0 + 1e-9);  // no jump: at most one ramp step per period
    previous = z;
    if (z == 0.0) break;
  }
  EXPECT_EQ(previous, 0.0);
  EXPECT_LE(steps, 51);
  // Fault gone: zero for holdTime, then back up.
  for (int i = 0; i < 99; ++i) EXPECT_EQ(limiter.apply(f, Vec3(0.0), 0.001, false).force.z, 0.0) << i;
  double z = 0.0;
  for (int i = 0; i < 60; ++i) z = limiter.apply(f, Vec3(0.0), 0.001, false).force.z;
  EXPECT_NEAR(z, 3.0, 1e-9);
}

// Each sample starts from a limiter that runs at full gain and has rendered one finite force, so that a
// fault in the sample shows in its own output (a fault held across samples would keep every later output
// at zero, and the checks would see zeros only).
TEST(ForceLimiter, NoNaNOrInfinityEverGetsThrough) {
  ForceLimiter settled(touch());
  settle(settled);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-100.0, 100.0);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  size_t atLimit = 0, nonFiniteHeld = 0;
  for (int i = 0; i < 20000; ++i) {
    ForceLimiter limiter = settled;
    const Vec3 before{u(rng), u(rng), u(rng)};
    limiter.apply(before, Vec3(0.0), 0.001, false);
    Vec3 f{u(rng), u(rng), u(rng)}, t{u(rng), u(rng), u(rng)};
    const int pick = i % 7;
    if (pick == 1) f.x = nan;
    if (pick == 2) t.z = inf;
    if (pick == 3) f = Vec3(-inf);
    const double dt = pick == 4 ? nan : (pick == 5 ? -1.0 : 0.001);
    const auto out = limiter.apply(f, t, dt, pick == 6);
    ASSERT_TRUE(isFinite(out.force)) << i;
    ASSERT_TRUE(isFinite(out.torque)) << i;
    const double length = glm::length(out.force);
    ASSERT_LE(length, 3.3 + 1e-12) << i;
    ASSERT_EQ(glm::length(out.torque), 0.0) << i;
    if (pick >= 1 && pick <= 3) {
      // why: a non-finite input is a fault: the last finite force, clamped, goes on one ramp step lower.
      EXPECT_TRUE(out.nonFinite) << i;
      EXPECT_NEAR(length, std::min(glm::length(before), 3.3) * (1.0 - 1.0 / 50.0), 1e-9) << i;
      nonFiniteHeld += length > 0.0;
    } else if (pick == 6) {
      // why: a fault ramps the new force, clamped, one step (dt / rampTime = 1/50) down.
      EXPECT_NEAR(length, std::min(glm::length(f), 3.3) * (1.0 - 1.0 / 50.0), 1e-9) << i;
    } else {
      // why: no fault (a bad dt counts as none), so the force goes out clamped to 3.3 N along itself.
      EXPECT_FALSE(out.nonFinite) << i;
      EXPECT_NEAR(length, std::min(glm::length(f), 3.3), 1e-9) << i;
      if (glm::length(f) > 3.3) {
        EXPECT_TRUE(out.clamped) << i;
        EXPECT_GT(glm::dot(out.force, f), 0.0) << i;
        atLimit += std::abs(length - 3.3) < 1e-9;
      }
    }
  }
  // why: the inputs reach 173 N, nearly all above 3.3 N, so most clean samples are clamped at the limit.
  EXPECT_GT(atLimit, 20000u * 3 / 7 * 9 / 10);
  EXPECT_GT(nonFiniteHeld, 20000u * 3 / 7 * 9 / 10);
  EXPECT_EQ(clampLength(Vec3(nan), 1.0), Vec3(0.0));
}

}  // namespace
