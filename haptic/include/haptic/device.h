#pragma once
// Device: the interface every haptic or 6-DOF input backend implements (CHAI3D-like).
//   in   a six-degree-of-freedom pose [mm] and a button bitmask, read once per servo period
//   out  a force [N] and a torque [N*mm], written once per servo period
// Each device states its limits in DeviceInfo; the servo loop clamps to them (force_limiter.h).
// Backends: NullDevice (null_device.h), ScriptedDevice (scripted_device.h), MouseProxyDevice
// (mouse_device.h), SpaceMouseDevice (spacemouse.h), and a lab's force-feedback arm as a plugin
// (plugin_device.h, device_plugin.h), by name through device_registry.h.

#include <cstdint>
#include <string>

#include "engine/pose.h"

namespace haptic {

using engine::Pose;
using engine::Vec3;

enum class DeviceStatus : uint8_t {
  Ok,
  NotFound,  // nothing of that kind is plugged in (open() only)
  Lost,      // was there and is gone (unplugged, stopped answering); may come back
  Error,     // answered with an error this period
  Closed,    // close() was called or open() never succeeded
};
const char* toString(DeviceStatus status);

// What a device can do. A device that renders no force has maxForce 0 and the servo loop still
// computes and reports every force.
struct DeviceInfo {
  std::string name = "unnamed";
  double workspaceRadius = 100.0;  // [mm] reach around the device origin
  double maxForce = 0.0;           // [N] largest force it can render continuously
  double maxStiffness = 0.0;       // [N/mm] largest spring it renders stably at 1 kHz
  double maxDamping = 0.0;         // [N*s/mm] largest viscosity it renders stably at 1 kHz
  double maxTorque = 0.0;          // [N*mm]; 0 for 3-DOF output (Touch, Falcon)
  uint32_t nButtons = 0;
  uint32_t dof = 6;                 // degrees of freedom sensed: 3 (position) or 6 (and orientation)
  bool velocityControlled = false;  // the pose is integrated from a velocity (SpaceMouse), not measured
};

struct DeviceState {
  Pose pose;             // [mm] in the device frame; rotation is the stylus or cap orientation
  uint32_t buttons = 0;  // bit i set while button i is held
};

class Device {
 public:
  virtual ~Device() = default;
  virtual const DeviceInfo& info() const = 0;
  // Before the servo loop starts (may allocate, may take time). NotFound when no such device.
  virtual DeviceStatus open() = 0;
  // Servo thread, once a period: the latest pose and buttons. Never blocks, allocates or throws.
  // On a status other than Ok, state keeps its previous value.
  virtual DeviceStatus read(DeviceState& state) noexcept = 0;
  // Servo thread, once a period: force [N] and torque [N*mm] in the device frame, already clamped
  // and finite. Never blocks, allocates or throws.
  virtual DeviceStatus write(const Vec3& force, const Vec3& torque) noexcept = 0;
  virtual void close() {}
  // A line for the app's status bar ("no SpaceMouse found"); not for the servo thread.
  virtual std::string message() const { return {}; }
};

// "simulated Touch: 3.3 N, 1.00 N/mm, 0.005 N*s/mm, workspace 80 mm, 6-DOF in, force out": the
// name and the limits the servo loop clamps to, one line for the app.
std::string describeLimits(const DeviceInfo& info);

}  // namespace haptic
