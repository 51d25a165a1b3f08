#pragma once
// GodObject: point contact with the triangle meshes by a proxy that stays on the surface (Zilles and
// Salisbury 1995; paper 2.1, "a spring between the interaction point and the nearest surface point").
// Each step the proxy moves toward the device point along a segment cast against every fragment,
// stops at the first front-facing hit, and slides along up to three constraint planes. It never
// crosses a surface it approaches from outside, so it cannot fall through thin bone, however fast
// the device moves; it may leave a fragment it finds itself inside (a fragment moved onto it).
// The force on the device is stiffness * (proxy - device point).

#include "haptic/collision_model.h"

namespace haptic {

struct GodObjectParams {
  double stiffness = 0.8;  // [N/mm], clamped to the device's maxStiffness when rendered
  double skin = 1e-3;      // [mm] the proxy rests this far above the surface
};

class GodObject {
 public:
  explicit GodObject(GodObjectParams params = {}) : params_(params) {}

  // One servo step. device [mm, world]; fragments: what can be touched (the tree of each model's
  // geometry is used). Returns the force [N] on the device at the nominal stiffness. No allocation.
  Vec3 update(const Vec3& device, const PosedModel* fragments, size_t n) noexcept;
  void reset(const Vec3& at) noexcept;  // put the proxy at a free point (no contact)

  const Vec3& proxy() const { return proxy_; }  // [mm] world
  bool inContact() const { return contact_; }
  engine::FragmentId contactFragment() const { return contactId_; }
  const Vec3& contactNormal() const { return normal_; }  // unit, world, outward at the proxy
  const GodObjectParams& params() const { return params_; }

 private:
  GodObjectParams params_;
  Vec3 proxy_{0.0};
  bool initialised_ = false;
  bool contact_ = false;
  engine::FragmentId contactId_ = 0;
  Vec3 proxyLocal_{0.0};  // the proxy in the contacted fragment's frame, so it moves with it
  Vec3 normal_{0.0};
};

}  // namespace haptic
