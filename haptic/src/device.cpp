#include "haptic/device.h"

#include "haptic/null_device.h"

namespace haptic {

const char* toString(DeviceStatus status) {
  switch (status) {
    case DeviceStatus::Ok:
      return "ok";
    case DeviceStatus::NotFound:
      return "not found";
    case DeviceStatus::Lost:
      return "lost";
    case DeviceStatus::Error:
      return "error";
    case DeviceStatus::Closed:
      return "closed";
  }
  return "unknown";
}

NullDevice::NullDevice() { info_.name = "null"; }

DeviceStatus NullDevice::read(DeviceState& state) noexcept {
  state = DeviceState{};
  return DeviceStatus::Ok;
}

}  // namespace haptic
