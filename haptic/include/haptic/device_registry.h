#pragma once
// Devices by name, for the app's --device option and its device menu:
//   null        NullDevice
//   mouse       MouseProxyDevice (the app feeds it)
//   spacemouse  SpaceMouseDevice (hidapi)
//   touch       3D Systems Touch / Phantom Omni (OpenHaptics HD API)   } not built: the place where a
//   falcon      Novint Falcon (libnifalcon)                            } force-feedback backend plugs in
// A force-feedback backend is one more Device: open() starts the vendor's scheduler or opens the
// USB device, read() returns its stylus pose [mm] and buttons, write() sends force [N] (and torque
// [N*mm] on 6-DOF output arms), and info() gives the vendor's maxForce, maxStiffness and workspace.
// Add it here behind a SKULLCUT_WITH_OPENHAPTICS / SKULLCUT_WITH_NIFALCON option.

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
std::vector<std::string> deviceNames();

}  // namespace haptic
