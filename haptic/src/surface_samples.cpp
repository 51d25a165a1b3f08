#include "haptic/surface_samples.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <random>
#include <unordered_map>

namespace haptic {

namespace {

uint64_t cellKey(const Vec3& p, double cell) {
  const auto c = [&](double x) { return uint64_t(int64_t(std::floor(x / cell)) + (1 << 20)) & 0x1fffff; };
  return c(p.x) | (c(p.y) << 21) | (c(p.z) << 42);
}

double cellCentreDistance2(const Vec3& p, double cell) {
  const Vec3 centre = (glm::floor(p / cell) + Vec3(0.5)) * cell;
  return glm::dot(p - centre, p - centre);
}

// One candidate per occupied cell of size cell, the one nearest the cell's centre (indices into pts).
std::vector<uint32_t> onePerCell(const std::vector<SurfaceSample>& pts, const std::vector<uint32_t>& among,
                                 double cell) {
  std::unordered_map<uint64_t, uint32_t> best;
  best.reserve(among.size());
  for (uint32_t i : among) {
    auto [it, fresh] = best.try_emplace(cellKey(pts[i].point, cell), i);
    if (!fresh && cellCentreDistance2(pts[i].point, cell) < cellCentreDistance2(pts[it->second].point, cell))
      it->second = i;
  }
  std::vector<uint32_t> kept;
  kept.reserve(best.size());
  for (const auto& [key, i] : best) kept.push_back(i);
  std::sort(kept.begin(), kept.end());
  return kept;
}

}  // namespace

std::vector<SurfaceSample> surfaceSamples(const engine::TriMesh& mesh, size_t count, uint32_t seed) {
  std::vector<SurfaceSample> out;
  if (mesh.empty() || count == 0) return out;
  std::vector<double> cumulative(mesh.nTriangles());
  double total = 0.0;
  for (size_t t = 0; t < mesh.nTriangles(); ++t) {
    const engine::Tri& tri = mesh.triangles[t];
    total += 0.5 * glm::length(glm::cross(mesh.positions[tri[1]] - mesh.positions[tri[0]],
                                          mesh.positions[tri[2]] - mesh.positions[tri[0]]));
    cumulative[t] = total;
  }
  if (!(total > 0.0)) return out;
  // Stratified in the area measure: candidate i falls in [i, i + 1) / m of the total area.
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const size_t m = 6 * count;
  std::vector<SurfaceSample> candidates;
  candidates.reserve(m);
  for (size_t i = 0; i < m; ++i) {
    const double a = (double(i) + uniform(rng)) / double(m) * total;
    const size_t t = std::min(size_t(std::upper_bound(cumulative.begin(), cumulative.end(), a) - cumulative.begin()),
                              mesh.nTriangles() - 1);
    const engine::Tri& tri = mesh.triangles[t];
    const Vec3 &p0 = mesh.positions[tri[0]], &p1 = mesh.positions[tri[1]], &p2 = mesh.positions[tri[2]];
    const double r1 = std::sqrt(uniform(rng)), r2 = uniform(rng);
    const Vec3 n = glm::cross(p1 - p0, p2 - p0);
    const double len = glm::length(n);
    candidates.push_back({(1.0 - r1) * p0 + r1 * (1.0 - r2) * p1 + r1 * r2 * p2, len > 0.0 ? n / len : Vec3(0, 0, 1)});
  }
  std::vector<uint32_t> all(candidates.size());
  for (uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  // Thin to about count, one per cell: a surface crosses about 1.5 area / cell^2 cells.
  double cell = std::sqrt(1.5 * total / double(count));
  std::vector<uint32_t> kept;
  for (int iteration = 0; iteration < 6; ++iteration) {
    kept = onePerCell(candidates, all, cell);
    const double ratio = double(kept.size()) / double(count);
    if (ratio > 0.97 && ratio < 1.1) break;
    cell *= std::sqrt(ratio);
  }
  if (kept.size() > count) {
    std::shuffle(kept.begin(), kept.end(), rng);
    kept.resize(count);
    std::sort(kept.begin(), kept.end());
  }
  // Coarse to fine: at each level (cells 2^L times larger) the representative of every cell not yet
  // represented comes next, in shuffled order, so any prefix covers the surface.
  std::vector<char> emitted(candidates.size(), 0);
  out.reserve(kept.size());
  for (int level = 6; level >= 0; --level) {
    const double c = cell * double(1 << level);
    std::unordered_map<uint64_t, char> represented;
    for (uint32_t i : kept)
      if (emitted[i]) represented[cellKey(candidates[i].point, c)] = 1;
    std::vector<uint32_t> fresh;
    for (uint32_t i : onePerCell(candidates, kept, c))
      if (!emitted[i] && !represented.count(cellKey(candidates[i].point, c))) fresh.push_back(i);
    if (level == 0) {  // the rest of the kept samples
      for (uint32_t i : fresh) emitted[i] = 2;
      for (uint32_t i : kept)
        if (!emitted[i]) fresh.push_back(i);
      for (uint32_t i : fresh) emitted[i] = 0;
    }
    std::shuffle(fresh.begin(), fresh.end(), rng);
    for (uint32_t i : fresh) {
      if (emitted[i]) continue;
      emitted[i] = 1;
      out.push_back(candidates[i]);
    }
  }
  return out;
}

}  // namespace haptic
