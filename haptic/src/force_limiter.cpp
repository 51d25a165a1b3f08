#include "haptic/force_limiter.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

namespace haptic {

bool isFinite(const Vec3& v) noexcept { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

Vec3 clampLength(const Vec3& v, double limit) noexcept {
  if (!isFinite(v) || !(limit > 0.0)) return Vec3(0.0);
  const double len = glm::length(v);
  return len > limit ? v * (limit / len) : v;
}

ForceLimiter::ForceLimiter(const DeviceInfo& info, ForceLimiterParams params)
    : maxForce_(std::max(0.0, info.maxForce)),
      maxTorque_(std::max(0.0, info.maxTorque)),
      maxStiffness_(std::max(0.0, info.maxStiffness)),
      maxDamping_(std::max(0.0, info.maxDamping)),
      params_(params) {}

double ForceLimiter::stiffness(double requested) const noexcept {
  return std::isfinite(requested) ? std::clamp(requested, 0.0, maxStiffness_) : 0.0;
}

double ForceLimiter::damping(double requested) const noexcept {
  return std::isfinite(requested) ? std::clamp(requested, 0.0, maxDamping_) : 0.0;
}

ForceLimiter::Output ForceLimiter::apply(const Vec3& force, const Vec3& torque, double dt, bool fault) noexcept {
  Output out;
  if (!std::isfinite(dt) || dt < 0.0) dt = 0.0;
  dt = std::min(dt, 0.01);  // a stalled loop does not jump the ramp
  out.nonFinite = !isFinite(force) || !isFinite(torque);
  if (out.nonFinite) {
    fault = true;  // hold the last finite values and ramp them out
  } else {
    out.clamped = glm::length(force) > maxForce_ || glm::length(torque) > maxTorque_;
    lastForce_ = clampLength(force, maxForce_);
    lastTorque_ = clampLength(torque, maxTorque_);
  }
  const double step = params_.rampTime > 0.0 ? dt / params_.rampTime : 1.0;
  if (fault) {
    sinceFault_ = 0.0;
    gain_ = std::max(0.0, gain_ - step);
  } else {
    sinceFault_ += dt;
    if (sinceFault_ >= params_.holdTime || gain_ > 0.0) gain_ = std::min(1.0, gain_ + step);
  }
  out.gain = gain_;
  out.force = clampLength(lastForce_ * gain_, maxForce_);
  out.torque = clampLength(lastTorque_ * gain_, maxTorque_);
  return out;
}

}  // namespace haptic
