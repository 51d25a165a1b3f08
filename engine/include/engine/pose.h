#pragma once
// Pose: a rigid motion (rotation then translation) placing a fragment's mesh in the scene, in mm.
// world = rotation * local + translation. Composition reads right to left like matrices:
// (a * b).apply(p) == a.apply(b.apply(p)).

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>

#include "engine/mesh.h"

namespace engine {

struct Pose {
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};  // unit quaternion (w, x, y, z)
  Vec3 translation{0.0};                    // mm

  Vec3 apply(const Vec3& p) const { return rotation * p + translation; }
  Vec3 applyVector(const Vec3& v) const { return rotation * v; }
  Pose inverse() const;
  Pose operator*(const Pose& b) const;
  glm::dmat4 matrix() const;
  bool isIdentity() const { return *this == Pose{}; }
  bool operator==(const Pose&) const = default;

  // A rotation of angleDeg degrees about axis (any length > 0) through the point centre.
  static Pose rotationAbout(const Vec3& centre, const Vec3& axis, double angleDeg);
  static Pose translationBy(const Vec3& t) { return Pose{glm::dquat(1.0, 0.0, 0.0, 0.0), t}; }
};

// The mesh with every position moved by pose (triangles unchanged).
TriMesh transformed(const TriMesh& mesh, const Pose& pose);

}  // namespace engine
