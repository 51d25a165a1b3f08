#pragma once
// The patient's frame, in which a surgeon plans: anterior, left and superior unit axes and an origin
// (world mm). The axes are right-handed, anterior x left = superior, as ISO 8855's vehicle axes (x
// forward, y left, z up), so pitch is about the left axis, roll about the anterior axis and yaw about
// the superior axis, each right-handed (positive pitch takes the front down). By default the volume's
// LPS axes; or from landmarks: Frankfort horizontal and the midsagittal plane through N and S.

#include <string>

#include <glm/gtc/quaternion.hpp>

#include "engine/pose.h"

namespace engine {

// A plane through point with unit normal (world mm).
struct FramePlane {
  Vec3 point{0.0};
  Vec3 normal{1.0, 0.0, 0.0};
  double signedDistance(const Vec3& p) const { return glm::dot(p - point, normal); }
  bool operator==(const FramePlane&) const = default;
};

// Rotation angles in the patient's frame, degrees.
struct FrameAngles {
  double pitch = 0.0, roll = 0.0, yaw = 0.0;
};

struct PatientFrame {
  Vec3 origin{0.0};
  Vec3 anterior{0.0, -1.0, 0.0};
  Vec3 left{1.0, 0.0, 0.0};
  Vec3 superior{0.0, 0.0, 1.0};
  std::string source = "LPS";  // "LPS", or "landmarks" (Frankfort horizontal)
  bool operator==(const PatientFrame&) const = default;

  // A displacement given in the frame (mm), in the world.
  Vec3 displacement(double anteriorMm, double superiorMm, double leftMm) const {
    return anterior * anteriorMm + superior * superiorMm + left * leftMm;
  }
  // The world rotation of roll, then pitch, then yaw (about fixed axes): yaw * pitch * roll.
  glm::dquat rotation(const FrameAngles& degrees) const;
  // The angles of a world rotation in this frame (the inverse of rotation(); pitch in [-90, 90]).
  FrameAngles angles(const glm::dquat& rotation) const;

  FramePlane midsagittal() const { return {origin, left}; }  // normal to the left
  FramePlane axial() const { return {origin, superior}; }    // Frankfort horizontal when from landmarks
  FramePlane coronal() const { return {origin, anterior}; }
};

// LPS axes (anterior -y, left +x, superior +z) through origin.
PatientFrame lpsFrame(const Vec3& origin);
// Frankfort horizontal through porion left and right and orbitale left (superior its normal, pointing up
// from the ear-eye line), the midsagittal plane through N and S normal to it; origin: N taken into the
// Frankfort plane. Throws GeometryError when the points are (nearly) collinear.
PatientFrame frameFromLandmarks(const Vec3& porionLeft, const Vec3& porionRight, const Vec3& orbitaleLeft,
                                const Vec3& nasion, const Vec3& sella);

// p reflected across the plane.
Vec3 reflected(const Vec3& p, const FramePlane& plane);
// The mesh placed by pose, reflected across the world plane, with every triangle's winding reversed so a
// closed outward mesh stays outward (reflection flips orientation). Triangles keep their order.
TriMesh reflectedMesh(const TriMesh& mesh, const Pose& pose, const FramePlane& plane);

}  // namespace engine
