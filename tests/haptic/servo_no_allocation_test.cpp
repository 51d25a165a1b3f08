// The servo path must not allocate (STYLE.md 9): the global operator new of this test binary counts
// the allocations made while a flag is up, and the flag is up only around ServoController::tick(), on a
// scripted device and on the simulated arm loaded as a plugin (plugin_device.h).

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "engine/default_data.h"
#include "engine/isosurface.h"
#include "haptic/plugin_device.h"
#include "haptic/scripted_device.h"
#include "haptic/servo_controller.h"
#include "test_shapes.h"

namespace {
std::atomic<bool> gCounting{false};
std::atomic<long> gAllocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (gCounting.load(std::memory_order_relaxed)) gAllocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  if (gCounting.load(std::memory_order_relaxed)) gAllocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t al = std::size_t(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace {

using namespace haptic;

std::vector<int>* volatile gSink = nullptr;

TEST(ServoController, TicksAllocateNothingInEveryTool) {
  // The counter works: an allocation while counting is seen.
  gAllocations = 0;
  gCounting = true;
  gSink = new std::vector<int>(10);
  gCounting = false;
  delete gSink;
  ASSERT_EQ(gAllocations.load(), 2);  // the vector and its buffer
  const auto skull = engine::FragmentGeometry::make(
      engine::extractIsosurface(engine::loadVolumeInput("skull-ct"), {engine::kDefaultSkullIso, 2}));
  const auto ball = engine::FragmentGeometry::make(test::icosphere(3, 6.0));
  const Vec3 from{skull->bounds().center().x, skull->bounds().center().y, skull->bounds().hi.z + 10.0};
  const Vec3 top = from + Vec3(0.0, 0.0, -skull->tree().rayCast(from, {0.0, 0.0, -1.0})->t);
  engine::SnapshotChannel channel;
  ModelCache models;
  auto publish = [&](uint64_t version, const Pose& ballPose) {
    auto s = std::make_shared<engine::SceneSnapshot>();
    s->version = version;
    s->fragments.push_back({1, "skull", "", skull, Pose{}});
    s->fragments.push_back({2, "ball", "", ball, ballPose});
    models.update(*s);
    channel.publish(std::move(s));
  };
  publish(1, Pose::translationBy(top + Vec3(0.0, 0.0, 40.0)));
  const Vec3 ballTop = top + Vec3(0.0, 0.0, 46.0);
  // Touch, grab, carry into the skull, release, then cut with the blade.
  ScriptedDevice device({{0.0, Pose::translationBy(ballTop + Vec3(0.0, 0.0, 3.0)), 0},
                         {0.1, Pose::translationBy(ballTop - Vec3(0.0, 0.0, 1.0)), 0},
                         {0.15, Pose::translationBy(ballTop - Vec3(0.0, 0.0, 1.0)), 1},
                         {0.6, Pose::translationBy(ballTop - Vec3(0.0, 0.0, 38.0)), 1},
                         {0.7, Pose::translationBy(ballTop - Vec3(0.0, 0.0, 38.0)), 0},
                         {0.8, Pose::translationBy(top + Vec3(-5.0, 0.0, -0.7)), 0},
                         {1.2, Pose::translationBy(top + Vec3(5.0, 0.0, -0.7)), 0}});
  ServoController servo(device, channel, models);
  long allocations = 0;
  int tick = 0;
  bool grabbed = false, cut = false;
  while (!device.finished()) {
    if (++tick == 750) servo.setMode(ToolMode::Blade);
    if (tick % 16 == 0)
      publish(uint64_t(tick),
              servo.output().grabbing ? servo.output().requestedPose : Pose::translationBy(top + Vec3(0.0, 0.0, 40.0)));
    gAllocations = 0;
    gCounting = true;
    servo.tick(0.001, false);
    gCounting = false;
    allocations += gAllocations.load();
    grabbed = grabbed || servo.output().penetratingPoints > 0;
    cut = cut || servo.output().bladeInside;
  }
  EXPECT_TRUE(grabbed);
  EXPECT_TRUE(cut);
  EXPECT_EQ(allocations, 0);
  EXPECT_FALSE(servo.takeBladePath().empty());
}

// The same through dlopen: the simulated arm pressing a ball, its reads failing for 100 ms, then NaN.
TEST(ServoController, TicksOnAPluginDeviceAllocateNothing) {
  const auto ball = engine::FragmentGeometry::make(test::icosphere(3, 30.0));
  engine::SnapshotChannel channel;
  ModelCache models;
  auto s = std::make_shared<engine::SceneSnapshot>();
  s->version = 1;
  s->fragments.push_back({1, "ball", "", ball, Pose{}});
  models.update(*s);
  channel.publish(std::move(s));
  PluginDevice device(SKULLCUT_SIM_ARM_PLUGIN, "from=0,0,45 to=0,0,10 period=2 fail_read_at=0.6 fail_read_for=0.1 nan_at=0.9");
  ASSERT_EQ(device.open(), DeviceStatus::Ok) << device.message();
  ServoController servo(device, channel, models);
  long allocations = 0;
  double pressed = 0.0;
  for (int k = 0; k < 1000; ++k) {
    gAllocations = 0;
    gCounting = true;
    servo.tick(0.001, false);
    gCounting = false;
    allocations += gAllocations.load();
    pressed = std::max(pressed, servo.output().renderedForce.z);
  }
  EXPECT_GT(pressed, 1.0);  // it was in contact
  EXPECT_GT(device.failedReads(), 150u);
  EXPECT_GT(device.nonFiniteReads(), 50u);
  EXPECT_EQ(allocations, 0);
}

}  // namespace
