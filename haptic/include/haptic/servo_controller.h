#pragma once
// ServoController: what happens in one 1 kHz servo period, independent of timing so that
// tests drive it tick by tick with a ScriptedDevice:
//   1. read the device (pose, buttons); map it to the world by deviceToWorld and workspaceScale
//   2. pick up a new scene snapshot or model table when their version changed (no allocation)
//   3. the tool: Touch (god-object contact; the grab button grabs the touched fragment, then the
//      collision forces of the moved fragment against the others) or Blade (viscosity, tip path)
//   4. scale to the device's stiffness and damping limits, then ForceLimiter (clamp, ramp on fault)
//   5. write force and torque, publish ServoOutput (Seqlocked) for the app
// Never throws, never allocates after construction, reports a ServoStatus.

#include <atomic>
#include <memory>
#include <vector>

#include "haptic/blade.h"
#include "haptic/collision.h"
#include "haptic/device.h"
#include "haptic/force_limiter.h"
#include "haptic/god_object.h"
#include "haptic/grab.h"
#include "haptic/model_cache.h"
#include "haptic/seqlock.h"
#include "haptic/spsc_ring.h"

namespace haptic {

constexpr double kServoRateHz = 1000.0;
constexpr size_t kMaxFragments = 32;  // fragments the servo loop looks at; more are ignored

enum class ToolMode : uint8_t { Touch, Blade };

enum class ServoStatus : uint8_t {
  Ok,
  NoDevice,      // the device is lost or not found: output ramps to zero
  DeviceError,   // read or write failed this period: output ramps to zero
  Overrun,       // the previous period missed its deadline: output ramps to zero
  NonFinite,     // a tool computed NaN or infinity: the last finite force ramps to zero
  ModelPending,  // the grabbed fragment's model is still being built: no collision force yet
};
const char* toString(ServoStatus status);

struct ServoConfig {
  Pose deviceToWorld;           // device frame [mm] to world [mm], after scaling
  double workspaceScale = 1.0;  // world mm per device mm
  GodObjectParams contact;
  CollisionParams collision;
  BladeParams blade;
  ForceLimiterParams limiter;
  uint32_t grabButtons = 1;   // any of these buttons grabs
  double grabDistance = 1.0;  // [mm] a grab also takes a fragment whose surface is this near the device point
  size_t bladePathCapacity = 1 << 15;
};

// Everything the app may want to draw or log, published once a period.
struct ServoOutput {
  uint64_t tick = 0;
  ServoStatus status = ServoStatus::Ok;
  DeviceStatus device = DeviceStatus::Closed;
  ToolMode mode = ToolMode::Touch;
  uint64_t snapshotVersion = 0;
  Vec3 devicePoint{0.0};  // [mm] world
  Pose devicePose;        // [mm] world
  Vec3 proxyPoint{0.0};   // [mm] world, the god-object
  bool inContact = false;
  engine::FragmentId contactFragment = 0;
  bool grabbing = false;
  engine::FragmentId grabbedFragment = 0;
  Pose requestedPose;        // of the grabbed fragment, for the app to apply
  Vec3 force{0.0};           // [N] computed at nominal stiffness, world (also for devices without force)
  Vec3 torque{0.0};          // [N*mm] computed, about the grab point, world
  Vec3 renderedForce{0.0};   // [N] sent to the device, world
  Vec3 renderedTorque{0.0};  // [N*mm]
  double gain = 0.0;         // the limiter's ramp
  uint32_t collisionPoints = 0, nearPoints = 0, penetratingPoints = 0;
  double maxDepth = 0.0;     // [mm]
  double collisionUs = 0.0;  // [us]
  bool bladeInside = false;
  uint64_t bladePathDropped = 0;  // path points lost because the app did not take them in time
};

// The servo loop's view of a client: one call per period.
class ServoClient {
 public:
  virtual ~ServoClient() = default;
  // dt [s] since the previous call; overrun: the previous period missed its deadline.
  virtual ServoStatus servoTick(double dt, bool overrun) noexcept = 0;
};

class ServoController final : public ServoClient {
 public:
  // The device must be open. channel and models must outlive the controller.
  ServoController(Device& device, const engine::SnapshotChannel& channel, ModelCache& models, ServoConfig config = {});

  ServoStatus tick(double dt, bool overrun) noexcept;
  ServoStatus servoTick(double dt, bool overrun) noexcept override { return tick(dt, overrun); }

  // App side, from any thread.
  ServoOutput output() const noexcept { return output_.load(); }
  void setMode(ToolMode mode) noexcept { mode_.store(mode, std::memory_order_relaxed); }
  // The blade path recorded since the last call, for the contour cut (app thread; allocates there).
  std::vector<Vec3> takeBladePath();
  const ServoConfig& config() const { return config_; }
  const Device& device() const { return device_; }

 private:
  void refreshScene() noexcept;

  Device& device_;
  const engine::SnapshotChannel& channel_;
  ModelCache& models_;
  ServoConfig config_;
  ForceLimiter limiter_;
  GodObject godObject_;
  Grab grab_;
  CollisionSolver collision_;
  Blade blade_;
  std::atomic<ToolMode> mode_{ToolMode::Touch};
  Seqlocked<ServoOutput> output_;
  SpscRing<Vec3> bladePath_;

  // Servo-thread state.
  std::shared_ptr<const engine::SceneSnapshot> snapshot_;
  std::shared_ptr<const ModelTable> table_;
  uint64_t snapshotVersion_ = ~uint64_t(0), tableVersion_ = ~uint64_t(0);
  PosedModel fragments_[kMaxFragments];
  size_t nFragments_ = 0;
  PosedModel others_[kMaxFragments];
  DeviceState state_;
  uint32_t lastButtons_ = 0;
  uint64_t tick_ = 0;
  uint64_t pathDropped_ = 0;
  ToolMode lastMode_ = ToolMode::Touch;
};

}  // namespace haptic
