#pragma once
// Devices by name, for the app's --device option and its device menu:
//   null        NullDevice
//   mouse       MouseProxyDevice (the app feeds it)
//   spacemouse  SpaceMouseDevice (hidapi)
//   touch       3D Systems Touch / Phantom Omni (OpenHaptics HD API)   } not built in: their SDKs are not
//   falcon      Novint Falcon (libnifalcon)                            } in Debian; use a plugin instead
//   plugin:PATH a lab's own arm: a shared library with the C interface of device_plugin.h, loaded by
//               PluginDevice (plugin_device.h); $SKULLCUT_PLUGIN_CONFIG is passed to its open()
// A force-feedback arm is added as a plugin (haptic/plugins/openhaptics_touch.c is the adapter for a
// Touch, docs/haptics.md explains it), so that no vendor SDK is needed to build skullcut.

#include <memory>
#include <string>
#include <vector>

#include "haptic/device.h"

namespace haptic {

struct OpenedDevice {
  std::unique_ptr<Device> device;          // never null: a NullDevice when the named one is not there
  DeviceStatus status = DeviceStatus::Ok;  // what the named device's open() answered
  std::string message;                     // one line for the status bar
};

// Opens the device called name (the list above). An unknown name, a backend not built or a device
// not plugged in gives a NullDevice with the reason in message (the app runs anyway). Not for the
// servo thread.
OpenedDevice openDevice(const std::string& name);
// The names above without plugin:PATH, for help texts and the device menu.
std::vector<std::string> deviceNames();
// Whether openDevice() knows name: one of deviceNames(), or "plugin:" and a path.
bool isDeviceName(const std::string& name);
constexpr const char* kPluginPrefix = "plugin:";

}  // namespace haptic
