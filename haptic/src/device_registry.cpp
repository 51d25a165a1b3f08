#include "haptic/device_registry.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "haptic/mouse_device.h"
#include "haptic/null_device.h"
#include "haptic/plugin_device.h"
#include "haptic/spacemouse.h"

namespace haptic {

std::vector<std::string> deviceNames() { return {"null", "mouse", "spacemouse", "touch", "falcon"}; }

bool isDeviceName(const std::string& name) {
  const std::vector<std::string> names = deviceNames();
  if (std::find(names.begin(), names.end(), name) != names.end()) return true;
  return name.rfind(kPluginPrefix, 0) == 0 && name.size() > std::strlen(kPluginPrefix);
}

OpenedDevice openDevice(const std::string& name) {
  OpenedDevice out;
  auto fallBack = [&](DeviceStatus status, std::string message) {
    out.device = std::make_unique<NullDevice>();
    out.status = status;
    out.message = std::move(message);
    return std::move(out);
  };
  if (name == "null") {
    out.device = std::make_unique<NullDevice>();
    out.message = out.device->message();
    return out;
  }
  if (name == "mouse") {
    out.device = std::make_unique<MouseProxyDevice>();
    out.message = "mouse proxy";
    return out;
  }
  if (name == "spacemouse") {
    auto device = std::make_unique<SpaceMouseDevice>();
    out.status = device->open();
    out.message = device->message();
    // The reader thread keeps looking for it: a SpaceMouse plugged in later is picked up.
    out.device = std::move(device);
    return out;
  }
  if (name.rfind(kPluginPrefix, 0) == 0) {
    const char* config = std::getenv("SKULLCUT_PLUGIN_CONFIG");
    auto device = std::make_unique<PluginDevice>(name.substr(std::strlen(kPluginPrefix)), config ? config : "");
    const DeviceStatus status = device->open();
    if (status != DeviceStatus::Ok) return fallBack(status, device->message());  // unloaded again
    out.message = device->message();
    out.device = std::move(device);
    return out;
  }
  if (name == "touch")
    return fallBack(DeviceStatus::NotFound,
                    "3D Systems Touch: this build has no OpenHaptics backend (build the plugin "
                    "haptic/plugins/openhaptics_touch.c and use --device plugin:PATH.so)");
  if (name == "falcon")
    return fallBack(DeviceStatus::NotFound,
                    "Novint Falcon: this build has no libnifalcon backend (write a device plugin for it, "
                    "docs/haptics.md, and use --device plugin:PATH.so)");
  return fallBack(DeviceStatus::NotFound,
                  "unknown device '" + name + "' (null, mouse, spacemouse, touch, falcon, plugin:PATH.so)");
}

}  // namespace haptic
