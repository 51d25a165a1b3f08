#include "haptic/servo_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <limits>
#include <random>

#include "engine/default_data.h"
#include "engine/isosurface.h"
#include "haptic/scripted_device.h"
#include "test_shapes.h"

namespace {

using namespace haptic;

const std::shared_ptr<const engine::FragmentGeometry>& skullGeometry() {
  static const auto g = engine::FragmentGeometry::make(
      engine::extractIsosurface(engine::loadVolumeInput("skull-ct"), {engine::kDefaultSkullIso, 2}));
  return g;
}

const std::shared_ptr<const engine::FragmentGeometry>& ballGeometry() {
  static const auto g = engine::FragmentGeometry::make(test::icosphere(3, 6.0));
  return g;
}

Vec3 vaultTop() {
  const auto& g = *skullGeometry();
  const Vec3 from{g.bounds().center().x, g.bounds().center().y, g.bounds().hi.z + 10.0};
  return from + Vec3(0.0, 0.0, -g.tree().rayCast(from, {0.0, 0.0, -1.0})->t);
}

// The skull (id 1) and, 40 mm above its vault, a 6 mm ball (id 2), published and modelled.
struct World {
  engine::SnapshotChannel channel;
  ModelCache models;
  uint64_t version = 0;
  World(Pose ballPose = Pose::translationBy(vaultTop() + Vec3(0.0, 0.0, 40.0))) { publish(ballPose); }
  void publish(const Pose& ballPose) {
    auto s = std::make_shared<engine::SceneSnapshot>();
    s->version = ++version;
    s->fragments.push_back({1, "skull", "", skullGeometry(), Pose{}});
    s->fragments.push_back({2, "ball", "", ballGeometry(), ballPose});
    models.update(*s);
    channel.publish(std::move(s));
  }
};

ScriptedSample at(double t, const Vec3& p, uint32_t buttons = 0, glm::dquat r = glm::dquat(1.0, 0.0, 0.0, 0.0)) {
  return {t, Pose{r, p}, buttons};
}

// Ticks until the script ends; returns the outputs.
std::vector<ServoOutput> run(ServoController& servo, ScriptedDevice& device, World* world = nullptr) {
  std::vector<ServoOutput> out;
  while (!device.finished()) {
    servo.tick(0.001, false);
    out.push_back(servo.output());
    // The app applies the requested pose about every 16 ms, like a 60 Hz frame.
    if (world && out.back().grabbing && out.size() % 16 == 0) world->publish(out.back().requestedPose);
  }
  return out;
}

TEST(ServoController, TouchingTheSkullPushesBackAndStaysWithinTheLimits) {
  World world;
  const Vec3 top = vaultTop();
  ScriptedDevice device(
      {at(0.0, top + Vec3(0.0, 0.0, 10.0)), at(0.5, top - Vec3(0.0, 0.0, 2.0)), at(0.7, top - Vec3(0.0, 0.0, 2.0))});
  ServoController servo(device, world.channel, world.models);
  const auto out = run(servo, device);
  const ServoOutput& last = out.back();
  EXPECT_EQ(last.status, ServoStatus::Ok);
  EXPECT_TRUE(last.inContact);
  EXPECT_EQ(last.contactFragment, 1u);
  EXPECT_GT(last.renderedForce.z, 1.0);  // about 0.8 N/mm x 2 mm, pushing up
  EXPECT_NEAR(glm::length(device.log().back().force), glm::length(last.renderedForce), 1e-12);
  for (const WrittenOutput& w : device.log()) EXPECT_LE(glm::length(w.force), 3.3 + 1e-12);
  // Free at first: no force before the device reaches the bone.
  EXPECT_EQ(glm::length(out[50].force), 0.0);
}

TEST(ServoController, GrabKeepsTheContactPointAndTheFragmentMeetsTheSkull) {
  World world;
  const Vec3 top = vaultTop();
  const Vec3 ballTop = top + Vec3(0.0, 0.0, 46.0);
  const glm::dquat tilt = glm::angleAxis(glm::radians(10.0), Vec3(1.0, 0.0, 0.0));
  // Touch the ball's top 1 mm deep, press the button, carry it down onto the vault (its lowest point
  // ends 3 mm into the bone) while turning the hand a little, hold, let go.
  ScriptedDevice device({at(0.0, ballTop + Vec3(0.0, 0.0, 5.0)), at(0.2, ballTop - Vec3(0.0, 0.0, 1.0)),
                         at(0.25, ballTop - Vec3(0.0, 0.0, 1.0), 1), at(1.25, ballTop - Vec3(0.0, 0.0, 38.0), 1, tilt),
                         at(1.5, ballTop - Vec3(0.0, 0.0, 38.0), 1, tilt),
                         at(1.6, ballTop - Vec3(0.0, 0.0, 38.0), 0, tilt)});
  ServoController servo(device, world.channel, world.models);
  const auto out = run(servo, device, &world);
  bool grabbed = false;
  Pose relation;  // inverse(device pose) * requested pose: constant while held
  double deepest = 0.0;
  for (const ServoOutput& o : out) {
    if (!o.grabbing) continue;
    EXPECT_EQ(o.grabbedFragment, 2u);
    const Pose r = o.devicePose.inverse() * o.requestedPose;
    if (!grabbed) relation = r, grabbed = true;
    EXPECT_LT(glm::length(r.translation - relation.translation), 1e-9);
    EXPECT_LT(glm::length(r.rotation - relation.rotation), 1e-9);
    if (o.penetratingPoints > 0) {
      EXPECT_GT(o.force.z, 0.0);  // the skull pushes the ball (and the hand) back up
      EXPECT_TRUE(isFinite(o.torque));
      deepest = std::max(deepest, o.maxDepth);
    }
  }
  ASSERT_TRUE(grabbed);
  EXPECT_GT(deepest, 2.0);
  EXPECT_FALSE(out.back().grabbing);  // released
  // At the deepest hold the user feels the collision, clamped to the device.
  const ServoOutput& held = out[out.size() - 150];
  EXPECT_TRUE(held.grabbing);
  EXPECT_GT(held.penetratingPoints, 0u);
  EXPECT_GT(held.renderedForce.z, 0.0);
  EXPECT_LE(glm::length(held.renderedForce), 3.3 + 1e-12);
}

TEST(ServoController, RandomTrajectoriesNeverExceedTheLimitsNorSendNaN) {
  const Vec3 centre = skullGeometry()->bounds().center();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (unsigned seed : {1u, 2u, 3u}) {
    World world(Pose::translationBy(vaultTop() + Vec3(0.0, 0.0, 3.0)));  // the ball resting in the vault
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<ScriptedSample> script;
    Vec3 p = vaultTop() + Vec3(0.0, 0.0, 5.0);
    uint32_t buttons = 0;
    for (int i = 0; i < 400; ++i) {
      p += Vec3(n(rng), n(rng), n(rng)) * 3.0;
      if (u(rng) < 0.05) p = centre + Vec3(n(rng), n(rng), n(rng)) * 60.0;  // a jump
      if (u(rng) < 0.1) buttons ^= 1u;
      Vec3 q = p;
      if (u(rng) < 0.02) q.x = nan;  // a glitch in the device's answer
      const glm::dquat r = glm::angleAxis(n(rng), glm::normalize(Vec3(n(rng), n(rng), n(rng)) + Vec3(1e-9)));
      script.push_back({0.01 * i, Pose{r, q}, buttons});
    }
    DeviceInfo info = ScriptedDevice::touchLikeInfo();
    if (seed == 2) info.maxTorque = 50.0;  // a 6-DOF output arm
    ScriptedDevice device(script, info);
    ServoController servo(device, world.channel, world.models);
    int tick = 0;
    while (!device.finished()) {
      if (++tick % 300 == 0) servo.setMode(tick % 600 == 0 ? ToolMode::Touch : ToolMode::Blade);
      servo.tick(0.001, false);
    }
    for (const WrittenOutput& w : device.log()) {
      ASSERT_TRUE(isFinite(w.force) && isFinite(w.torque)) << "seed " << seed << " at " << w.time;
      ASSERT_LE(glm::length(w.force), info.maxForce + 1e-12) << "seed " << seed << " at " << w.time;
      ASSERT_LE(glm::length(w.torque), info.maxTorque + 1e-12) << "seed " << seed << " at " << w.time;
    }
    EXPECT_GT(device.log().size(), 3000u);
  }
}

TEST(ServoController, ALostDeviceRampsTheForceToZero) {
  World world;
  const Vec3 top = vaultTop();
  ScriptedDevice device(
      {at(0.0, top + Vec3(0.0, 0.0, 5.0)), at(0.3, top - Vec3(0.0, 0.0, 2.5)), at(1.0, top - Vec3(0.0, 0.0, 2.5))});
  device.failFrom(0.6);
  ServoController servo(device, world.channel, world.models);
  run(servo, device);
  EXPECT_EQ(servo.output().status, ServoStatus::NoDevice);
  EXPECT_EQ(servo.output().device, DeviceStatus::Lost);
  double before = 0.0, previous = 0.0;
  bool zero = false;
  double zeroAt = 0.0;
  for (const WrittenOutput& w : device.log()) {
    const double f = glm::length(w.force);
    if (w.time < 0.6) {
      before = previous = f;
      continue;
    }
    EXPECT_LE(f, previous + 1e-12) << w.time;                 // never rises once lost
    EXPECT_LE(previous - f, before / 50.0 + 1e-9) << w.time;  // no step: a ramp over 50 ms
    previous = f;
    if (f == 0.0 && !zero) zero = true, zeroAt = w.time;
  }
  EXPECT_GT(before, 1.5);
  ASSERT_TRUE(zero);
  EXPECT_LE(zeroAt - 0.6, 0.052);
}

TEST(ServoController, AnOverrunRampsDownAndADeviceWithoutForceStillGetsTheComputedForce) {
  World world;
  const Vec3 top = vaultTop();
  DeviceInfo mouse = ScriptedDevice::touchLikeInfo();
  mouse.maxForce = 0.0, mouse.maxStiffness = 0.0;
  ScriptedDevice device(
      {at(0.0, top + Vec3(0.0, 0.0, 2.0)), at(0.2, top - Vec3(0.0, 0.0, 2.0)), at(0.4, top - Vec3(0.0, 0.0, 2.0))},
      mouse);
  ServoController servo(device, world.channel, world.models);
  run(servo, device);
  EXPECT_GT(servo.output().force.z, 1.0);                     // computed, for the app to show
  EXPECT_EQ(glm::length(servo.output().renderedForce), 0.0);  // nothing rendered
  for (const WrittenOutput& w : device.log()) EXPECT_EQ(glm::length(w.force), 0.0);

  World world2;
  ScriptedDevice touch(
      {at(0.0, top + Vec3(0.0, 0.0, 2.0)), at(0.2, top - Vec3(0.0, 0.0, 2.0)), at(2.0, top - Vec3(0.0, 0.0, 2.0))});
  ServoController servo2(touch, world2.channel, world2.models);
  for (int i = 0; i < 400; ++i) servo2.tick(0.001, false);
  const double steady = glm::length(servo2.output().renderedForce);
  EXPECT_GT(steady, 1.0);
  for (int i = 0; i < 60; ++i) EXPECT_EQ(servo2.tick(0.001, true), ServoStatus::Overrun);
  EXPECT_EQ(glm::length(servo2.output().renderedForce), 0.0);
}

TEST(ServoController, BladeModeCutsWithViscosityAndHandsOutThePath) {
  World world;
  const Vec3 top = vaultTop();
  ScriptedDevice device({at(0.0, top + Vec3(-10.0, 0.0, 5.0)), at(0.1, top + Vec3(-10.0, 0.0, -0.7)),
                         at(1.1, top + Vec3(10.0, 0.0, -0.7))});
  ServoController servo(device, world.channel, world.models);
  servo.setMode(ToolMode::Blade);
  bool inside = false;
  while (!device.finished()) {
    servo.tick(0.001, false);
    const ServoOutput o = servo.output();
    EXPECT_EQ(o.mode, ToolMode::Blade);
    if (o.bladeInside && device.time() > 0.2) {
      inside = true;
      EXPECT_LT(o.force.x, 0.0);  // against the motion along +x
    }
  }
  EXPECT_TRUE(inside);
  const std::vector<Vec3> path = servo.takeBladePath();
  EXPECT_GT(path.size(), 20u);
  for (const Vec3& p : path) EXPECT_LT(skullGeometry()->tree().closestPoint(p)->distance, 1e-4);
  EXPECT_TRUE(servo.takeBladePath().empty());  // handed out once
}

}  // namespace
