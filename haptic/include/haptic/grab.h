#pragma once
// Grab: the "grab and move" interface of paper 2.1. Grabbing at a contact point makes the fragment
// follow the device so that the initial contact state is kept:
//   fragmentPose(t) = devicePose(t) * inverse(devicePoseAtGrab) * fragmentPoseAtGrab
// so the contact point, fixed on the fragment, stays fixed in the device's frame. The haptic layer
// only outputs this requested pose; the app applies it to the scene.

#include "engine/scene_snapshot.h"

namespace haptic {

using engine::Pose;
using engine::Vec3;

class Grab {
 public:
  // devicePose [mm, world]: the device's frame at the moment of the grab (translation: its point);
  // contactPoint [mm, world]: where the fragment was touched.
  void begin(engine::FragmentId fragment, const Pose& fragmentPose, const Pose& devicePose, const Vec3& contactPoint);
  void end() { active_ = false; }
  bool active() const { return active_; }
  engine::FragmentId fragment() const { return fragment_; }

  Pose requestedPose(const Pose& devicePose) const { return devicePose * deviceInverseAtGrab_ * fragmentPoseAtGrab_; }
  const Vec3& contactLocal() const { return contactLocal_; }  // [mm] the contact point, fragment frame
  const Pose& fragmentPoseAtGrab() const { return fragmentPoseAtGrab_; }

 private:
  bool active_ = false;
  engine::FragmentId fragment_ = 0;
  Pose fragmentPoseAtGrab_, deviceInverseAtGrab_;
  Vec3 contactLocal_{0.0};
};

}  // namespace haptic
