#pragma once
// ForceLimiter: the last stage before a device (safety). Clamps the force to the device's
// maxForce [N] and the torque to its maxTorque [N*mm], never lets NaN or infinity through, and ramps
// the output to zero over rampTime [s] while a fault is present (an overrun, a device error, a lost
// device, a non-finite input), then holds it at zero for holdTime [s] before ramping back up.
// No allocation; one instance per servo loop.

#include "haptic/device.h"

namespace haptic {

struct ForceLimiterParams {
  double rampTime = 0.05;  // [s] full force to zero (and back); 50 servo periods
  double holdTime = 0.1;   // [s] kept at zero after the last fault before ramping back up
};

class ForceLimiter {
 public:
  explicit ForceLimiter(const DeviceInfo& info, ForceLimiterParams params = {});

  struct Output {
    Vec3 force{0.0};         // [N] what may go to the device
    Vec3 torque{0.0};        // [N*mm]
    double gain = 0;         // the ramp, in [0, 1]
    bool clamped = false;    // the input exceeded a limit
    bool nonFinite = false;  // the input held NaN or infinity (the last finite input was used)
  };
  // dt [s] since the last call; fault true while the output should fall to zero.
  Output apply(const Vec3& force, const Vec3& torque, double dt, bool fault) noexcept;
  double gain() const { return gain_; }
  // Clamps a stiffness [N/mm] or a damping [N*s/mm] to what the device renders stably.
  double stiffness(double requested) const noexcept;
  double damping(double requested) const noexcept;

 private:
  double maxForce_, maxTorque_, maxStiffness_, maxDamping_;
  ForceLimiterParams params_;
  double gain_ = 0.0;          // starts at zero: the force ramps up when the loop starts
  double sinceFault_ = 1e300;  // [s] since the last fault; none yet
  Vec3 lastForce_{0.0}, lastTorque_{0.0};
};

// The vector scaled down to length at most limit (limit >= 0); a non-finite vector gives zero.
Vec3 clampLength(const Vec3& v, double limit) noexcept;
bool isFinite(const Vec3& v) noexcept;

}  // namespace haptic
