#include "engine/phantom.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include <glm/geometric.hpp>

#include "engine/isosurface.h"

namespace engine {

namespace {

// Signed distances (negative inside); ellipsoids are scaled spheres, exact on their zero set.
double ellipsoid(const Vec3& p, const Vec3& r) {
  return (glm::length(p / r) - 1.0) * std::min({r.x, r.y, r.z});
}
double capsule(const Vec3& p, const Vec3& a, const Vec3& b, double r) {
  const Vec3 ab = b - a;
  const double t = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
  return glm::length(p - (a + t * ab)) - r;
}
double cylinderY(const Vec3& p, double cx, double cz, double r) { return std::hypot(p.x - cx, p.z - cz) - r; }
double cylinderZ(const Vec3& p, double cx, double cy, double r) { return std::hypot(p.x - cx, p.y - cy) - r; }

const Vec3 kOuter{70.0, 90.0, 75.0};
constexpr double kJawZ = -78.0, kJawY = 25.0, kJawRadius = 42.0, kJawThickness = 8.0;

}  // namespace

double phantomBoneValue(const Vec3& p) {
  // Cranium: the inner table follows the outer at 6 +- 2 mm.
  const double outer = ellipsoid(p, kOuter);
  const double thickness = 6.0 + 2.0 * std::sin(3.0 * std::atan2(p.y, p.x)) * std::cos(2.0 * std::atan2(p.z, 60.0));
  const double inner = ellipsoid(p, kOuter - Vec3(thickness));
  double d = std::max(outer, -inner);
  // Orbits through the front wall (anterior, above the jaw), and the foramen magnum in the base.
  const double front = std::max(-(p.y - 40.0), 0.0);  // only cut where y > 40
  for (double cx : {-28.0, 28.0}) d = std::max(d, -(cylinderY(p, cx, -5.0, 15.0) + front));
  d = std::max(d, -(cylinderZ(p, 0.0, -20.0, 16.0) + std::max(p.z + 30.0, 0.0)));
  // Jaw: the front half of a torus, two straight branches back, and two rami up to the base.
  double jaw;
  if (p.y >= kJawY) {
    jaw = std::hypot(std::hypot(p.x, p.y - kJawY) - kJawRadius, p.z - kJawZ) - kJawThickness;
  } else {
    jaw = std::min(capsule(p, {-kJawRadius, kJawY, kJawZ}, {-kJawRadius, -15.0, kJawZ}, kJawThickness),
                   capsule(p, {kJawRadius, kJawY, kJawZ}, {kJawRadius, -15.0, kJawZ}, kJawThickness));
  }
  for (double s : {-1.0, 1.0})
    jaw = std::min(jaw, capsule(p, {s * kJawRadius, -15.0, kJawZ}, {s * 54.0, -18.0, -40.0}, kJawThickness));
  d = std::min(d, jaw);
  return -d;
}

Volume skullPhantomVolume(const PhantomParams& params) {
  const double h = params.voxel;
  const Vec3 lo(-82.0, -102.0, -96.0), hi(82.0, 102.0, 86.0);
  Volume v;
  v.spacing = Vec3(h);
  v.origin = lo;
  v.nx = int(std::ceil((hi.x - lo.x) / h)) + 1;
  v.ny = int(std::ceil((hi.y - lo.y) / h)) + 1;
  v.nz = int(std::ceil((hi.z - lo.z) / h)) + 1;
  v.values.resize(v.nVoxels());
  auto work = [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k)
      for (int j = 0; j < v.ny; ++j)
        for (int i = 0; i < v.nx; ++i) v.values[v.index(i, j, k)] = float(phantomBoneValue(v.position(i, j, k)));
  };
  std::thread other(work, v.nz / 2, v.nz);
  work(0, v.nz / 2);
  other.join();
  return v;
}

TriMesh skullPhantom(const PhantomParams& params) { return extractIsosurface(skullPhantomVolume(params), {0.0, 2}); }

}  // namespace engine
