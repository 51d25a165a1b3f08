#pragma once
// Blade: the blade tool of paper 3.1. While the blade tip is inside bone, a viscosity-like force
// opposes its velocity, F = -b v (b [N*s/mm], v [mm/s] low-pass filtered); the tip's path over the
// surface (the nearest surface points while the tip is inside or within pathBand of the surface,
// pathSpacing apart) is recorded for the contour cut, which the app hands to cut/ as a plain polyline.
// Inside is decided by the distance grid and, near the surface, by the exact signed distance.

#include "haptic/collision_model.h"

namespace haptic {

struct BladeParams {
  double viscosity = 0.004;             // [N*s/mm] b; clamped to the device's maxDamping when rendered
  Vec3 tipOffset{0.0};                  // [mm] the tip in the device's frame (0: the device point)
  double pathBand = 1.0;                // [mm] the path is recorded while the tip is within this of the surface
  double pathSpacing = 0.25;            // [mm] between recorded path points
  double velocityTimeConstant = 0.004;  // [s] of the velocity's low-pass filter
};

class Blade {
 public:
  explicit Blade(BladeParams params = {}) : params_(params) {}

  struct Step {
    Vec3 force{0.0};                  // [N] at the nominal viscosity, world
    Vec3 velocity{0.0};               // [mm/s] filtered tip velocity
    bool inside = false;              // the tip is inside a fragment
    bool record = false;              // pathPoint is a new point of the path
    Vec3 pathPoint{0.0};              // [mm] world, on the surface
    engine::FragmentId fragment = 0;  // the fragment being cut
  };
  // tip [mm, world]; dt [s]. No allocation.
  Step update(const Vec3& tip, double dt, const PosedModel* fragments, size_t n) noexcept;
  void reset() noexcept;
  const BladeParams& params() const { return params_; }

 private:
  BladeParams params_;
  bool started_ = false;
  Vec3 lastTip_{0.0}, velocity_{0.0}, lastRecorded_{1e300};
  static constexpr size_t kMaxTargets = 32;  // fragments looked at; more are ignored
  CollisionModel::WarmStart warm_[kMaxTargets];
  const CollisionModel* warmOwner_[kMaxTargets] = {};
};

}  // namespace haptic
