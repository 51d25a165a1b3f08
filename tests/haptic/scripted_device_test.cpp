#include "haptic/scripted_device.h"

#include <gtest/gtest.h>

#include <glm/gtc/quaternion.hpp>

namespace {

using namespace haptic;

TEST(ScriptedDevice, InterpolatesTheScriptOneTickPerRead) {
  const glm::dquat turned = glm::angleAxis(glm::radians(90.0), Vec3(0.0, 0.0, 1.0));
  ScriptedDevice device({{0.0, Pose{}, 0}, {0.010, Pose{turned, Vec3(10.0, 0.0, 0.0)}, 1}, {0.020, Pose{}, 0}});
  ASSERT_EQ(device.open(), DeviceStatus::Ok);
  DeviceState s;
  std::vector<DeviceState> seen;
  for (int i = 0; i < 25; ++i) {
    ASSERT_EQ(device.read(s), DeviceStatus::Ok);
    seen.push_back(s);
  }
  // Tick 5 is t = 5 ms, half way to the second sample: x = 5 mm and a 45 degree turn.
  EXPECT_NEAR(seen[5].pose.translation.x, 5.0, 1e-9);
  EXPECT_NEAR(glm::degrees(glm::angle(seen[5].pose.rotation)), 45.0, 1e-6);
  EXPECT_EQ(seen[5].buttons, 0u);
  EXPECT_EQ(seen[10].buttons, 1u);  // the button goes down with the second sample
  EXPECT_NEAR(seen[10].pose.translation.x, 10.0, 1e-9);
  EXPECT_NEAR(seen[24].pose.translation.x, 0.0, 1e-12);  // the last sample holds
  EXPECT_TRUE(device.finished());
  // Deterministic: a second device reads exactly the same.
  ScriptedDevice again({{0.0, Pose{}, 0}, {0.010, Pose{turned, Vec3(10.0, 0.0, 0.0)}, 1}, {0.020, Pose{}, 0}});
  for (int i = 0; i < 25; ++i) {
    again.read(s);
    EXPECT_EQ(s.pose, seen[size_t(i)].pose);
  }
}

TEST(ScriptedDevice, FailsFromTheGivenTimeAndLogsWrites) {
  ScriptedDevice device({{0.0, Pose::translationBy({1.0, 2.0, 3.0}), 0}, {1.0, Pose{}, 0}});
  device.failFrom(0.003);
  DeviceState s;
  EXPECT_EQ(device.read(s), DeviceStatus::Ok);
  device.write({0.5, 0.0, 0.0}, Vec3(0.0));
  EXPECT_EQ(device.read(s), DeviceStatus::Ok);
  EXPECT_EQ(device.read(s), DeviceStatus::Ok);
  const Pose before = s.pose;
  EXPECT_EQ(device.read(s), DeviceStatus::Lost);  // t = 3 ms
  EXPECT_EQ(s.pose, before);                      // a failed read leaves the state alone
  ASSERT_EQ(device.log().size(), 1u);
  EXPECT_DOUBLE_EQ(device.log()[0].force.x, 0.5);
  EXPECT_DOUBLE_EQ(device.log()[0].time, 0.0);
}

TEST(ScriptedDevice, RejectsABadScript) {
  EXPECT_THROW(ScriptedDevice({}), std::invalid_argument);
  EXPECT_THROW(ScriptedDevice({{0.0, Pose{}, 0}, {0.0, Pose{}, 0}}), std::invalid_argument);
}

}  // namespace
