#pragma once
// SpaceMouse: 3Dconnexion 6-DOF caps through hidapi, as a velocity-controlled Device.
// The HID input reports (byte 0 is the report id):
//   id 1, 7 bytes    translation x, y, z as int16 little endian (older devices)
//   id 1, 13 bytes   translation x, y, z then rotation rx, ry, rz (newer devices: one report)
//   id 2, 7 bytes    rotation rx, ry, rz
//   id 3, 2+ bytes   buttons, a little-endian bitmask (bit i: button i)
// HID axes: x right, y toward the user, z down (counts, about +-350 at full deflection). The device
// frame here is x right, y up, z toward the user, so (x, y, z) = (hx, -hz, hy), the same for rotation.
// A reader thread owns the hidapi handle, integrates the cap's deflection into a pose, survives unplug
// (read() answers Lost and the pose holds) and replug (re-enumerates every replugInterval).

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "haptic/device.h"
#include "haptic/seqlock.h"

namespace haptic {

constexpr uint16_t kVendor3dconnexion = 0x256f;
constexpr uint16_t kVendorLogitech = 0x046d;  // the older 3Dconnexion devices
// Whether vendor:product is a known 3Dconnexion 6-DOF device.
bool isSpaceMouse(uint16_t vendor, uint16_t product) noexcept;

struct SpaceMouseAxes {
  int16_t translation[3] = {0, 0, 0};  // HID counts
  int16_t rotation[3] = {0, 0, 0};
  uint32_t buttons = 0;
};

enum class SpaceMouseReport : uint8_t { Unknown, Translation, Rotation, Motion, Buttons };
// Parses one input report into axes; only the fields the report carries change. Unknown (axes left
// alone) for another report id or a report too short for its id.
SpaceMouseReport parseSpaceMouseReport(const uint8_t* report, size_t size, SpaceMouseAxes& axes) noexcept;

struct SpaceMouseParams {
  double translationSpeed = 0.5;  // [mm/s] per count: 175 mm/s at full deflection
  double rotationSpeed = 0.2;     // [deg/s] per count: 70 deg/s at full deflection
  int deadband = 10;              // [counts] smaller deflections are taken as zero
  double replugInterval = 1.0;    // [s] between enumerations while no device is connected
};

// Velocity control: the pose moves at the speed the deflection gives, in the device frame.
class SpaceMouseMotion {
 public:
  explicit SpaceMouseMotion(SpaceMouseParams params = {}) : params_(params) {}
  void integrate(const SpaceMouseAxes& axes, double dt) noexcept;  // dt [s]
  const Pose& pose() const { return pose_; }
  void reset(const Pose& pose = {}) { pose_ = pose; }
  Vec3 linearVelocity(const SpaceMouseAxes& axes) const noexcept;   // [mm/s], device frame
  Vec3 angularVelocity(const SpaceMouseAxes& axes) const noexcept;  // [deg/s], device frame

 private:
  SpaceMouseParams params_;
  Pose pose_;
};

// The HID calls SpaceMouseDevice makes (hidapi by default), so that a test can stand in for a device
// that is plugged in, unplugged and plugged in again. Called from the device's reader thread only.
class HidBackend {
 public:
  virtual ~HidBackend() = default;
  virtual bool init() = 0;
  virtual void exit() = 0;
  // The path of the first known SpaceMouse plugged in (isSpaceMouse), or "" when none; product: its name.
  virtual std::string find(std::string& product) = 0;
  virtual void* open(const std::string& path) = 0;  // null when it cannot be opened
  // Bytes read into buffer (report id first), 0 when nothing came within timeoutMs, -1 when the device is gone.
  virtual int read(void* handle, uint8_t* buffer, size_t size, int timeoutMs) = 0;
  virtual void close(void* handle) = 0;
};
std::unique_ptr<HidBackend> hidapiBackend();

class SpaceMouseDevice final : public Device {
 public:
  explicit SpaceMouseDevice(SpaceMouseParams params = {}, std::unique_ptr<HidBackend> backend = hidapiBackend());
  ~SpaceMouseDevice() override;

  const DeviceInfo& info() const override { return info_; }
  // Starts the reader thread. Ok when a SpaceMouse answered, NotFound ("no SpaceMouse found")
  // otherwise; in both cases the thread keeps looking, so one plugged in later is picked up.
  DeviceStatus open() override;
  DeviceStatus read(DeviceState& state) noexcept override;
  DeviceStatus write(const Vec3&, const Vec3&) noexcept override { return DeviceStatus::Ok; }
  void close() override;
  std::string message() const override;

 private:
  void run();
  bool connect();
  void setMessage(std::string text);

  SpaceMouseParams params_;
  std::unique_ptr<HidBackend> hid_;
  DeviceInfo info_;
  Seqlocked<Pose> pose_;
  std::atomic<uint32_t> buttons_{0};
  std::atomic<DeviceStatus> status_{DeviceStatus::Closed};
  std::atomic<bool> stop_{false};
  std::thread thread_;
  void* handle_ = nullptr;  // the backend's handle, reader thread only (and open() before it starts)
  bool hidInitialised_ = false;
  mutable std::mutex messageMutex_;
  std::string message_;
};

}  // namespace haptic
