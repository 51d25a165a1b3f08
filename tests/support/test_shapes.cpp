#include "test_shapes.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <map>
#include <numbers>
#include <random>

#include "engine/mesh_subdivide.h"
#include "engine/mesh_topology.h"

namespace test {

// An icosahedron split `levels` times, on a sphere of `radius` mm: 20 * 4^levels triangles, outward.
engine::TriMesh box(engine::Vec3 lo, engine::Vec3 hi) {
  engine::TriMesh m;
  for (int c = 0; c < 8; ++c)
    m.positions.push_back(engine::Vec3(c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z));
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

engine::TriMesh icosphere(int levels, double radius) {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  engine::TriMesh m;
  m.positions = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                 {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  m.triangles = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  m = engine::subdivideMidpoint(m, levels);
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
