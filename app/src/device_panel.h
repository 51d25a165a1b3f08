#pragma once
// The Forces panel's two lines about the device the servo loop runs on: its name (a plugin by the name
// it gives itself, not by its path) and the limits the servo clamps to, short enough for the panel.

#include <string>

#include "haptic/device.h"

namespace app {

struct DevicePanelLines {
  std::string name;    // "mouse", "simulated Touch"
  std::string limits;  // "plugin: 3.3 N, 1.00 N/mm, 80 mm, 6-DOF", "renders no force"
};

// deviceName: the --device name the servo runs on (plugin:PATH for a plugin).
DevicePanelLines devicePanelLines(const std::string& deviceName, const haptic::DeviceInfo& info);

}  // namespace app
