#include "haptic/mouse_device.h"

namespace haptic {

MouseProxyDevice::MouseProxyDevice() {
  info_.name = "mouse";
  info_.workspaceRadius = 1000.0;
  info_.nButtons = 3;
}

DeviceStatus MouseProxyDevice::read(DeviceState& state) noexcept {
  state.pose = pose_.load();
  state.buttons = buttons_.load(std::memory_order_acquire);
  return DeviceStatus::Ok;
}

DeviceStatus MouseProxyDevice::write(const Vec3& force, const Vec3& torque) noexcept {
  written_.store({force, torque});
  return DeviceStatus::Ok;
}

}  // namespace haptic
