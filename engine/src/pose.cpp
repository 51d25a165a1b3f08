#include "engine/pose.h"

#include <glm/gtc/matrix_transform.hpp>

namespace engine {

Pose Pose::inverse() const {
  const glm::dquat inv = glm::conjugate(rotation);
  return Pose{inv, -(inv * translation)};
}

Pose Pose::operator*(const Pose& b) const {
  return Pose{glm::normalize(rotation * b.rotation), rotation * b.translation + translation};
}

glm::dmat4 Pose::matrix() const {
  glm::dmat4 m = glm::mat4_cast(rotation);
  m[3] = glm::dvec4(translation, 1.0);
  return m;
}

Pose Pose::rotationAbout(const Vec3& centre, const Vec3& axis, double angleDeg) {
  const glm::dquat q = glm::angleAxis(glm::radians(angleDeg), glm::normalize(axis));
  return Pose{q, centre - q * centre};
}

TriMesh transformed(const TriMesh& mesh, const Pose& pose) {
  TriMesh out = mesh;
  if (pose.isIdentity()) return out;
  for (Vec3& p : out.positions) p = pose.apply(p);
  return out;
}

}  // namespace engine
