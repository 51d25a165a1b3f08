#include "haptic/grab.h"

namespace haptic {

void Grab::begin(engine::FragmentId fragment, const Pose& fragmentPose, const Pose& devicePose,
                 const Vec3& contactPoint) {
  active_ = true;
  fragment_ = fragment;
  fragmentPoseAtGrab_ = fragmentPose;
  deviceInverseAtGrab_ = devicePose.inverse();
  contactLocal_ = fragmentPose.inverse().apply(contactPoint);
}

}  // namespace haptic
