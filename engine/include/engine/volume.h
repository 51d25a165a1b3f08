#pragma once
// Volume: a scalar CT volume on an axis-aligned grid, values in file units (Hounsfield units for
// DICOM after rescale). Voxel (i, j, k) sits at origin + (i, j, k) * spacing, in millimetres.
// values is x-fastest: index = i + nx * (j + ny * k).

#include <cstddef>
#include <vector>

#include "engine/mesh.h"

namespace engine {

struct Volume {
  int nx = 0, ny = 0, nz = 0;
  Vec3 spacing{1.0, 1.0, 1.0};  // mm between voxel centres
  Vec3 origin{0.0, 0.0, 0.0};   // mm, position of voxel (0, 0, 0)
  std::vector<float> values;

  size_t nVoxels() const { return size_t(nx) * size_t(ny) * size_t(nz); }
  size_t index(int i, int j, int k) const { return size_t(i) + size_t(nx) * (size_t(j) + size_t(ny) * size_t(k)); }
  float at(int i, int j, int k) const { return values[index(i, j, k)]; }
  Vec3 position(int i, int j, int k) const { return origin + Vec3(i, j, k) * spacing; }
  bool operator==(const Volume&) const = default;
};

}  // namespace engine
