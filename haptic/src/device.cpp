#include "haptic/device.h"

#include <cstdio>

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

std::string describeLimits(const DeviceInfo& info) {
  char line[256];
  if (info.maxForce > 0.0) {
    std::snprintf(line, sizeof(line), "%s: %.2g N, %.2f N/mm, %.2g N*s/mm, workspace %.0f mm, %u-DOF in, %s",
                  info.name.c_str(), info.maxForce, info.maxStiffness, info.maxDamping, info.workspaceRadius,
                  unsigned(info.dof), info.maxTorque > 0.0 ? "force and torque out" : "force out");
  } else {
    std::snprintf(line, sizeof(line), "%s: renders no force, workspace %.0f mm, %u-DOF in", info.name.c_str(),
                  info.workspaceRadius, unsigned(info.dof));
  }
  return line;
}

NullDevice::NullDevice() { info_.name = "null"; }

DeviceStatus NullDevice::read(DeviceState& state) noexcept {
  state = DeviceState{};
  return DeviceStatus::Ok;
}

}  // namespace haptic
