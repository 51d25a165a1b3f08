#include "haptic/mouse_device.h"

#include <gtest/gtest.h>

namespace {

using namespace haptic;

TEST(MouseProxyDevice, TheAppSetsPoseAndButtonsTheServoReadsThem) {
  MouseProxyDevice d;
  d.setPose(Pose::translationBy({1.0, 2.0, 3.0}));
  d.setButtons(1);
  DeviceState s;
  EXPECT_EQ(d.read(s), DeviceStatus::Ok);
  EXPECT_EQ(s.pose.translation, Vec3(1.0, 2.0, 3.0));
  EXPECT_EQ(s.buttons, 1u);
  d.write({0.5, 0.0, 0.0}, Vec3(0.0));
  EXPECT_EQ(d.lastForce(), Vec3(0.5, 0.0, 0.0));
  EXPECT_EQ(d.info().maxForce, 0.0);
}

}  // namespace
