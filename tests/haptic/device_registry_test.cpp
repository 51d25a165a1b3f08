#include "haptic/device_registry.h"

#include <gtest/gtest.h>

namespace {

using namespace haptic;

TEST(DeviceRegistry, EveryNameGivesADeviceAndAReason) {
  for (const std::string& name : deviceNames()) {
    OpenedDevice d = openDevice(name);
    ASSERT_NE(d.device, nullptr) << name;
    EXPECT_FALSE(d.message.empty()) << name;
    DeviceState s;
    (void)d.device->read(s);
  }
  EXPECT_EQ(openDevice("mouse").device->info().name, "mouse");
  const OpenedDevice touch = openDevice("touch");
  EXPECT_EQ(touch.status, DeviceStatus::NotFound);
  EXPECT_EQ(touch.device->info().name, "null");  // the app runs anyway
  EXPECT_NE(touch.message.find("OpenHaptics"), std::string::npos);
  const OpenedDevice unknown = openDevice("glove");
  EXPECT_EQ(unknown.status, DeviceStatus::NotFound);
  EXPECT_NE(unknown.message.find("unknown device"), std::string::npos);
}

// plugin:PATH is a name the registry knows whatever the path; a path with nothing there gives the null
// device and says which file could not be loaded.
TEST(DeviceRegistry, APluginThatIsNotThereGivesTheNullDeviceAndItsPath) {
  EXPECT_TRUE(isDeviceName("mouse"));
  EXPECT_TRUE(isDeviceName("plugin:/opt/lab/arm.so"));
  EXPECT_FALSE(isDeviceName("plugin:"));
  EXPECT_FALSE(isDeviceName("glove"));
  const OpenedDevice missing = openDevice("plugin:/nonexistent/lab-arm.so");
  EXPECT_EQ(missing.status, DeviceStatus::NotFound);
  EXPECT_EQ(missing.device->info().name, "null");
  EXPECT_NE(missing.message.find("plugin /nonexistent/lab-arm.so: cannot load it"), std::string::npos) << missing.message;
}

}  // namespace
