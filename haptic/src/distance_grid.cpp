#include "haptic/distance_grid.h"

#include <algorithm>
#include <cmath>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <thread>

#include "engine/aabb_tree.h"

namespace haptic {

namespace {

// Sign of the edge function of a -> b at p in the (y, z) projection, with p moved by (eps, eps^2):
// ties on an edge shared by two triangles go to exactly one of them.
int edgeSide(double ay, double az, double by, double bz, double py, double pz) {
  const double w = (by - ay) * (pz - az) - (bz - az) * (py - ay);
  if (w > 0.0) return 1;
  if (w < 0.0) return -1;
  const double dy = -(bz - az);
  if (dy != 0.0) return dy > 0.0 ? 1 : -1;
  return by - ay > 0.0 ? 1 : (by - ay < 0.0 ? -1 : 0);
}

struct Crossing {
  uint32_t row;
  float x;
};

}  // namespace

std::shared_ptr<const DistanceGrid> DistanceGrid::build(const engine::TriMesh& mesh, const DistanceGridParams& params) {
  auto grid = std::make_shared<DistanceGrid>();
  DistanceGrid& g = *grid;
  const engine::Aabb box = mesh.bounds();
  if (mesh.empty() || box.empty()) return grid;
  const Vec3 size = box.size();
  const double longest = std::max({size.x, size.y, size.z});
  g.voxel_ = params.voxel > 0.0 ? params.voxel : (longest > 0.0 ? longest / 160.0 : 1.0);
  g.inverseVoxel_ = 1.0 / g.voxel_;
  const int bandVoxels = std::max(2, params.bandVoxels);
  g.band_ = bandVoxels * g.voxel_;
  g.origin_ = box.lo - Vec3(g.band_ + g.voxel_);
  g.nx_ = int(std::ceil((size.x + 2.0 * (g.band_ + g.voxel_)) * g.inverseVoxel_)) + 1;
  g.ny_ = int(std::ceil((size.y + 2.0 * (g.band_ + g.voxel_)) * g.inverseVoxel_)) + 1;
  g.nz_ = int(std::ceil((size.z + 2.0 * (g.band_ + g.voxel_)) * g.inverseVoxel_)) + 1;
  const int nx = g.nx_, ny = g.ny_, nz = g.nz_;
  g.values_.assign(size_t(nx) * ny * nz, float(g.band_));
  const double h = g.voxel_, inv = g.inverseVoxel_, band = g.band_;
  const Vec3 origin = g.origin_;
  auto nodeIndex = [&](int i, int j, int k) { return size_t(i) + size_t(nx) * (size_t(j) + size_t(ny) * k); };

  // Unsigned distances near the surface: every node within band of a triangle lies in the
  // triangle's box grown by band. z slabs per thread, so no two threads write one node.
  const int threads = std::max(1, std::min(params.threads, 8));
  auto distancePass = [&](int kBegin, int kEnd) {
    for (const engine::Tri& t : mesh.triangles) {
      const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
      const Vec3 lo = glm::min(a, glm::min(b, c)) - Vec3(band), hi = glm::max(a, glm::max(b, c)) + Vec3(band);
      const int k0 = std::max(kBegin, int(std::ceil((lo.z - origin.z) * inv)));
      const int k1 = std::min(kEnd - 1, int(std::floor((hi.z - origin.z) * inv)));
      if (k0 > k1) continue;
      const int i0 = std::max(0, int(std::ceil((lo.x - origin.x) * inv)));
      const int i1 = std::min(nx - 1, int(std::floor((hi.x - origin.x) * inv)));
      const int j0 = std::max(0, int(std::ceil((lo.y - origin.y) * inv)));
      const int j1 = std::min(ny - 1, int(std::floor((hi.y - origin.y) * inv)));
      for (int k = k0; k <= k1; ++k)
        for (int j = j0; j <= j1; ++j)
          for (int i = i0; i <= i1; ++i) {
            const Vec3 p = origin + Vec3(i, j, k) * h;
            const Vec3 q = engine::closestPointOnTriangle(p, a, b, c);
            const float d = float(glm::length(p - q));
            float& v = g.values_[nodeIndex(i, j, k)];
            if (d < v) v = d;
          }
    }
  };
  std::vector<std::thread> pool;
  for (int s = 1; s < threads; ++s) pool.emplace_back(distancePass, nz * s / threads, nz * (s + 1) / threads);
  distancePass(0, nz / threads);
  for (std::thread& th : pool) th.join();

  // Signs: crossings of the rows along x through each (j, k) node with the triangles.
  std::vector<Crossing> crossings;
  for (const engine::Tri& t : mesh.triangles) {
    const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
    const double area = (b.y - a.y) * (c.z - a.z) - (b.z - a.z) * (c.y - a.y);
    if (area == 0.0) continue;  // parallel to the rows: a perturbed row misses it
    const int s = area > 0.0 ? 1 : -1;
    const Vec3 n = glm::cross(b - a, c - a);
    const int j0 = std::max(0, int(std::ceil((std::min({a.y, b.y, c.y}) - origin.y) * inv)));
    const int j1 = std::min(ny - 1, int(std::floor((std::max({a.y, b.y, c.y}) - origin.y) * inv)));
    const int k0 = std::max(0, int(std::ceil((std::min({a.z, b.z, c.z}) - origin.z) * inv)));
    const int k1 = std::min(nz - 1, int(std::floor((std::max({a.z, b.z, c.z}) - origin.z) * inv)));
    for (int k = k0; k <= k1; ++k)
      for (int j = j0; j <= j1; ++j) {
        const double py = origin.y + j * h, pz = origin.z + k * h;
        if (s * edgeSide(a.y, a.z, b.y, b.z, py, pz) <= 0 || s * edgeSide(b.y, b.z, c.y, c.z, py, pz) <= 0 ||
            s * edgeSide(c.y, c.z, a.y, a.z, py, pz) <= 0)
          continue;
        const double x = a.x - (n.y * (py - a.y) + n.z * (pz - a.z)) / n.x;
        crossings.push_back({uint32_t(j + ny * k), float(x)});
      }
  }
  std::sort(crossings.begin(), crossings.end(),
            [](const Crossing& l, const Crossing& r) { return l.row != r.row ? l.row < r.row : l.x < r.x; });
  for (size_t c0 = 0; c0 < crossings.size();) {
    size_t c1 = c0;
    while (c1 < crossings.size() && crossings[c1].row == crossings[c0].row) ++c1;
    const uint32_t row = crossings[c0].row;
    const int j = int(row % uint32_t(ny)), k = int(row / uint32_t(ny));
    size_t next = c0;
    bool inside = false;
    for (int i = 0; i < nx; ++i) {
      const double x = origin.x + i * h;
      while (next < c1 && crossings[next].x < x) inside = !inside, ++next;
      if (inside) {
        float& v = g.values_[nodeIndex(i, j, k)];
        v = -v;
      }
    }
    c0 = c1;
  }
  return grid;
}

void DistanceGrid::prefetch(const Vec3& p) const noexcept {
  const Vec3 u = (p - origin_) * inverseVoxel_;
  if (!(u.x >= 0.0 && u.y >= 0.0 && u.z >= 0.0 && u.x < nx_ - 1 && u.y < ny_ - 1 && u.z < nz_ - 1)) return;
  const float* v = &values_[size_t(u.x) + size_t(nx_) * (size_t(u.y) + size_t(ny_) * size_t(u.z))];
  const size_t sy = size_t(nx_), sz = size_t(nx_) * size_t(ny_);
  __builtin_prefetch(v);
  __builtin_prefetch(v + sy);
  __builtin_prefetch(v + sz);
  __builtin_prefetch(v + sz + sy);
}

double DistanceGrid::value(const Vec3& p) const noexcept {
  if (values_.empty()) return 1e30;
  const Vec3 u = (p - origin_) * inverseVoxel_;
  if (!(u.x >= 0.0 && u.y >= 0.0 && u.z >= 0.0 && u.x < nx_ - 1 && u.y < ny_ - 1 && u.z < nz_ - 1)) {
    const engine::Aabb b = bounds();
    const Vec3 d = glm::max(glm::max(b.lo - p, p - b.hi), Vec3(0.0));
    const double outside = glm::length(d);
    return std::isfinite(outside) ? outside + band_ : 1e30;
  }
  const int i = int(u.x), j = int(u.y), k = int(u.z);
  const double fx = u.x - i, fy = u.y - j, fz = u.z - k;
  const float* v = &values_[size_t(i) + size_t(nx_) * (size_t(j) + size_t(ny_) * k)];
  const size_t sy = size_t(nx_), sz = size_t(nx_) * size_t(ny_);
  const double c00 = v[0] + (v[1] - v[0]) * fx, c10 = v[sy] + (v[sy + 1] - v[sy]) * fx;
  const double c01 = v[sz] + (v[sz + 1] - v[sz]) * fx, c11 = v[sz + sy] + (v[sz + sy + 1] - v[sz + sy]) * fx;
  const double c0 = c00 + (c10 - c00) * fy, c1 = c01 + (c11 - c01) * fy;
  return c0 + (c1 - c0) * fz;
}

}  // namespace haptic
