// Slices placed in patient space to a regular grid: order, gaps, gantry tilt.

#include "engine/slice_stack.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>
#include <limits>

#include "engine/error.h"
#include "engine/volume_io.h"

namespace engine {
namespace {

// Slice planes closer than this fraction of the usual spacing are at one position.
constexpr double kDuplicateFraction = 0.01;
// A gap within this fraction of the usual spacing is regular.
constexpr double kRegularGapFraction = 0.01;
// A slice off the line through the first and last by more than this fraction of a pixel is refused.
constexpr double kOffLineFraction = 0.1;
// A stack whose slices drift sideways by less than this fraction of a pixel from end to end is not sheared.
constexpr double kShearFraction = 0.05;
// An output sample this close (in slice-index units) to an input slice copies it.
constexpr double kExactWeight = 1e-3;

std::string mm(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g mm", v);
  return b;
}

void checkGeometry(const std::string& name, const SliceGeometry& g) {
  if (g.columns == 0 || g.rows == 0) throw IoError(name, "empty slices");
  if (g.positions.empty()) throw IoError(name, "no slices");
  if (g.names.size() != g.positions.size()) throw IoError(name, "slice names and positions differ in number");
  for (double s : {g.spacingX, g.spacingY}) {
    if (!std::isfinite(s) || s <= 0.0) throw IoError(name, "PixelSpacing is not a positive length");
  }
  if (std::abs(glm::length(g.rowCosine) - 1.0) > 1e-3 || std::abs(glm::length(g.columnCosine) - 1.0) > 1e-3 ||
      std::abs(glm::dot(g.rowCosine, g.columnCosine)) > 1e-3)
    throw IoError(name, "ImageOrientationPatient is not two orthonormal directions");
  for (size_t i = 0; i < g.positions.size(); ++i) {
    const Vec3& p = g.positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw IoError(name, "slice " + g.names[i] + ": ImagePositionPatient is not finite");
  }
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Fills plan.lower/weight for output planes every plan.spacing from along[0], with a warning for each
// irregular gap and a refusal for one too large.
void placeOutputSlices(const std::string& name, const SliceGeometry& g, const std::vector<double>& along,
                       SlicePlan& plan) {
  const double d = plan.spacing;
  auto file = [&](size_t k) { return g.names[plan.order[k]]; };
  for (size_t k = 1; k < along.size(); ++k) {
    const double gap = along[k] - along[k - 1];
    if (gap > kMaxInterpolatedGap * d * (1.0 + kRegularGapFraction)) {
      throw IoError(name, "a gap of " + mm(gap) + " between slices " + file(k - 1) + " and " + file(k) +
                              ", more than " + std::to_string(int(kMaxInterpolatedGap)) + " times the series' " +
                              mm(d) + " spacing (about " + std::to_string(std::lround(gap / d) - 1) +
                              " slices missing): not interpolated");
    }
    if (std::abs(gap - d) > kRegularGapFraction * d) {
      const long missing = std::max(0L, std::lround(gap / d) - 1);
      plan.warnings.push_back("a gap of " + mm(gap) + " between slices " + file(k - 1) + " and " + file(k) +
                              " where the series' spacing is " + mm(d) + ": " +
                              (missing > 0 ? std::to_string(missing) + " missing slice(s) interpolated"
                                           : std::string("resampled onto the regular spacing")));
    }
  }
  if (plan.warnings.empty()) {
    // A regular series keeps its slices as they are, at their mean spacing (no drift from the median's).
    plan.spacing = (along.back() - along.front()) / double(along.size() - 1);
    for (size_t k = 0; k < along.size(); ++k) plan.lower.push_back(k), plan.weight.push_back(0.0);
    return;
  }
  const long count = long(std::floor((along.back() - along.front()) / d + kRegularGapFraction)) + 1;
  size_t j = 0;
  for (long k = 0; k < count; ++k) {
    const double t = along.front() + double(k) * d;
    while (j + 2 < along.size() && along[j + 1] <= t) ++j;
    double w = along.size() < 2 ? 0.0 : (t - along[j]) / (along[j + 1] - along[j]);
    w = std::clamp(w, 0.0, 1.0);
    if (w < kExactWeight) w = 0.0;
    if (w > 1.0 - kExactWeight && j + 1 < along.size()) ++j, w = 0.0;
    plan.lower.push_back(j);
    plan.weight.push_back(w);
  }
}

float sampleTrilinear(const std::vector<float>& grid, const int n[3], const Vec3& f, float outside) {
  const double eps = 1e-9;
  for (int a = 0; a < 3; ++a) {
    if (!(f[a] >= -eps && f[a] <= n[a] - 1 + eps)) return outside;
  }
  int i0[3];
  double t[3];
  for (int a = 0; a < 3; ++a) {
    const double c = std::clamp(f[a], 0.0, double(n[a] - 1));
    i0[a] = std::min(int(std::floor(c)), std::max(n[a] - 2, 0));
    t[a] = n[a] > 1 ? c - i0[a] : 0.0;
  }
  double sum = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    double w = 1.0;
    size_t index = 0, stride = 1;
    for (int a = 0; a < 3; ++a) {
      const int bit = (corner >> a) & 1;
      const double wa = bit ? t[a] : 1.0 - t[a];
      if (wa == 0.0) w = 0.0;
      w *= wa;
      index += size_t(std::min(i0[a] + bit, n[a] - 1)) * stride;
      stride *= size_t(n[a]);
    }
    if (w != 0.0) sum += w * grid[index];
  }
  return float(sum);
}

// Resamples the sheared grid (voxel (i, j, k) at origin + i U + j V + k S) onto an axis-aligned one.
Volume resampleSheared(const std::string& name, const SliceGeometry& g, const SlicePlan& plan, int nz,
                       std::vector<float>&& values) {
  const Vec3 axes[3] = {g.rowCosine * g.spacingX, g.columnCosine * g.spacingY, plan.step};
  const int n[3] = {int(g.columns), int(g.rows), nz};
  const glm::dmat3 toWorld(axes[0], axes[1], axes[2]);
  const glm::dmat3 toIndex = glm::inverse(toWorld);
  // Each world axis takes the spacing of the slice axis (row, column, normal) nearest to it.
  const Vec3 normal = glm::normalize(glm::cross(g.rowCosine, g.columnCosine));
  const Vec3 directions[3] = {g.rowCosine, g.columnCosine, normal};
  const double lengths[3] = {g.spacingX, g.spacingY, plan.spacing};
  Vec3 spacing(std::min({g.spacingX, g.spacingY, plan.spacing}));
  for (int w = 0; w < 3; ++w) {
    int nearest = 0;
    for (int a = 1; a < 3; ++a) {
      if (std::abs(directions[a][w]) > std::abs(directions[nearest][w])) nearest = a;
    }
    spacing[w] = lengths[nearest];
  }
  Aabb box;
  for (int corner = 0; corner < 8; ++corner) {
    Vec3 p = plan.origin;
    for (int a = 0; a < 3; ++a) {
      if ((corner >> a) & 1) p += double(n[a] - 1) * axes[a];
    }
    box.extend(p);
  }
  Volume v;
  v.spacing = spacing;
  v.origin = box.lo;
  const Vec3 size = (box.hi - box.lo) / spacing;
  v.nx = int(std::floor(size.x + 1e-6)) + 1;
  v.ny = int(std::floor(size.y + 1e-6)) + 1;
  v.nz = int(std::floor(size.z + 1e-6)) + 1;
  if (double(v.nx) * v.ny * v.nz > double(kMaxVolumeVoxels))
    throw IoError(name, "resampled series exceeds 2^31 voxels");
  const float outside = *std::min_element(values.begin(), values.end());
  v.values.resize(v.nVoxels());
  for (int k = 0; k < v.nz; ++k) {
    for (int j = 0; j < v.ny; ++j) {
      for (int i = 0; i < v.nx; ++i) {
        const Vec3 f = toIndex * (v.position(i, j, k) - plan.origin);
        v.values[v.index(i, j, k)] = sampleTrilinear(values, n, f, outside);
      }
    }
  }
  return v;
}

}  // namespace

SlicePlan planSlices(const std::string& name, const SliceGeometry& g) {
  checkGeometry(name, g);
  SlicePlan plan;
  const Vec3 normal = glm::normalize(glm::cross(g.rowCosine, g.columnCosine));
  const size_t count = g.positions.size();
  plan.order.resize(count);
  for (size_t i = 0; i < count; ++i) plan.order[i] = i;
  std::stable_sort(plan.order.begin(), plan.order.end(), [&](size_t a, size_t b) {
    return glm::dot(g.positions[a], normal) < glm::dot(g.positions[b], normal);
  });
  std::vector<double> along(count);
  for (size_t k = 0; k < count; ++k) along[k] = glm::dot(g.positions[plan.order[k]], normal);
  const Vec3 first = g.positions[plan.order.front()];
  plan.origin = first;
  if (count == 1) {
    plan.spacing = std::isfinite(g.thickness) && g.thickness > 0.0 ? g.thickness : 1.0;
    plan.step = normal * plan.spacing;
    plan.lower = {0};
    plan.weight = {0.0};
    return plan;
  }
  std::vector<double> gaps;
  for (size_t k = 1; k < count; ++k) gaps.push_back(along[k] - along[k - 1]);
  plan.spacing = median(gaps);
  for (size_t k = 1; k < count; ++k) {
    if (gaps[k - 1] <= kDuplicateFraction * std::max(plan.spacing, 1e-3)) {
      throw IoError(name, "slices " + g.names[plan.order[k - 1]] + " and " + g.names[plan.order[k]] +
                              " lie at one position (duplicates, or two acquisitions in one series)");
    }
  }
  // The sideways drift per mm along the normal, from the first slice to the last; every slice must follow it.
  const double length = along.back() - along.front();
  const Vec3 last = g.positions[plan.order.back()];
  const Vec3 drift = (last - first - length * normal) / length;
  const double pixel = std::min(g.spacingX, g.spacingY);
  for (size_t k = 0; k < count; ++k) {
    const Vec3 expected = first + (along[k] - along.front()) * (normal + drift);
    const double off = glm::length(g.positions[plan.order[k]] - expected);
    if (off > kOffLineFraction * pixel)
      throw IoError(name, "slice " + g.names[plan.order[k]] + " lies " + mm(off) +
                              " off the line through the other slices' positions");
  }
  placeOutputSlices(name, g, along, plan);
  plan.sheared = glm::length(drift) * length > kShearFraction * pixel;
  plan.step = plan.spacing * (plan.sheared ? normal + drift : normal);
  plan.tiltDeg = std::atan(glm::length(drift)) * 180.0 / M_PI;
  return plan;
}

Volume stackSlices(const std::string& name, const SliceGeometry& g, const SlicePlan& plan,
                   const std::vector<std::vector<float>>& values) {
  const size_t perSlice = size_t(g.columns) * size_t(g.rows);
  if (values.size() != g.positions.size()) throw IoError(name, "pixels and positions differ in number");
  for (size_t i = 0; i < values.size(); ++i) {
    if (values[i].size() != perSlice)
      throw IoError(name,
                    "slice " + g.names[i] + " is not " + std::to_string(g.columns) + "x" + std::to_string(g.rows));
  }
  const size_t nz = plan.lower.size();
  if (perSlice * nz > kMaxVolumeVoxels) throw IoError(name, "series exceeds 2^31 voxels");
  std::vector<float> grid(perSlice * nz);
  for (size_t k = 0; k < nz; ++k) {
    const std::vector<float>& a = values[plan.order[plan.lower[k]]];
    float* out = grid.data() + k * perSlice;
    const double w = plan.weight[k];
    if (w == 0.0) {
      std::copy(a.begin(), a.end(), out);
      continue;
    }
    const std::vector<float>& b = values[plan.order[plan.lower[k] + 1]];
    for (size_t p = 0; p < perSlice; ++p) out[p] = float((1.0 - w) * a[p] + w * b[p]);
  }
  if (plan.sheared) return resampleSheared(name, g, plan, int(nz), std::move(grid));
  const std::array<Vec3, 3> axes = {g.rowCosine * g.spacingX, g.columnCosine * g.spacingY, plan.step};
  return detail::orientToWorldAxes(name, {int(g.columns), int(g.rows), int(nz)}, axes, plan.origin, std::move(grid));
}

}  // namespace engine
