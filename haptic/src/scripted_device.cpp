#include "haptic/scripted_device.h"

#include <glm/gtc/quaternion.hpp>
#include <stdexcept>

namespace haptic {

ScriptedDevice::ScriptedDevice(std::vector<ScriptedSample> script, DeviceInfo info, double tickSeconds,
                               size_t logCapacity)
    : script_(std::move(script)), info_(std::move(info)), tickSeconds_(tickSeconds) {
  if (script_.empty()) throw std::invalid_argument("ScriptedDevice: the script has no sample");
  if (!(tickSeconds_ > 0.0)) throw std::invalid_argument("ScriptedDevice: tickSeconds must be > 0");
  for (size_t i = 1; i < script_.size(); ++i)
    if (!(script_[i].time > script_[i - 1].time))
      throw std::invalid_argument("ScriptedDevice: sample times must increase");
  log_.reserve(logCapacity);
}

DeviceInfo ScriptedDevice::touchLikeInfo() {
  DeviceInfo info;
  info.name = "scripted";
  info.workspaceRadius = 80.0;
  info.maxForce = 3.3;
  info.maxStiffness = 1.0;
  info.maxDamping = 0.005;
  info.maxTorque = 0.0;
  info.nButtons = 2;
  return info;
}

void ScriptedDevice::failFrom(double time, DeviceStatus status) {
  failTime_ = time;
  failStatus_ = status;
}

DeviceStatus ScriptedDevice::read(DeviceState& state) noexcept {
  time_ = double(reads_) * tickSeconds_;
  ++reads_;
  if (time_ >= failTime_) return failStatus_;
  while (cursor_ + 1 < script_.size() && script_[cursor_ + 1].time <= time_) ++cursor_;
  const ScriptedSample& a = script_[cursor_];
  if (cursor_ + 1 >= script_.size() || time_ <= a.time) {
    state.pose = a.pose;
    state.buttons = a.buttons;
    return DeviceStatus::Ok;
  }
  const ScriptedSample& b = script_[cursor_ + 1];
  const double s = (time_ - a.time) / (b.time - a.time);
  state.pose.translation = a.pose.translation + s * (b.pose.translation - a.pose.translation);
  state.pose.rotation = glm::normalize(glm::slerp(a.pose.rotation, b.pose.rotation, s));
  state.buttons = a.buttons;
  return DeviceStatus::Ok;
}

DeviceStatus ScriptedDevice::write(const Vec3& force, const Vec3& torque) noexcept {
  if (log_.size() < log_.capacity()) log_.push_back({time_, force, torque});
  return DeviceStatus::Ok;
}

}  // namespace haptic
