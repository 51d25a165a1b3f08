#include "engine/patient_frame.h"

#include <algorithm>
#include <cmath>

#include <glm/mat3x3.hpp>

#include "engine/error.h"

namespace engine {

namespace {

// Columns: the frame's axes in the world, in the order x = anterior, y = left, z = superior.
glm::dmat3 axes(const PatientFrame& f) { return glm::dmat3(f.anterior, f.left, f.superior); }

Vec3 unit(const Vec3& v, const char* what) {
  const double n = glm::length(v);
  if (!(n > 1e-9)) throw GeometryError(std::string("the frame's landmarks are collinear: no ") + what);
  return v / n;
}

}  // namespace

glm::dquat PatientFrame::rotation(const FrameAngles& d) const {
  const glm::dquat yaw = glm::angleAxis(glm::radians(d.yaw), superior);
  const glm::dquat pitch = glm::angleAxis(glm::radians(d.pitch), left);
  const glm::dquat roll = glm::angleAxis(glm::radians(d.roll), anterior);
  return glm::normalize(yaw * pitch * roll);
}

FrameAngles PatientFrame::angles(const glm::dquat& q) const {
  // In frame coordinates R = Rz(yaw) Ry(pitch) Rx(roll); glm matrices are indexed [column][row].
  const glm::dmat3 b = axes(*this);
  const glm::dmat3 r = glm::transpose(b) * glm::mat3_cast(q) * b;
  FrameAngles out;
  out.pitch = glm::degrees(std::asin(std::clamp(-r[0][2], -1.0, 1.0)));
  out.roll = glm::degrees(std::atan2(r[1][2], r[2][2]));
  out.yaw = glm::degrees(std::atan2(r[0][1], r[0][0]));
  return out;
}

PatientFrame lpsFrame(const Vec3& origin) {
  PatientFrame f;
  f.origin = origin;
  return f;
}

PatientFrame frameFromLandmarks(const Vec3& porionLeft, const Vec3& porionRight, const Vec3& orbitaleLeft,
                                const Vec3& nasion, const Vec3& sella) {
  PatientFrame f;
  f.source = "landmarks";
  // anterior x left = superior, with the ear-eye line forwards and the ear-to-ear line to the left.
  f.superior = unit(glm::cross(orbitaleLeft - porionLeft, porionLeft - porionRight), "Frankfort plane");
  f.left = unit(glm::cross(f.superior, nasion - sella), "midsagittal plane");
  f.anterior = glm::cross(f.left, f.superior);
  f.origin = nasion - f.superior * glm::dot(nasion - porionLeft, f.superior);
  return f;
}

Vec3 reflected(const Vec3& p, const FramePlane& plane) {
  return p - plane.normal * (2.0 * glm::dot(p - plane.point, plane.normal));
}

TriMesh reflectedMesh(const TriMesh& mesh, const Pose& pose, const FramePlane& plane) {
  TriMesh out;
  out.positions.reserve(mesh.positions.size());
  for (const Vec3& p : mesh.positions) out.positions.push_back(reflected(pose.apply(p), plane));
  out.triangles.reserve(mesh.triangles.size());
  for (const Tri& t : mesh.triangles) out.triangles.push_back({t[0], t[2], t[1]});
  return out;
}

}  // namespace engine
