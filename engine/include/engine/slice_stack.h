#pragma once
// A stack of parallel image slices placed in patient space (as a CT series gives them) turned into a
// Volume on a regular grid:
//   - slices are ordered along their normal, whatever order they came in;
//   - a gap up to kMaxInterpolatedGap times the usual spacing (a missing slice) is filled by linear
//     interpolation between its neighbours, with a warning naming them; a larger gap is refused;
//   - a gantry tilt (the slice-to-slice step not along the normal, so the slices are sheared) is removed
//     by resampling onto an axis-aligned grid in patient space, so the anatomy keeps its shape.
// Planning needs only the positions, so a series can be refused before its pixels are decoded.

#include <string>
#include <vector>

#include "engine/volume.h"

namespace engine {

// The largest gap filled by interpolation, in units of the series' usual spacing (one missing slice).
inline constexpr double kMaxInterpolatedGap = 2.0;

struct SliceGeometry {
  unsigned columns = 0, rows = 0;
  Vec3 rowCosine{1, 0, 0};                // unit direction of increasing column index
  Vec3 columnCosine{0, 1, 0};             // unit direction of increasing row index
  double spacingX = 1.0, spacingY = 1.0;  // mm between columns, between rows
  double thickness = 0.0;                 // the spacing a single slice gets, mm (1 when 0)
  std::vector<Vec3> positions;            // centre of each slice's first pixel, mm, in any order
  std::vector<std::string> names;         // each slice's name for messages (its file)
};

struct SlicePlan {
  // Output slice k blends input slices lower[k] and lower[k] + 1 of `order` with weight[k] on the upper
  // one (weight 0: a copy of order[lower[k]]).
  std::vector<size_t> order;  // input slice indices sorted along the normal
  std::vector<size_t> lower;
  std::vector<double> weight;
  double spacing = 1.0;               // the usual distance between slice planes (the median), mm
  Vec3 origin{0.0};                   // first pixel of output slice 0, mm
  Vec3 step{0.0};                     // from one output slice's first pixel to the next's, mm
  bool sheared = false;               // step leaves the normal by more than a twentieth of a pixel over the stack
  double tiltDeg = 0.0;               // angle between step and the normal
  std::vector<std::string> warnings;  // one line per interpolated gap
};

// Orders and checks the slices. Throws IoError(name, ...) naming the slices for: a gap over
// kMaxInterpolatedGap spacings, two slices at one position, slices that do not lie along a line, a
// geometry that is not finite or not orthonormal.
SlicePlan planSlices(const std::string& name, const SliceGeometry& geometry);

// Builds the volume: values[i] are input slice i's pixels (columns fastest), in the order of
// geometry.positions. Unsheared stacks keep their samples exactly (axes along +-world axes are reordered to
// world x, y, z; oblique ones keep their own frame, see detail::orientToWorldAxes). Sheared stacks are
// resampled trilinearly onto an axis-aligned grid spanning them: the spacing along each world axis is that of
// the slice axis nearest to it (the slice planes' distance along the normal), and samples outside the stack
// take the stack's smallest value (air). Throws IoError when the grid would exceed kMaxVolumeVoxels.
Volume stackSlices(const std::string& name, const SliceGeometry& geometry, const SlicePlan& plan,
                   const std::vector<std::vector<float>>& values);

}  // namespace engine
