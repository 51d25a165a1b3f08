#pragma once
// Hand-made closed shapes for tests, with known exact properties.

#include "engine/mesh.h"

namespace test {

// The axis-aligned box from lo to hi (mm): 8 vertices, 12 outward triangles.
engine::TriMesh box(engine::Vec3 lo, engine::Vec3 hi);
// An icosahedron split `levels` times, on a sphere of `radius` mm: 20 * 4^levels triangles, outward.
engine::TriMesh icosphere(int levels, double radius);
// A torus of major radius R and minor radius r (mm), nu x nv quads split in two: genus 1, outward.
engine::TriMesh torus(double R, double r, uint32_t nu, uint32_t nv);
// Moves every vertex along its direction from the origin by seeded Gaussian noise of sigma mm.
void addRadialNoise(engine::TriMesh& m, double sigma, unsigned seed);

}  // namespace test
