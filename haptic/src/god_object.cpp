#include "haptic/god_object.h"

#include <cmath>
#include <glm/geometric.hpp>

namespace haptic {

namespace {

struct Hit {
  double t = 2.0;  // along the segment, in [0, 1]
  Vec3 normal{0.0};
  engine::FragmentId id = 0;
  size_t index = 0;
};

// First front-facing crossing of the segment from -> to with any fragment; back faces (leaving a
// fragment) are passed through.
Hit castSegment(const Vec3& from, const Vec3& to, const PosedModel* fragments, size_t n) {
  Hit best;
  for (size_t f = 0; f < n; ++f) {
    if (!fragments[f].geometry) continue;
    const engine::FragmentGeometry& g = *fragments[f].geometry;
    const Pose inverse = fragments[f].pose.inverse();
    const Vec3 o = inverse.apply(from), d = inverse.applyVector(to - from);
    double tMin = 0.0;
    for (int attempt = 0; attempt < 16; ++attempt) {
      const auto hit = g.tree().rayCast(o, d, tMin, std::min(1.0, best.t));
      if (!hit) break;
      const engine::Tri& tri = g.mesh().triangles[hit->triangle];
      const Vec3& a = g.mesh().positions[tri[0]];
      const Vec3 normal = glm::cross(g.mesh().positions[tri[1]] - a, g.mesh().positions[tri[2]] - a);
      if (glm::dot(normal, d) < 0.0) {
        best.t = hit->t;
        best.normal = glm::normalize(fragments[f].pose.applyVector(normal));
        best.id = fragments[f].id;
        best.index = f;
        break;
      }
      tMin = hit->t + 1e-12;
    }
  }
  return best;
}

}  // namespace

void GodObject::reset(const Vec3& at) noexcept {
  proxy_ = at;
  initialised_ = true;
  contact_ = false;
}

Vec3 GodObject::update(const Vec3& device, const PosedModel* fragments, size_t n) noexcept {
  if (!initialised_ || !std::isfinite(device.x + device.y + device.z)) {
    if (std::isfinite(device.x + device.y + device.z)) reset(device);
    return Vec3(0.0);
  }
  if (contact_) {  // the contacted fragment may have moved: the proxy moves with it
    for (size_t f = 0; f < n; ++f)
      if (fragments[f].id == contactId_ && fragments[f].geometry) proxy_ = fragments[f].pose.apply(proxyLocal_);
  }
  Vec3 planeNormal[3], planePoint[3];
  int planes = 0;
  Vec3 goal = device;
  size_t contactIndex = 0;
  for (int iteration = 0; iteration < 4; ++iteration) {
    const Vec3 d = goal - proxy_;
    if (glm::dot(d, d) < 1e-18) break;
    const Hit hit = castSegment(proxy_, goal, fragments, n);
    if (hit.t > 1.0) {
      proxy_ = goal;
      break;
    }
    const Vec3 at = proxy_ + d * hit.t;
    proxy_ = at + hit.normal * params_.skin;
    contactIndex = hit.index;
    if (planes < 3) planeNormal[planes] = hit.normal, planePoint[planes] = at, ++planes;
    if (planes == 3) break;
    // The device point projected onto the constraints found so far (skin above each).
    auto above = [&](const Vec3& x, int i) { return glm::dot(x - planePoint[i], planeNormal[i]) - params_.skin; };
    Vec3 candidate = device;
    for (int i = 0; i < planes; ++i) {
      const double s = above(candidate, i);
      if (s < 0.0) candidate -= planeNormal[i] * s;
    }
    bool ok = true;
    for (int i = 0; i < planes; ++i) ok = ok && above(candidate, i) > -1e-9;
    if (!ok && planes == 2) {  // onto the line where the two planes meet
      const Vec3 axis = glm::cross(planeNormal[0], planeNormal[1]);
      const double len = glm::length(axis);
      if (len < 1e-9) break;
      const Vec3 u = axis / len;
      candidate = proxy_ + u * glm::dot(device - proxy_, u);
    } else if (!ok) {
      break;
    }
    goal = candidate;
  }
  contact_ = planes > 0;
  if (contact_) {
    contactId_ = fragments[contactIndex].id;
    normal_ = planeNormal[planes - 1];
    proxyLocal_ = fragments[contactIndex].pose.inverse().apply(proxy_);
  }
  return params_.stiffness * (proxy_ - device);
}

}  // namespace haptic
