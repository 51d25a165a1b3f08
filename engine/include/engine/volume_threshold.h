#pragma once
// The bone threshold of a CT volume read from its histogram, for scans without calibrated Hounsfield
// units (cone-beam CT) and as a check on CT: Otsu's method (maximum between-class variance) applied
// twice. The first split separates the background (air, the padding outside the field of view) from the
// body; the second, within the body only, separates soft tissue from bone. Otsu's split depends only on
// the histogram's shape, so a volume scaled and offset (as a cone-beam scanner's grey values are) gets
// the same threshold scaled and offset, up to one histogram bin.

#include <cstddef>

#include "engine/volume.h"

namespace engine {

struct BoneThreshold {
  double iso = 0.0;                         // soft tissue | bone: the iso value to mesh, in the volume's units
  double background = 0.0;                  // background | body: the first split
  size_t boneVoxels = 0;                    // voxels >= iso
  size_t bodyVoxels = 0;                    // voxels >= background
  double tissueMean = 0.0, boneMean = 0.0;  // the class means either side of iso
};

// Histogram bins over the value range, for both splits. 512 resolves 3000 HU in steps under 6 HU.
inline constexpr int kThresholdBins = 512;

// Otsu's bone threshold of v (see the header). Non-finite values are ignored, and so is the volume's
// smallest value when at least 1% of the voxels hold exactly it (padding outside the reconstructed field
// of view). Throws GeometryError when the volume has fewer than two distinct values in the body.
BoneThreshold otsuBoneThreshold(const Volume& v);

}  // namespace engine
