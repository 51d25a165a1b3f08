#include "device_panel.h"

#include <cstdio>

#include "haptic/device_registry.h"

namespace app {

DevicePanelLines devicePanelLines(const std::string& deviceName, const haptic::DeviceInfo& info) {
  const bool plugin = deviceName.rfind(haptic::kPluginPrefix, 0) == 0;
  DevicePanelLines out{plugin ? info.name : deviceName, {}};
  char line[160];
  if (info.maxForce > 0.0) {
    std::snprintf(line, sizeof(line), "%s%.2g N%s, %.2f N/mm, %.0f mm, %u-DOF", plugin ? "plugin: " : "max ",
                  info.maxForce,
                  info.maxTorque > 0.0 ? (", " + std::to_string(int(info.maxTorque)) + " N*mm").c_str() : "",
                  info.maxStiffness, info.workspaceRadius, unsigned(info.dof));
  } else {
    std::snprintf(line, sizeof(line), "%srenders no force", plugin ? "plugin: " : "");
  }
  out.limits = line;
  return out;
}

}  // namespace app
