#include "test_shapes.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <map>
#include <numbers>
#include <random>

#include "engine/mesh_topology.h"

namespace test {

// An icosahedron split `levels` times, on a sphere of `radius` mm: 20 * 4^levels triangles, outward.
engine::TriMesh icosphere(int levels, double radius) {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  engine::TriMesh m;
  m.positions = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                 {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  m.triangles = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      const auto key = std::minmax(a, b);
      auto [it, inserted] = mid.try_emplace(key, uint32_t(m.positions.size()));
      if (inserted) m.positions.push_back(0.5 * (m.positions[a] + m.positions[b]));
      return it->second;
    };
    std::vector<engine::Tri> next;
    for (const engine::Tri& t : m.triangles) {
      const uint32_t ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
      next.insert(next.end(), {engine::Tri{t[0], ab, ca}, engine::Tri{t[1], bc, ab}, engine::Tri{t[2], ca, bc},
                               engine::Tri{ab, bc, ca}});
    }
    m.triangles = std::move(next);
  }
  for (engine::Vec3& p : m.positions) p = radius * glm::normalize(p);
  return m;
}

// A torus of major radius R and minor radius r (mm), nu x nv quads split in two: genus 1, outward.
engine::TriMesh torus(double R, double r, uint32_t nu, uint32_t nv) {
  engine::TriMesh m;
  for (uint32_t i = 0; i < nu; ++i)
    for (uint32_t j = 0; j < nv; ++j) {
      const double u = 2 * std::numbers::pi * i / nu, v = 2 * std::numbers::pi * j / nv;
      m.positions.push_back(
          {(R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)});
    }
  auto id = [&](uint32_t i, uint32_t j) { return (i % nu) * nv + j % nv; };
  for (uint32_t i = 0; i < nu; ++i)
    for (uint32_t j = 0; j < nv; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  engine::orientOutward(m);
  return m;
}

void addRadialNoise(engine::TriMesh& m, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  for (engine::Vec3& p : m.positions) p += noise(rng) * glm::normalize(p);
}

}  // namespace test
