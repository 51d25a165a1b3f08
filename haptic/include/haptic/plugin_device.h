#pragma once
// PluginDevice: a lab's own arm behind the C interface of device_plugin.h, loaded with dlopen. open()
// loads the library, checks its entry and version, opens the arm and turns its limits into DeviceInfo,
// so the servo loop's ForceLimiter clamps to them. Anything wrong (no file, not a plugin, another
// version, the plugin's open() refused, limits not finite or negative) unloads it again and leaves the
// device closed, with a one-line reason in message(); nothing throws.
// On the servo thread read() and write() add no lock and no allocation to the plugin's calls. A read
// that fails or returns NaN or infinity keeps the last good state, and that period's write() sends
// zero force and torque (a pose the arm could not give makes any force a guess), so a failing arm is
// at zero force within one period; the servo loop's limiter then ramps back up once reads are good.
// close() calls the plugin's close() once; nothing reaches the plugin after it. The library is
// unloaded by the destructor.

#include <atomic>
#include <cstdint>
#include <string>

#include "haptic/device.h"

struct SkullcutDevicePlugin;

namespace haptic {

class PluginDevice final : public Device {
 public:
  // path: the shared library (a name without '/' is looked up as dlopen does); config: given to the
  // plugin's open(). Loads nothing yet.
  explicit PluginDevice(std::string path, std::string config = {});
  ~PluginDevice() override;
  PluginDevice(const PluginDevice&) = delete;
  PluginDevice& operator=(const PluginDevice&) = delete;

  const DeviceInfo& info() const override { return info_; }
  // NotFound: the library or the arm is not there; Error: not a plugin, another version, bad limits.
  DeviceStatus open() override;
  DeviceStatus read(DeviceState& state) noexcept override;
  DeviceStatus write(const Vec3& force, const Vec3& torque) noexcept override;
  // After the servo loop has stopped. Idempotent.
  void close() override;
  std::string message() const override { return message_; }

  bool isOpen() const { return handle_ != nullptr; }
  // Any thread: reads that failed or were not finite, and writes the plugin refused.
  uint64_t failedReads() const { return failedReads_.load(std::memory_order_relaxed); }
  uint64_t nonFiniteReads() const { return nonFiniteReads_.load(std::memory_order_relaxed); }
  uint64_t failedWrites() const { return failedWrites_.load(std::memory_order_relaxed); }

 private:
  DeviceStatus refuse(DeviceStatus status, const std::string& why);

  std::string path_, config_;
  void* library_ = nullptr;  // dlopen handle
  const SkullcutDevicePlugin* plugin_ = nullptr;
  void* handle_ = nullptr;  // the plugin's, between open() and close()
  DeviceInfo info_;
  std::string message_;
  bool lastReadFailed_ = true;  // servo thread: zero force until a read succeeds
  std::atomic<uint64_t> failedReads_{0}, nonFiniteReads_{0}, failedWrites_{0};
};

}  // namespace haptic
