#pragma once
// NullDevice: what the app gets when no device is plugged in, so everything runs anywhere.
// It stays at the origin with no button held and renders no force (maxForce 0).

#include "haptic/device.h"

namespace haptic {

class NullDevice final : public Device {
 public:
  NullDevice();
  const DeviceInfo& info() const override { return info_; }
  DeviceStatus open() override { return DeviceStatus::Ok; }
  DeviceStatus read(DeviceState& state) noexcept override;
  DeviceStatus write(const Vec3&, const Vec3&) noexcept override { return DeviceStatus::Ok; }
  std::string message() const override { return "no haptic device: the null device renders no force"; }

 private:
  DeviceInfo info_;
};

}  // namespace haptic
