#include "haptic/null_device.h"

#include <gtest/gtest.h>

namespace {

using namespace haptic;

TEST(NullDevice, StaysAtTheOriginAndRendersNothing) {
  NullDevice d;
  EXPECT_EQ(d.open(), DeviceStatus::Ok);
  DeviceState s;
  s.buttons = 3;
  EXPECT_EQ(d.read(s), DeviceStatus::Ok);
  EXPECT_EQ(s.buttons, 0u);
  EXPECT_TRUE(s.pose.isIdentity());
  EXPECT_EQ(d.info().maxForce, 0.0);
  EXPECT_EQ(d.write({1.0, 0.0, 0.0}, Vec3(0.0)), DeviceStatus::Ok);
}

}  // namespace
