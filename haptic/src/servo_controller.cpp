#include "haptic/servo_controller.h"

#include <cmath>
#include <glm/geometric.hpp>

namespace haptic {

const char* toString(ServoStatus status) {
  switch (status) {
    case ServoStatus::Ok:
      return "ok";
    case ServoStatus::NoDevice:
      return "no device";
    case ServoStatus::DeviceError:
      return "device error";
    case ServoStatus::Overrun:
      return "overrun";
    case ServoStatus::NonFinite:
      return "non-finite force";
    case ServoStatus::ModelPending:
      return "collision model pending";
  }
  return "unknown";
}

ServoController::ServoController(Device& device, const engine::SnapshotChannel& channel, ModelCache& models,
                                 ServoConfig config)
    : device_(device),
      channel_(channel),
      models_(models),
      config_(config),
      limiter_(device.info(), config.limiter),
      godObject_(config.contact),
      collision_(config.collision, kMaxFragments),
      blade_(config.blade),
      bladePath_(config.bladePathCapacity) {}

void ServoController::refreshScene() noexcept {
  const uint64_t v = channel_.version(), tv = models_.version();
  if (v == snapshotVersion_ && tv == tableVersion_) return;
  if (v != snapshotVersion_) {
    std::shared_ptr<const engine::SceneSnapshot> s = channel_.acquire();
    if (snapshot_) (void)models_.retire(std::move(snapshot_));
    snapshot_ = std::move(s);
    snapshotVersion_ = v;
  }
  if (tv != tableVersion_) {
    std::shared_ptr<const ModelTable> t = models_.table();
    if (table_) (void)models_.retire(std::move(table_));
    table_ = std::move(t);
    tableVersion_ = tv;
  }
  nFragments_ = 0;
  if (!snapshot_) return;
  for (const engine::FragmentState& f : snapshot_->fragments) {
    if (!f.visible || !f.geometry) continue;
    if (nFragments_ == kMaxFragments) break;
    fragments_[nFragments_++] = {table_ ? table_->find(f.geometry.get()) : nullptr, f.geometry.get(), f.pose, f.id};
  }
}

ServoStatus ServoController::tick(double dt, bool overrun) noexcept {
  ++tick_;
  if (!std::isfinite(dt) || dt < 0.0) dt = 0.0;
  const DeviceStatus readStatus = device_.read(state_);
  refreshScene();
  Pose scaled = state_.pose;
  scaled.translation *= config_.workspaceScale;
  const Pose devicePose = config_.deviceToWorld * scaled;
  const Vec3 point = devicePose.translation;
  const ToolMode mode = mode_.load(std::memory_order_relaxed);
  if (mode != lastMode_) {
    grab_.end();
    blade_.reset();
    godObject_.reset(point);
    lastMode_ = mode;
  }
  const bool pressed = (state_.buttons & config_.grabButtons) != 0;
  const bool wasPressed = (lastButtons_ & config_.grabButtons) != 0;
  lastButtons_ = state_.buttons;

  ServoOutput out;
  ServoStatus status = ServoStatus::Ok;
  Vec3 force(0.0), torque(0.0);
  double stiffness = 0.0, damping = 0.0;  // nominal [N/mm] and [N*s/mm] of what was computed
  if (mode == ToolMode::Touch) {
    if (grab_.active() && !pressed) {
      // Released: the proxy comes back at the contact point, which moved with the fragment.
      godObject_.reset(grab_.requestedPose(devicePose).apply(grab_.contactLocal()));
      grab_.end();
    }
    if (grab_.active()) {
      const Pose requested = grab_.requestedPose(devicePose);
      const CollisionModel* moving = nullptr;
      size_t nOthers = 0;
      for (size_t i = 0; i < nFragments_; ++i) {
        if (fragments_[i].id == grab_.fragment())
          moving = fragments_[i].model;
        else
          others_[nOthers++] = fragments_[i];
      }
      if (moving) {
        const CollisionResult r = collision_.step(*moving, requested, others_, nOthers, point);
        force = r.force;
        torque = r.torque;
        stiffness = r.stiffness;
        out.collisionPoints = r.tested;
        out.nearPoints = r.nearSurface;
        out.penetratingPoints = r.penetrating;
        out.maxDepth = r.maxDepth;
        out.collisionUs = r.micros;
      } else {
        status = ServoStatus::ModelPending;
      }
      out.grabbing = true;
      out.grabbedFragment = grab_.fragment();
      out.requestedPose = requested;
    } else {
      force = godObject_.update(point, fragments_, nFragments_);
      stiffness = godObject_.params().stiffness;
      if (pressed && !wasPressed && readStatus == DeviceStatus::Ok) {
        bool found = false;
        engine::FragmentId id = 0;
        Vec3 contact(0.0);
        if (godObject_.inContact()) {
          found = true, id = godObject_.contactFragment(), contact = godObject_.proxy();
        } else {
          double nearest = config_.grabDistance;
          for (size_t i = 0; i < nFragments_; ++i) {
            const CollisionModel* m = fragments_[i].model;
            if (!m) continue;
            const Vec3 q = fragments_[i].pose.inverse().apply(point);
            const double g = m->grid().value(q);
            if (g > nearest + m->grid().errorBound()) continue;
            uint32_t warm = kNoTriangle;
            CollisionModel::SignedClosest c;
            if (m->closest(q, warm, std::abs(g) + m->grid().errorBound(), false, c) &&
                std::abs(c.distance) <= nearest) {
              nearest = std::abs(c.distance);
              found = true, id = fragments_[i].id, contact = fragments_[i].pose.apply(c.point);
            }
          }
        }
        for (size_t i = 0; found && i < nFragments_; ++i)
          if (fragments_[i].id == id) {
            grab_.begin(id, fragments_[i].pose, devicePose, contact);
            collision_.reset();
            force = Vec3(0.0), stiffness = 0.0;
            out.grabbing = true;
            out.grabbedFragment = id;
            out.requestedPose = fragments_[i].pose;
          }
      }
    }
  } else {
    const Vec3 tip = devicePose.apply(config_.blade.tipOffset);
    const Blade::Step b = blade_.update(tip, dt, fragments_, nFragments_);
    force = b.force;
    damping = config_.blade.viscosity;
    out.bladeInside = b.inside;
    if (b.record && !bladePath_.push(b.pathPoint)) ++pathDropped_;
  }

  // Limits: a spring or a viscosity stiffer than the device renders stably is scaled down to it.
  double scale = 1.0;
  if (stiffness > 0.0) scale = std::min(scale, limiter_.stiffness(stiffness) / stiffness);
  if (damping > 0.0) scale = std::min(scale, limiter_.damping(damping) / damping);
  const bool finite = isFinite(force) && isFinite(torque);
  const bool fault = overrun || readStatus != DeviceStatus::Ok || !finite;
  const ForceLimiter::Output limited = limiter_.apply(force * scale, torque * scale, dt, fault);
  const glm::dquat toDevice = glm::conjugate(config_.deviceToWorld.rotation);
  const DeviceStatus writeStatus = device_.write(toDevice * limited.force, toDevice * limited.torque);

  if (readStatus == DeviceStatus::Lost || readStatus == DeviceStatus::NotFound || readStatus == DeviceStatus::Closed)
    status = ServoStatus::NoDevice;
  else if (readStatus != DeviceStatus::Ok || writeStatus != DeviceStatus::Ok)
    status = ServoStatus::DeviceError;
  else if (overrun)
    status = ServoStatus::Overrun;
  else if (!finite)
    status = ServoStatus::NonFinite;

  out.tick = tick_;
  out.status = status;
  out.device = readStatus != DeviceStatus::Ok ? readStatus : writeStatus;
  out.mode = mode;
  out.snapshotVersion = snapshotVersion_;
  out.devicePoint = point;
  out.devicePose = devicePose;
  out.proxyPoint = mode == ToolMode::Touch && !out.grabbing ? godObject_.proxy() : point;
  out.inContact = mode == ToolMode::Touch && !out.grabbing && godObject_.inContact();
  out.contactFragment = godObject_.contactFragment();
  out.force = finite ? force : Vec3(0.0);
  out.torque = finite ? torque : Vec3(0.0);
  out.renderedForce = limited.force;
  out.renderedTorque = limited.torque;
  out.gain = limited.gain;
  out.bladePathDropped = pathDropped_;
  output_.store(out);
  return status;
}

std::vector<Vec3> ServoController::takeBladePath() {
  std::vector<Vec3> path;
  Vec3 p;
  while (bladePath_.pop(p)) path.push_back(p);
  return path;
}

}  // namespace haptic
