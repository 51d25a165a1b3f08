#include "haptic/blade.h"

#include <cmath>
#include <glm/geometric.hpp>

namespace haptic {

void Blade::reset() noexcept {
  started_ = false;
  velocity_ = Vec3(0.0);
  lastRecorded_ = Vec3(1e300);
}

Blade::Step Blade::update(const Vec3& tip, double dt, const PosedModel* fragments, size_t n) noexcept {
  Step s;
  if (!std::isfinite(tip.x + tip.y + tip.z)) return s;
  if (started_ && dt > 0.0) {
    const Vec3 raw = (tip - lastTip_) / dt;
    const double alpha = dt / (dt + params_.velocityTimeConstant);
    velocity_ += alpha * (raw - velocity_);
  }
  started_ = true;
  lastTip_ = tip;
  s.velocity = velocity_;
  double nearest = 1e300;
  for (size_t f = 0; f < n && f < kMaxTargets; ++f) {
    const CollisionModel* model = fragments[f].model;
    if (!model) continue;
    if (warmOwner_[f] != model) warmOwner_[f] = model, warm_[f] = CollisionModel::WarmStart{};
    const Vec3 q = fragments[f].pose.inverse().apply(tip);
    const DistanceGrid& grid = model->grid();
    const double g = grid.value(q);
    if (g > params_.pathBand + grid.errorBound()) {
      warm_[f] = CollisionModel::WarmStart{};
      continue;
    }
    CollisionModel::SignedClosest c;
    const double bound = g > -(grid.band() - grid.errorBound()) ? std::abs(g) + grid.errorBound() : 1e300;
    if (!model->closest(q, warm_[f], bound, true, c)) continue;
    if (std::abs(c.distance) < nearest) {
      nearest = std::abs(c.distance);
      s.fragment = fragments[f].id;
      s.pathPoint = fragments[f].pose.apply(c.point);
    }
    if (c.distance < 0.0) s.inside = true;
  }
  if (s.inside) s.force = -params_.viscosity * velocity_;
  if ((s.inside || nearest < params_.pathBand) && glm::length(s.pathPoint - lastRecorded_) >= params_.pathSpacing) {
    s.record = true;
    lastRecorded_ = s.pathPoint;
  }
  return s;
}

}  // namespace haptic
