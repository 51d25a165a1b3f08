#pragma once
// CollisionModel: what the servo loop needs of one FragmentGeometry to touch it, collide with it and
// cut it at 1 kHz, built once in the background (model_cache.h) and then immutable:
//   grid      the narrow-band signed distance grid (distance_grid.h), the cheap screen
//   samples   points spread over the surface (surface_samples.h), for when this fragment is moved
//   normals   angle-weighted pseudo-normals of faces, edges and vertices, which give the exact
//             inside/outside sign of a closest point on a closed mesh (Baerentzen and Aanaes 2005)
// closest() answers the exact signed distance, warm-started from the last step's triangle by a walk
// over edge neighbours, falling back to the tree (AabbTree::closestPoint) bounded by the grid.

#include <cstdint>
#include <memory>
#include <vector>

#include "engine/mesh_topology.h"
#include "engine/scene_snapshot.h"
#include "haptic/distance_grid.h"
#include "haptic/surface_samples.h"

namespace haptic {

using engine::Pose;

constexpr uint32_t kNoTriangle = 0xffffffffu;

struct CollisionModelParams {
  DistanceGridParams grid;
  size_t samples = 8192;  // the most points a moved fragment is tested with
};

class CollisionModel {
 public:
  // Precondition for the sign: a closed, edge-manifold, outward mesh (as extractIsosurface and the cuts
  // give). About 1.5 s for 1M triangles. Keeps the geometry alive.
  static std::shared_ptr<const CollisionModel> build(std::shared_ptr<const engine::FragmentGeometry> geometry,
                                                     const CollisionModelParams& params = {});

  const engine::FragmentGeometry& geometry() const { return *geometry_; }
  const DistanceGrid& grid() const { return *grid_; }
  const std::vector<SurfaceSample>& samples() const { return samples_; }

  struct SignedClosest {
    Vec3 point{0.0};   // [mm] nearest surface point, local frame
    Vec3 normal{0.0};  // unit outward pseudo-normal there
    double distance = 0.0;  // [mm] signed: negative inside
    uint32_t triangle = kNoTriangle;
  };
  // Exact signed distance of q (local frame). warm: the triangle found last time for this point or
  // kNoTriangle; updated. bound [mm]: an upper bound of the distance known from the grid (infinity if
  // none). verify: after a warm walk, confirm by a tree query bounded by the walk's distance (a walk
  // finds a local minimum). Never allocates. False only for an empty mesh.
  bool closest(const Vec3& q, uint32_t& warm, double bound, bool verify, SignedClosest& out) const noexcept;

  // The pseudo-normal of the feature (face, edge or vertex) of triangle t nearest to q's closest point c.
  Vec3 pseudoNormal(uint32_t t, const Vec3& c) const noexcept;

 private:
  Vec3 featureNormal(uint32_t t, int feature) const noexcept;  // feature: 0 face, 1..3 corners, 4..6 edges

  std::shared_ptr<const engine::FragmentGeometry> geometry_;
  std::shared_ptr<const DistanceGrid> grid_;
  std::vector<SurfaceSample> samples_;
  std::vector<uint32_t> opposite_;  // half-edge opposites (engine::MeshAdjacency), kBorder on a border
  std::vector<Vec3> faceNormals_, vertexNormals_;
};

// A model placed in the world: what the collision step, the contact and the blade work against.
struct PosedModel {
  const CollisionModel* model = nullptr;
  Pose pose;  // local to world
  engine::FragmentId id = 0;
};

}  // namespace haptic
