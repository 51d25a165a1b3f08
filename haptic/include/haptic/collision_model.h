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
#include <glm/vec3.hpp>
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
    Vec3 point{0.0};        // [mm] nearest surface point, local frame
    Vec3 normal{0.0};       // unit outward pseudo-normal there
    double distance = 0.0;  // [mm] signed: negative inside
    uint32_t triangle = kNoTriangle;
  };
  // Exact signed distance of q (local frame). warm: the triangle found last time for this point or
  // kNoTriangle; updated. bound [mm]: an upper bound of the distance known from the grid (1e300 if
  // none); it prunes the tree query, and a warm walk (which finds a local minimum) that ends farther
  // than bound is corrected by a tree query. verify: always confirm a walk by a tree query bounded by
  // the walk's distance. Never allocates. False only for an empty mesh.
  bool closest(const Vec3& q, uint32_t& warm, double bound, bool verify, SignedClosest& out) const noexcept;

  // The same with a fuller warm start: it also remembers by how much the walk's minimum beat its
  // neighbours, so that a point that has hardly moved is answered from one triangle (exactly as a walk
  // would answer it).
  struct WarmStart {
    uint32_t triangle = kNoTriangle;
    float margin = 0.0f;  // [mm] neighbours were at least this much farther at (qx, qy, qz)
    float qx = 0.0f, qy = 0.0f, qz = 0.0f;
    float clearance = 0.0f;  // [mm] the point was outside by this much at (cx, cy, cz) (0: inside or unknown)
    float cx = 0.0f, cy = 0.0f, cz = 0.0f;
    // Still provably outside at q: it has moved less than its clearance (distances are 1-Lipschitz).
    bool provenOutside(const Vec3& q) const noexcept {
      if (!(clearance > 0.0f)) return false;
      const double dx = q.x - cx, dy = q.y - cy, dz = q.z - cz;
      return dx * dx + dy * dy + dz * dz < double(clearance) * double(clearance);
    }
  };
  bool closest(const Vec3& q, WarmStart& warm, double bound, bool verify, SignedClosest& out) const noexcept;

  // Hints the cache about the triangles a closest() from this warm start will read first.
  void prefetch(const WarmStart& warm) const noexcept {
    if (warm.triangle < packed_.size()) __builtin_prefetch(&packed_[warm.triangle]);
  }

  // The pseudo-normal of the feature (face, edge or vertex) of triangle t nearest to q's closest point c.
  Vec3 pseudoNormal(uint32_t t, const Vec3& c) const noexcept;

 private:
  Vec3 featureNormal(uint32_t t, int feature) const noexcept;  // feature: 0 face, 1..3 corners, 4..6 edges

  std::shared_ptr<const engine::FragmentGeometry> geometry_;
  std::shared_ptr<const DistanceGrid> grid_;
  std::vector<SurfaceSample> samples_;
  // What a query needs of one triangle in one cache line: float corners (about 1e-5 mm at 300 mm, far
  // below what a hand feels), the unit normal and the half-edge opposites (engine::MeshAdjacency).
  struct alignas(64) PackedTriangle {
    glm::vec3 corner[3];
    glm::vec3 normal;
    uint32_t opposite[3];
  };
  std::vector<PackedTriangle> packed_;
  std::vector<glm::vec3> vertexNormals_;
};

// A model placed in the world: what the collision step, the contact and the blade work against.
struct PosedModel {
  const CollisionModel* model = nullptr;               // null while the model is being built
  const engine::FragmentGeometry* geometry = nullptr;  // never null in a list the servo loop makes
  Pose pose;                                           // local to world
  engine::FragmentId id = 0;
};

}  // namespace haptic
