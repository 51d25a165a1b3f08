#pragma once
// MouseProxyDevice: the device the workbench drives with the mouse. The app (the only layer that
// knows GLFW) turns cursor, wheel and modifiers into a pose and buttons and sets them here through
// atomics; the servo thread reads them. It renders no force (maxForce 0); the force the servo loop
// computed is still there for the app to draw (lastForce()).

#include <atomic>

#include "haptic/device.h"
#include "haptic/seqlock.h"

namespace haptic {

class MouseProxyDevice final : public Device {
 public:
  MouseProxyDevice();
  const DeviceInfo& info() const override { return info_; }
  DeviceStatus open() override { return DeviceStatus::Ok; }
  DeviceStatus read(DeviceState& state) noexcept override;
  DeviceStatus write(const Vec3& force, const Vec3& torque) noexcept override;

  // App thread (one writer): the pose [mm, device frame] and the buttons (bit 0: grab).
  void setPose(const Pose& pose) noexcept { pose_.store(pose); }
  void setButtons(uint32_t buttons) noexcept { buttons_.store(buttons, std::memory_order_release); }
  // Any thread: what the servo loop last wrote, [N] and [N*mm] (zero on this device after limits;
  // read ServoOutput::force for the computed force).
  Vec3 lastForce() const noexcept { return written_.load().force; }

 private:
  struct Written {
    Vec3 force{0.0}, torque{0.0};
  };
  DeviceInfo info_;
  Seqlocked<Pose> pose_;
  std::atomic<uint32_t> buttons_{0};
  Seqlocked<Written> written_;
};

}  // namespace haptic
