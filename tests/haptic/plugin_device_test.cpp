// PluginDevice through dlopen: the simulated arm of tests/haptic/plugins (a stylus on a spring-damper
// held by a scripted hand, Touch limits) loaded from the build tree, driving the real ServoController
// against a ball. The test opens the plugin a second time itself to read the arm's counters: that
// handle keeps the library mapped after PluginDevice has unloaded it, so calls after close are seen.

#include "haptic/plugin_device.h"

#include <dlfcn.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <glm/geometric.hpp>
#include <iterator>
#include <thread>

#include "haptic/device_registry.h"
#include "haptic/servo_controller.h"
#include "haptic/servo_loop.h"
#include "sim_arm_counters.h"
#include "test_shapes.h"

namespace {

using namespace haptic;

constexpr const char* kSimArm = SKULLCUT_SIM_ARM_PLUGIN;
// The hand sweeps from 15 mm above a 30 mm ball at the origin to 20 mm into it (at t = 1 s) and back:
// held by the 0.5 N/mm grip, the stylus meets the surface at about 0.45 s, the contact spring (0.8 N/mm)
// asks for up to 10 N and the arm's 3.3 N stop it about 6.6 mm above the hand.
constexpr const char* kPress = "from=0,0,45 to=0,0,10 period=2";

// The ball (id 1), published and modelled.
struct World {
  engine::SnapshotChannel channel;
  ModelCache models;
  World() {
    auto s = std::make_shared<engine::SceneSnapshot>();
    s->version = 1;
    s->fragments.push_back({1, "ball", "", engine::FragmentGeometry::make(test::icosphere(3, 30.0)), Pose{}});
    models.update(*s);
    channel.publish(std::move(s));
  }
};

// The test's own handle on the simulated arm, for its counters.
struct SimArmLibrary {
  void* handle = dlopen(kSimArm, RTLD_NOW | RTLD_LOCAL);
  const SimArmCounters* counters = nullptr;
  SimArmLibrary() {
    if (!handle) return;
    auto get = reinterpret_cast<SimArmCountersFunction>(dlsym(handle, SKULLCUT_SIM_ARM_COUNTERS));
    if (get) counters = get();
  }
  ~SimArmLibrary() {
    if (handle) dlclose(handle);
  }
};

bool loaded(const char* path) {
  void* h = dlopen(path, RTLD_NOW | RTLD_NOLOAD);
  if (h) dlclose(h);
  return h != nullptr;
}

TEST(PluginDevice, LoadsTheSimulatedArmWithItsLimits) {
  PluginDevice device(kSimArm);
  ASSERT_EQ(device.open(), DeviceStatus::Ok) << device.message();
  const DeviceInfo& info = device.info();
  EXPECT_EQ(info.name, "simulated Touch");
  EXPECT_EQ(info.maxForce, 3.3);
  EXPECT_EQ(info.maxStiffness, 1.0);
  EXPECT_EQ(info.maxDamping, 0.005);
  EXPECT_EQ(info.maxTorque, 0.0);
  EXPECT_EQ(info.workspaceRadius, 80.0);
  EXPECT_EQ(info.dof, 6u);
  EXPECT_EQ(info.nButtons, 2u);
  EXPECT_EQ(device.message(),
            "plugin simulated Touch: 3.3 N, 1.00 N/mm, 0.005 N*s/mm, workspace 80 mm, "
            "6-DOF in, force out");
  DeviceState s;
  ASSERT_EQ(device.read(s), DeviceStatus::Ok);
  EXPECT_NEAR(s.pose.translation.z, 20.0, 1e-3);  // the default hand starts 20 mm up, the stylus with it
}

TEST(PluginDevice, ForcesAreRenderedAndClampedToThePluginsLimit) {
  SimArmLibrary arm;
  ASSERT_NE(arm.counters, nullptr) << dlerror();
  World world;
  PluginDevice device(kSimArm, kPress);
  ASSERT_EQ(device.open(), DeviceStatus::Ok) << device.message();
  ServoController servo(device, world.channel, world.models);
  double maxComputed = 0.0;
  for (int k = 0; k < 1000; ++k) {  // to the deepest point of the sweep
    servo.tick(0.001, false);
    const ServoOutput o = servo.output();
    ASSERT_EQ(o.status, ServoStatus::Ok) << k;
    maxComputed = std::max(maxComputed, glm::length(o.force));
    ASSERT_LE(glm::length(o.renderedForce), 3.3 + 1e-12) << k;
  }
  EXPECT_GT(maxComputed, 6.0);                        // the contact spring asked for far more than the arm renders
  EXPECT_LE(arm.counters->max_force_n, 3.3 + 1e-12);  // what crossed to the arm
  EXPECT_GT(arm.counters->max_force_n, 3.3 - 1e-9);   // and it was clamped at the limit, not below
  EXPECT_EQ(arm.counters->nonfinite_writes, 0u);
  // Rendered: the force held the stylus up against the hand (at z = 10 mm), 3.3 N / 0.5 N/mm above it.
  EXPECT_GT(arm.counters->position_mm[2], 14.0);
  EXPECT_LT(arm.counters->position_mm[2], 30.0);
  EXPECT_TRUE(servo.output().inContact);
}

TEST(PluginDevice, AReadThatStartsFailingGivesZeroForceWithinOnePeriod) {
  for (const char* status : {"lost", "error"}) {
    SimArmLibrary arm;
    ASSERT_NE(arm.counters, nullptr) << dlerror();
    World world;
    PluginDevice device(kSimArm, std::string(kPress) + " fail_read_at=0.8 read_status=" + status);
    ASSERT_EQ(device.open(), DeviceStatus::Ok) << device.message();
    ServoController servo(device, world.channel, world.models);
    double before = 0.0;
    for (int k = 0; k < 1000; ++k) {
      servo.tick(0.001, false);
      if (arm.counters->failed_reads == 0) before = glm::length(servo.output().renderedForce);
    }
    EXPECT_GT(before, 3.0) << status;  // pressing hard when the reads failed
    // Every write of a period whose read failed, the first one included, was zero.
    EXPECT_GT(arm.counters->writes_after_failed_read, 150u) << status;
    EXPECT_EQ(arm.counters->nonzero_writes_after_failed_read, 0u) << status;
    EXPECT_EQ(device.failedReads(), arm.counters->failed_reads) << status;
    EXPECT_EQ(servo.output().status, std::string(status) == "lost" ? ServoStatus::NoDevice : ServoStatus::DeviceError);
  }
}

TEST(PluginDevice, ANaNPositionIsCaught) {
  SimArmLibrary arm;
  ASSERT_NE(arm.counters, nullptr) << dlerror();
  World world;
  PluginDevice device(kSimArm, std::string(kPress) + " nan_at=0.8");
  ASSERT_EQ(device.open(), DeviceStatus::Ok) << device.message();
  ServoController servo(device, world.channel, world.models);
  for (int k = 0; k < 1000; ++k) {
    servo.tick(0.001, false);
    const ServoOutput o = servo.output();
    ASSERT_TRUE(isFinite(o.devicePoint) && isFinite(o.force) && isFinite(o.renderedForce)) << k;
  }
  EXPECT_GT(device.nonFiniteReads(), 150u);
  EXPECT_EQ(device.nonFiniteReads(), arm.counters->failed_reads);
  EXPECT_EQ(servo.output().status, ServoStatus::DeviceError);
  EXPECT_EQ(arm.counters->nonzero_writes_after_failed_read, 0u);
  EXPECT_EQ(arm.counters->nonfinite_writes, 0u);
  EXPECT_GT(arm.counters->max_force_n, 3.0);  // it was pressing before
}

TEST(PluginDevice, UnloadingIsCleanNothingIsCalledAfterClose) {
  {
    SimArmLibrary arm;
    ASSERT_NE(arm.counters, nullptr) << dlerror();
    World world;
    auto device = std::make_unique<PluginDevice>(kSimArm, kPress);
    ASSERT_EQ(device->open(), DeviceStatus::Ok) << device->message();
    ServoController servo(*device, world.channel, world.models);
    ServoLoopParams params;
    params.tryRealtime = false;  // a test shares the machine
    ServoLoop loop(servo, params);
    loop.start();
    for (int i = 0; i < 500 && loop.stats().summary().cycles < 50; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    loop.stop();
    const uint64_t reads = arm.counters->reads, writes = arm.counters->writes;
    EXPECT_GE(reads, 50u);
    device->close();
    EXPECT_EQ(arm.counters->closes, 1u);
    DeviceState s;
    EXPECT_EQ(device->read(s), DeviceStatus::Closed);  // answered by PluginDevice, not the plugin
    EXPECT_EQ(device->write(Vec3(1.0), Vec3(0.0)), DeviceStatus::Closed);
    device->close();
    device.reset();  // unloads its handle
    EXPECT_EQ(arm.counters->reads, reads);
    EXPECT_EQ(arm.counters->writes, writes);
    EXPECT_EQ(arm.counters->closes, 1u);
    EXPECT_EQ(arm.counters->calls_after_close, 0u);
  }
  EXPECT_FALSE(loaded(kSimArm));  // no handle left: the library is gone from the process
}

// Every refusal is one line naming the plugin, and leaves nothing loaded.
TEST(PluginDevice, AMissingWrongOrFailingPluginIsRefusedInOneLine) {
  struct Case {
    std::string path, config;
    DeviceStatus status;
    std::string says;
  };
  const Case cases[] = {
      {"/nonexistent/arm.so", "", DeviceStatus::NotFound, "cannot load it"},
      {SKULLCUT_WRONG_VERSION_PLUGIN, "", DeviceStatus::Error,
       "built for plugin interface version 2, this skullcut speaks version 1"},
      {"libm.so.6", "", DeviceStatus::Error, "not a skullcut device plugin"},
      {kSimArm, "fail_open=cable-unplugged", DeviceStatus::NotFound,
       "simulated Touch: sim arm: asked to fail (cable-unplugged)"},
      {kSimArm, "grip=soft", DeviceStatus::NotFound, "cannot read config item 'grip'"},
      {kSimArm, "nan_limits=1", DeviceStatus::Error, "max_force_n not finite"},
  };
  for (const Case& c : cases) {
    PluginDevice device(c.path, c.config);
    EXPECT_EQ(device.open(), c.status) << c.path << " " << c.config;
    EXPECT_FALSE(device.isOpen());
    const std::string m = device.message();
    EXPECT_NE(m.find("plugin " + c.path + ": "), std::string::npos) << m;
    EXPECT_NE(m.find(c.says), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    DeviceState s;
    EXPECT_EQ(device.read(s), DeviceStatus::Closed);
    EXPECT_EQ(device.info().maxForce, 0.0);  // nothing to render with
  }
  EXPECT_FALSE(loaded(kSimArm));
  EXPECT_FALSE(loaded(SKULLCUT_WRONG_VERSION_PLUGIN));
}

// Through the registry: "plugin:PATH" with $SKULLCUT_PLUGIN_CONFIG; a refusal gives the null device and the
// reason, as any device that is not there.
TEST(PluginDevice, TheRegistryOpensPluginsAndFallsBackOnARefusal) {
  EXPECT_TRUE(isDeviceName(std::string("plugin:") + kSimArm));
  EXPECT_FALSE(isDeviceName("plugin:"));
  OpenedDevice ok = openDevice(std::string("plugin:") + kSimArm);
  ASSERT_EQ(ok.status, DeviceStatus::Ok) << ok.message;
  EXPECT_EQ(ok.device->info().maxForce, 3.3);
  EXPECT_NE(ok.message.find("3.3 N"), std::string::npos) << ok.message;
  ok.device.reset();
  setenv("SKULLCUT_PLUGIN_CONFIG", "fail_open=driver-not-running", 1);
  const OpenedDevice refused = openDevice(std::string("plugin:") + kSimArm);
  unsetenv("SKULLCUT_PLUGIN_CONFIG");
  EXPECT_EQ(refused.status, DeviceStatus::NotFound);
  EXPECT_EQ(refused.device->info().name, "null");
  EXPECT_NE(refused.message.find("driver-not-running"), std::string::npos) << refused.message;
  EXPECT_FALSE(loaded(kSimArm));
}

// docs/haptics.md lists the example adapter whole; the listing is the file, not a copy that drifts.
TEST(PluginDevice, TheDocsListTheExampleAdapterAsItIs) {
  auto slurp = [](const std::string& path) {
    std::ifstream f(path);
    return std::string((std::istreambuf_iterator<char>(f)), {});
  };
  const std::string root = std::string(SKULLCUT_TEST_DATA_DIR) + "/../..";
  const std::string docs = slurp(root + "/docs/haptics.md");
  const std::string source = slurp(root + "/haptic/plugins/openhaptics_touch.c");
  ASSERT_FALSE(source.empty());
  const std::string begin = "<!-- example-adapter-begin -->\n```c\n", end = "```\n<!-- example-adapter-end -->";
  const size_t b = docs.find(begin), e = docs.find(end);
  ASSERT_NE(b, std::string::npos);
  ASSERT_NE(e, std::string::npos);
  EXPECT_EQ(docs.substr(b + begin.size(), e - b - begin.size()), source);
}

}  // namespace
