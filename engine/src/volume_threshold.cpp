// Otsu's method, twice: background | body, then soft tissue | bone within the body.

#include "engine/volume_threshold.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "engine/error.h"

namespace engine {
namespace {

// Fraction of voxels at exactly the smallest value from which that value is padding, not anatomy.
constexpr double kPaddingFraction = 0.01;

// Otsu's split of the values >= from: the bin edge that maximises the between-class variance.
double otsu(const std::vector<float>& values, float from, float lowest, float highest) {
  std::vector<double> count(kThresholdBins, 0.0), sum(kThresholdBins, 0.0);
  const double width = (double(highest) - from) / kThresholdBins;
  if (!(width > 0.0)) throw GeometryError("the volume has a single value: no threshold to find");
  double n = 0.0, total = 0.0;
  for (float x : values) {
    if (!std::isfinite(x) || x < from || x == lowest) continue;
    const int b = std::min(kThresholdBins - 1, int((double(x) - from) / width));
    count[b] += 1.0;
    sum[b] += x;
    n += 1.0;
    total += x;
  }
  double best = -1.0, split = from;
  double below = 0.0, belowSum = 0.0;
  for (int b = 0; b + 1 < kThresholdBins; ++b) {
    below += count[b];
    belowSum += sum[b];
    const double above = n - below;
    if (below <= 0.0 || above <= 0.0) continue;
    const double d = belowSum / below - (total - belowSum) / above;
    const double between = below * above * d * d;
    if (between > best) best = between, split = from + (b + 1) * width;
  }
  if (best < 0.0) throw GeometryError("the volume's body has a single value: no bone threshold to find");
  return split;
}

}  // namespace

BoneThreshold otsuBoneThreshold(const Volume& v) {
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (float x : v.values) {
    if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
  }
  if (!(hi > lo)) throw GeometryError("the volume has no two distinct finite values: no threshold to find");
  const size_t atLowest = size_t(std::count(v.values.begin(), v.values.end(), lo));
  // Padding (one value, outside the field of view) is left out; a value that is merely the darkest air is not.
  const float padding = double(atLowest) >= kPaddingFraction * double(v.values.size()) ? lo : std::nanf("");
  BoneThreshold t;
  t.background = otsu(v.values, lo, padding, hi);
  t.iso = otsu(v.values, float(t.background), padding, hi);
  double tissueSum = 0.0, boneSum = 0.0;
  for (float x : v.values) {
    if (!std::isfinite(x) || x == padding || x < t.background) continue;
    ++t.bodyVoxels;
    if (x >= t.iso)
      ++t.boneVoxels, boneSum += x;
    else
      tissueSum += x;
  }
  const size_t tissue = t.bodyVoxels - t.boneVoxels;
  t.tissueMean = tissue ? tissueSum / double(tissue) : t.background;
  t.boneMean = t.boneVoxels ? boneSum / double(t.boneVoxels) : t.iso;
  return t;
}

}  // namespace engine
