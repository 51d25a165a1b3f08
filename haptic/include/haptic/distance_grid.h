#pragma once
// DistanceGrid: a narrow-band signed distance grid of a closed mesh, in the mesh's local frame [mm],
// negative inside. Nodes within bandVoxels of the surface hold the exact distance to the nearest
// triangle; the others hold +-band. The sign comes from the parity of crossings along each grid row
// (exact on a closed mesh; a row through an open mesh is a best guess), computed once at build.
// value() is trilinear. The interpolant of a 1-Lipschitz function errs by at most errorBound(), so
// value(p) > errorBound() proves p is outside (a screen before exact queries).

#include <memory>
#include <vector>

#include "engine/mesh.h"

namespace haptic {

using engine::Vec3;

struct DistanceGridParams {
  double voxel = 0.0;  // [mm]; 0: the longest side of the box / 160 (1.25 mm for the skull)
  int bandVoxels = 3;  // exact distances within this many voxels of the surface (>= 2)
  int threads = 2;     // the build is split in z slabs
};

class DistanceGrid {
 public:
  // Cost: O(#T * (band + triangle size)^3 / voxel^3); about 1 s for 1M triangles on two cores.
  static std::shared_ptr<const DistanceGrid> build(const engine::TriMesh& mesh, const DistanceGridParams& params = {});

  // [mm] trilinear; outside the grid, the distance to the grid's box plus the band (positive).
  double value(const Vec3& p) const noexcept;
  void prefetch(const Vec3& p) const noexcept;  // hints the cache about the nodes value(p) reads
  double voxel() const { return voxel_; }
  double band() const { return band_; }                        // [mm] |value| saturates here
  double errorBound() const { return voxel_ * 1.7320508076; }  // [mm] |value - true distance| within the band
  engine::Aabb bounds() const { return {origin_, origin_ + Vec3(nx_ - 1, ny_ - 1, nz_ - 1) * voxel_}; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int nz() const { return nz_; }
  float node(int i, int j, int k) const { return values_[size_t(i) + size_t(nx_) * (size_t(j) + size_t(ny_) * k)]; }
  size_t bytes() const { return values_.size() * sizeof(float); }

 private:
  Vec3 origin_{0.0};
  double voxel_ = 1.0, inverseVoxel_ = 1.0, band_ = 3.0;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<float> values_;
};

}  // namespace haptic
