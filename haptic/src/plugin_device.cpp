#include "haptic/plugin_device.h"

#include <dlfcn.h>
#include <unistd.h>

#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <utility>

#include "haptic/device_plugin.h"
#include "haptic/force_limiter.h"

namespace haptic {

namespace {

// Text from a plugin or from dlerror() as one printable line of at most 200 characters.
std::string oneLine(const char* text) {
  std::string out;
  for (const char* c = text; c && *c && out.size() < 200; ++c)
    out += (*c == '\n' || *c == '\r' || *c == '\t') ? ' ' : *c;
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

DeviceStatus fromPlugin(int code) noexcept {
  if (code == SKULLCUT_DEVICE_OK) return DeviceStatus::Ok;
  return code == SKULLCUT_DEVICE_LOST ? DeviceStatus::Lost : DeviceStatus::Error;
}

// The first limit that is not finite or is negative, or nullptr when all are usable.
const char* badLimit(const SkullcutDeviceLimits& l) {
  const std::pair<const char*, double> values[] = {{"workspace_radius_mm", l.workspace_radius_mm},
                                                   {"max_force_n", l.max_force_n},
                                                   {"max_stiffness_n_per_mm", l.max_stiffness_n_per_mm},
                                                   {"max_damping_n_s_per_mm", l.max_damping_n_s_per_mm},
                                                   {"max_torque_n_mm", l.max_torque_n_mm}};
  for (const auto& [name, v] : values)
    if (!std::isfinite(v) || v < 0.0) return name;
  if (l.dof != 3 && l.dof != 6) return "dof";
  if (l.n_buttons > 32) return "n_buttons";
  return nullptr;
}

}  // namespace

PluginDevice::PluginDevice(std::string path, std::string config) : path_(std::move(path)), config_(std::move(config)) {
  const size_t slash = path_.find_last_of('/');
  info_.name = "plugin " + (slash == std::string::npos ? path_ : path_.substr(slash + 1));
}

PluginDevice::~PluginDevice() {
  close();
  if (library_) dlclose(library_);
}

DeviceStatus PluginDevice::refuse(DeviceStatus status, const std::string& why) {
  message_ = "plugin " + path_ + ": " + why;
  plugin_ = nullptr;
  if (library_) dlclose(library_);
  library_ = nullptr;
  return status;
}

DeviceStatus PluginDevice::open() {
  if (handle_) return DeviceStatus::Ok;
  if (library_) dlclose(library_);  // a second open() after a close(): load afresh
  library_ = dlopen(path_.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!library_) {
    const bool missing = path_.find('/') != std::string::npos && access(path_.c_str(), F_OK) != 0;
    return refuse(missing ? DeviceStatus::NotFound : DeviceStatus::Error,
                  "cannot load it (" + oneLine(dlerror()) + ")");
  }
  auto entry = reinterpret_cast<SkullcutDevicePluginEntry>(dlsym(library_, SKULLCUT_DEVICE_PLUGIN_ENTRY));
  if (!entry)
    return refuse(DeviceStatus::Error, "no " SKULLCUT_DEVICE_PLUGIN_ENTRY "() in it: not a skullcut device plugin");
  plugin_ = entry();
  if (!plugin_) return refuse(DeviceStatus::Error, SKULLCUT_DEVICE_PLUGIN_ENTRY "() returned no call table");
  if (plugin_->version != SKULLCUT_DEVICE_PLUGIN_VERSION)
    return refuse(DeviceStatus::Error, "built for plugin interface version " + std::to_string(plugin_->version) +
                                           ", this skullcut speaks version " +
                                           std::to_string(SKULLCUT_DEVICE_PLUGIN_VERSION) +
                                           " (rebuild it against this haptic/device_plugin.h)");
  if (plugin_->struct_size < sizeof(SkullcutDevicePlugin) || !plugin_->open || !plugin_->read || !plugin_->write ||
      !plugin_->close)
    return refuse(DeviceStatus::Error, "its call table is incomplete (open, read, write and close are all needed)");
  const std::string name = oneLine(plugin_->name);
  SkullcutDeviceLimits limits{};
  char error[256] = {};
  handle_ = plugin_->open(config_.c_str(), &limits, error, sizeof(error));
  error[sizeof(error) - 1] = '\0';
  if (!handle_)
    return refuse(DeviceStatus::NotFound,
                  (name.empty() ? "" : name + ": ") +
                      (error[0] ? oneLine(error) : std::string("open() refused, no reason given")));
  if (const char* bad = badLimit(limits)) {
    plugin_->close(handle_);
    handle_ = nullptr;
    return refuse(DeviceStatus::Error, "reports a limit skullcut cannot use (" + std::string(bad) +
                                           " not finite, negative or out of range)");
  }
  if (!name.empty()) info_.name = name;
  const bool force = limits.renders_force != 0 && limits.max_force_n > 0.0;
  info_.workspaceRadius = limits.workspace_radius_mm;
  info_.maxForce = force ? limits.max_force_n : 0.0;
  info_.maxStiffness = force ? limits.max_stiffness_n_per_mm : 0.0;
  info_.maxDamping = force ? limits.max_damping_n_s_per_mm : 0.0;
  info_.maxTorque = force ? limits.max_torque_n_mm : 0.0;
  info_.nButtons = limits.n_buttons;
  info_.dof = limits.dof;
  lastReadFailed_ = true;
  message_ = "plugin " + describeLimits(info_);
  return DeviceStatus::Ok;
}

void PluginDevice::close() {
  if (!handle_) return;
  plugin_->close(handle_);
  handle_ = nullptr;
}

DeviceStatus PluginDevice::read(DeviceState& state) noexcept {
  if (!handle_) {
    lastReadFailed_ = true;
    return DeviceStatus::Closed;
  }
  SkullcutDeviceState s{};
  s.orientation_wxyz[0] = 1.0;
  DeviceStatus status = fromPlugin(plugin_->read(handle_, &s));
  const glm::dquat q(s.orientation_wxyz[0], s.orientation_wxyz[1], s.orientation_wxyz[2], s.orientation_wxyz[3]);
  const double norm = glm::length(q);
  if (status == DeviceStatus::Ok) {
    const Vec3 p(s.position_mm[0], s.position_mm[1], s.position_mm[2]);
    // NaN fails both comparisons; a quaternion far from unit length is no rotation either.
    if (!isFinite(p) || !(norm > 0.5 && norm < 2.0)) {
      nonFiniteReads_.fetch_add(1, std::memory_order_relaxed);
      status = DeviceStatus::Error;
    } else {
      state.pose.translation = p;
    }
  }
  if (status != DeviceStatus::Ok) {
    lastReadFailed_ = true;
    failedReads_.fetch_add(1, std::memory_order_relaxed);
    return status;
  }
  lastReadFailed_ = false;
  state.pose.rotation = info_.dof == 6 ? q / norm : glm::dquat(1.0, 0.0, 0.0, 0.0);
  state.buttons = info_.nButtons >= 32 ? s.buttons : s.buttons & ((uint32_t(1) << info_.nButtons) - 1);
  return DeviceStatus::Ok;
}

DeviceStatus PluginDevice::write(const Vec3& force, const Vec3& torque) noexcept {
  if (!handle_) return DeviceStatus::Closed;
  Vec3 f(0.0), t(0.0);
  if (!lastReadFailed_) {  // clamped again here: what crosses to the arm is within its limits whatever the caller
    f = clampLength(force, info_.maxForce);
    t = clampLength(torque, info_.maxTorque);
  }
  const double fv[3] = {f.x, f.y, f.z}, tv[3] = {t.x, t.y, t.z};
  const DeviceStatus status = fromPlugin(plugin_->write(handle_, fv, tv));
  if (status != DeviceStatus::Ok) failedWrites_.fetch_add(1, std::memory_order_relaxed);
  return status;
}

}  // namespace haptic
