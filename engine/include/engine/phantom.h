#pragma once
// The procedural skull phantom: a closed bone shell for tests and demos that must not depend on
// libcgal-demo's CT. Units mm; +x is the patient's left, +y anterior (the face), +z superior.
//   cranium  an ellipsoidal shell, semi-axes 70 x 90 x 75, whose outer and inner tables are 4 to 8 mm
//            apart (the thickness varies around the vault)
//   face     two orbit-like openings through the front wall, and a foramen magnum in the base
//   jaw      a U-shaped arch (the mandible's body, 8 mm thick) joined to the cranial base by two rami
// Built as a signed distance volume and meshed by extractIsosurface, so it is closed, manifold, one
// component and outward oriented by the same guarantees.

#include "engine/mesh.h"
#include "engine/volume.h"

namespace engine {

struct PhantomParams {
  double voxel = 1.0;  // mm; the mesh has about 0.6 million triangles at 1 mm and 4x fewer at 2 mm
};

// Signed distance to the phantom's surface in mm, negated: positive inside bone.
double phantomBoneValue(const Vec3& p);
// The phantom sampled on a grid (iso value 0 separates bone from air).
Volume skullPhantomVolume(const PhantomParams& params = {});
TriMesh skullPhantom(const PhantomParams& params = {});

}  // namespace engine
