#include "haptic/spacemouse.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <deque>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <mutex>
#include <thread>

namespace {

using namespace haptic;

// Report bytes as a SpaceNavigator sends them (3Dconnexion HID protocol): id, then int16 LE values.
TEST(SpaceMouseReport, OldDevicesSendTranslationAndRotationInSeparateReports) {
  SpaceMouseAxes a;
  // x = 100 (0x0064), y = -2 (0xfffe), z = 350 (0x015e): pushing right, a little toward the user, down.
  const uint8_t translation[] = {0x01, 0x64, 0x00, 0xfe, 0xff, 0x5e, 0x01};
  EXPECT_EQ(parseSpaceMouseReport(translation, sizeof translation, a), SpaceMouseReport::Translation);
  EXPECT_EQ(a.translation[0], 100);
  EXPECT_EQ(a.translation[1], -2);
  EXPECT_EQ(a.translation[2], 350);
  EXPECT_EQ(a.rotation[0], 0);  // untouched by a translation report
  // rx = -350 (0xfea2), ry = 0, rz = 1 (0x0001).
  const uint8_t rotation[] = {0x02, 0xa2, 0xfe, 0x00, 0x00, 0x01, 0x00};
  EXPECT_EQ(parseSpaceMouseReport(rotation, sizeof rotation, a), SpaceMouseReport::Rotation);
  EXPECT_EQ(a.rotation[0], -350);
  EXPECT_EQ(a.rotation[1], 0);
  EXPECT_EQ(a.rotation[2], 1);
  EXPECT_EQ(a.translation[0], 100);  // kept from before
  // Buttons: left (bit 0) and right (bit 1) held.
  const uint8_t buttons[] = {0x03, 0x03, 0x00};
  EXPECT_EQ(parseSpaceMouseReport(buttons, sizeof buttons, a), SpaceMouseReport::Buttons);
  EXPECT_EQ(a.buttons, 3u);
  // A SpaceMouse Pro's button 12 sits in the second byte.
  const uint8_t pro[] = {0x03, 0x00, 0x10, 0x00, 0x00};
  parseSpaceMouseReport(pro, sizeof pro, a);
  EXPECT_EQ(a.buttons, 1u << 12);
}

TEST(SpaceMouseReport, NewDevicesSendBothInOneThirteenByteReport) {
  SpaceMouseAxes a;
  // SpaceMouse Wireless / Compact: tx=-7, ty=200, tz=0, rx=12, ry=-300, rz=45.
  const uint8_t motion[] = {0x01, 0xf9, 0xff, 0xc8, 0x00, 0x00, 0x00, 0x0c, 0x00, 0xd4, 0xfe, 0x2d, 0x00};
  EXPECT_EQ(parseSpaceMouseReport(motion, sizeof motion, a), SpaceMouseReport::Motion);
  EXPECT_EQ(a.translation[0], -7);
  EXPECT_EQ(a.translation[1], 200);
  EXPECT_EQ(a.translation[2], 0);
  EXPECT_EQ(a.rotation[0], 12);
  EXPECT_EQ(a.rotation[1], -300);
  EXPECT_EQ(a.rotation[2], 45);
}

TEST(SpaceMouseReport, ShortOrForeignReportsChangeNothing) {
  SpaceMouseAxes a;
  a.translation[0] = 5;
  const uint8_t shortTranslation[] = {0x01, 0x64, 0x00, 0xfe};
  EXPECT_EQ(parseSpaceMouseReport(shortTranslation, sizeof shortTranslation, a), SpaceMouseReport::Unknown);
  const uint8_t battery[] = {0x17, 0x64};  // the wireless receiver's battery report
  EXPECT_EQ(parseSpaceMouseReport(battery, sizeof battery, a), SpaceMouseReport::Unknown);
  EXPECT_EQ(parseSpaceMouseReport(nullptr, 0, a), SpaceMouseReport::Unknown);
  EXPECT_EQ(a.translation[0], 5);
}

TEST(SpaceMouseMotion, DeflectionIsVelocityInTheDeviceFrame) {
  SpaceMouseParams params;
  params.translationSpeed = 0.5;  // mm/s per count
  params.rotationSpeed = 0.2;     // deg/s per count
  params.deadband = 10;
  SpaceMouseMotion motion(params);
  SpaceMouseAxes a;
  a.translation[0] = 100;                                   // right
  a.translation[2] = -50;                                   // HID z is down: -50 lifts the cap, +y in the device frame
  for (int i = 0; i < 100; ++i) motion.integrate(a, 0.01);  // 1 s
  EXPECT_NEAR(motion.pose().translation.x, 50.0, 1e-9);     // 100 counts x 0.5 mm/s x 1 s
  EXPECT_NEAR(motion.pose().translation.y, 25.0, 1e-9);
  EXPECT_NEAR(motion.pose().translation.z, 0.0, 1e-12);
  // Inside the deadband nothing moves (a cap at rest reads a few counts).
  SpaceMouseAxes rest;
  rest.translation[1] = 8;
  rest.rotation[0] = -9;
  const Pose before = motion.pose();
  motion.integrate(rest, 1.0);
  EXPECT_EQ(motion.pose(), before);
  // Twisting the cap (HID rz, about the down axis) by 225 counts for 2 s: 90 degrees about -y.
  SpaceMouseAxes twist;
  twist.rotation[2] = 225;
  motion.reset();
  for (int i = 0; i < 200; ++i) motion.integrate(twist, 0.01);
  const glm::dquat q = motion.pose().rotation;
  EXPECT_NEAR(glm::degrees(glm::angle(q)), 90.0, 1e-6);
  EXPECT_NEAR(glm::axis(q).y, -1.0, 1e-9);
}

TEST(SpaceMouseDevice, KnownIdsAndNoDevicePluggedIn) {
  EXPECT_TRUE(isSpaceMouse(kVendorLogitech, 0xc626));     // SpaceNavigator
  EXPECT_TRUE(isSpaceMouse(kVendor3dconnexion, 0xc635));  // SpaceMouse Compact
  EXPECT_FALSE(isSpaceMouse(kVendorLogitech, 0xc077));    // a Logitech mouse
  EXPECT_FALSE(isSpaceMouse(0x1234, 0xc626));
  SpaceMouseDevice device;
  const DeviceStatus status = device.open();
  // This machine has no SpaceMouse: open() says so and read() keeps answering without blocking.
  if (status == DeviceStatus::NotFound) {
    EXPECT_NE(device.message().find("no SpaceMouse found"), std::string::npos) << device.message();
    DeviceState s;
    s.buttons = 7;
    EXPECT_EQ(device.read(s), DeviceStatus::NotFound);
    EXPECT_EQ(s.buttons, 7u);  // left alone
  } else {
    EXPECT_EQ(status, DeviceStatus::Ok) << "a SpaceMouse is plugged in: " << device.message();
  }
  EXPECT_TRUE(device.info().velocityControlled);
  EXPECT_EQ(device.info().maxForce, 0.0);
  device.close();
  DeviceState s;
  EXPECT_EQ(device.read(s), DeviceStatus::Closed);
}

// A SpaceMouse that the test plugs in and out, fed with report bytes.
class FakeHid final : public HidBackend {
 public:
  std::atomic<bool> plugged{true};
  std::atomic<int> opens{0};
  void send(std::vector<uint8_t> report) {
    std::lock_guard<std::mutex> lock(mutex);
    reports.push_back(std::move(report));
  }
  bool init() override { return true; }
  void exit() override {}
  std::string find(std::string& product) override {
    product = "SpaceNavigator (fake)";
    return plugged ? "/dev/hidraw-fake" : "";
  }
  void* open(const std::string&) override {
    ++opens;
    return this;
  }
  int read(void*, uint8_t* buffer, size_t size, int timeoutMs) override {
    if (!plugged) return -1;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!reports.empty()) {
        const std::vector<uint8_t> r = reports.front();
        reports.pop_front();
        std::copy(r.begin(), r.begin() + std::min(size, r.size()), buffer);
        return int(std::min(size, r.size()));
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(std::min(timeoutMs, 2)));
    return 0;
  }
  void close(void*) override {}

 private:
  std::mutex mutex;
  std::deque<std::vector<uint8_t>> reports;
};

template <class Pred>
bool eventually(Pred pred) {
  for (int i = 0; i < 500; ++i) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return pred();
}

TEST(SpaceMouseDevice, SurvivesUnplugAndReplug) {
  auto owned = std::make_unique<FakeHid>();
  FakeHid& hid = *owned;
  SpaceMouseParams params;
  params.replugInterval = 0.05;
  SpaceMouseDevice device(params, std::move(owned));
  ASSERT_EQ(device.open(), DeviceStatus::Ok);
  EXPECT_NE(device.message().find("SpaceNavigator (fake)"), std::string::npos);
  // Push the cap right (x = 200 counts, 100 mm/s) and press button 0: the pose moves, the button shows.
  hid.send({0x01, 0xc8, 0x00, 0x00, 0x00, 0x00, 0x00});
  hid.send({0x03, 0x01});
  DeviceState s;
  ASSERT_TRUE(
      eventually([&] { return device.read(s) == DeviceStatus::Ok && s.pose.translation.x > 2.0 && s.buttons == 1; }));
  // Unplugged: read() says Lost and leaves the state; nothing moves while it is gone.
  hid.plugged = false;
  ASSERT_TRUE(eventually([&] { return device.read(s) == DeviceStatus::Lost; }));
  EXPECT_NE(device.message().find("unplugged"), std::string::npos);
  DeviceState held = s;
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(device.read(held), DeviceStatus::Lost);
  EXPECT_EQ(held.pose, s.pose);
  // Plugged in again: found by the next enumeration, the pose goes on from where it was, at rest.
  hid.plugged = true;
  ASSERT_TRUE(eventually([&] { return device.read(s) == DeviceStatus::Ok; }));
  EXPECT_GE(hid.opens.load(), 2);
  EXPECT_EQ(s.buttons, 0u);
  const double x = s.pose.translation.x;
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  device.read(s);
  EXPECT_NEAR(s.pose.translation.x, x, 1e-9);  // the cap reads zero after a replug: no drift
  EXPECT_GT(x, 2.0);
  device.close();
}

}  // namespace
