#pragma once
// ScriptedDevice: plays a recorded or scripted trajectory, for tests and for replaying a session.
// Deterministic: time advances by tickSeconds on every read(), whatever the wall clock says, and
// the pose is interpolated between samples (linear translation, slerp rotation; the last sample
// holds). Every write() is logged (capacity reserved at construction, so the servo path does not
// allocate) and a failure can be injected from a given script time.

#include <vector>

#include "haptic/device.h"

namespace haptic {

struct ScriptedSample {
  double time = 0.0;  // [s] from the start of the script, increasing
  Pose pose;          // [mm]
  uint32_t buttons = 0;
};

struct WrittenOutput {
  double time = 0.0;  // [s] script time of the read() that preceded the write
  Vec3 force{0.0};    // [N]
  Vec3 torque{0.0};   // [N*mm]
};

class ScriptedDevice final : public Device {
 public:
  // A Touch-like device by default: 3.3 N, 1.0 N/mm, no torque.
  explicit ScriptedDevice(std::vector<ScriptedSample> script, DeviceInfo info = touchLikeInfo(),
                          double tickSeconds = 0.001, size_t logCapacity = 1 << 16);
  static DeviceInfo touchLikeInfo();

  const DeviceInfo& info() const override { return info_; }
  DeviceStatus open() override { return DeviceStatus::Ok; }
  DeviceStatus read(DeviceState& state) noexcept override;
  DeviceStatus write(const Vec3& force, const Vec3& torque) noexcept override;

  // From script time `time` [s] on, read() answers `status` (Lost: unplugged) and leaves the state.
  void failFrom(double time, DeviceStatus status = DeviceStatus::Lost);
  double time() const { return time_; }  // [s] script time of the last read()
  bool finished() const { return time_ >= script_.back().time; }
  const std::vector<WrittenOutput>& log() const { return log_; }
  size_t nReads() const { return reads_; }

 private:
  std::vector<ScriptedSample> script_;
  DeviceInfo info_;
  double tickSeconds_;
  std::vector<WrittenOutput> log_;
  size_t cursor_ = 0;
  size_t reads_ = 0;
  double time_ = 0.0;
  double failTime_ = 1e300;
  DeviceStatus failStatus_ = DeviceStatus::Lost;
};

}  // namespace haptic
