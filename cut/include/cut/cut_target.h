#pragma once
// A mesh prepared for cutting (planar cuts and the scene's cuts): its adjacency, components and patches,
// built once per fragment geometry and reused by every cut of it.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "engine/aabb_tree.h"
#include "engine/mesh.h"
#include "engine/mesh_topology.h"

namespace cut {

// A mesh prepared for cutting: its adjacency, connected components (with each one's triangles, volume
// and bounds), volume and area, built once in O(#T) and reused by every cut of the same fragment (the
// scene keeps one per fragment geometry, cut::cutTargetFor). tree: the fragment's AabbTree over the
// same mesh, if it has one; the cut then finds the triangles near the plane through it instead of
// visiting every vertex. Holds references: the mesh (and the tree) must outlive it unchanged.
class CutTarget {
 public:
  explicit CutTarget(const engine::TriMesh& mesh, const engine::AabbTree* tree = nullptr);
  const engine::TriMesh& mesh() const { return *mesh_; }
  const engine::AabbTree* tree() const { return tree_; }
  const engine::MeshAdjacency& adjacency() const { return adjacency_; }
  const engine::Components& components() const { return components_; }
  double volume() const { return volume_; }                            // mm^3
  double area() const { return area_; }                                // mm^2
  bool isReferenced(uint32_t v) const { return referenced_[v] != 0; }  // used by a triangle
  // Component c's triangles (input indices, ascending), signed volume (mm^3) and bounds.
  std::span<const uint32_t> componentTriangles(uint32_t c) const {
    return {componentOrder_.data() + componentBegin_[c], componentBegin_[c + 1] - componentBegin_[c]};
  }
  double componentVolume(uint32_t c) const { return componentVolume_[c]; }
  const engine::Aabb& componentBounds(uint32_t c) const { return componentBounds_[c]; }

  // The triangles in connected patches of at most kPatchSize (grown breadth-first in input order), each
  // with the triangles outside it that share an edge with it. A search of the cut takes a patch that
  // no section triangle is in as a whole (it is connected and on one side), so the searches cost about
  // #T / kPatchSize plus the triangles of the patches the plane passes through.
  static constexpr uint32_t kPatchSize = 64;
  struct Patches {
    std::vector<uint32_t> of;                                   // #T: the patch of each triangle
    std::vector<uint8_t> index;                                 // #T: its place in the patch
    std::vector<uint32_t> begin, triangles;                     // patch p's triangles: [begin[p], begin[p+1])
    std::vector<uint32_t> boundaryBegin, boundary;              // the triangles next to patch p, likewise,
                                                                // grouped by their patch:
    std::vector<uint32_t> neighbourBegin, neighbour, runBegin;  // patch p's neighbours [neighbourBegin[p],
                                                                // neighbourBegin[p+1]); neighbour k's
                                                                // triangles: boundary[runBegin[k], runBegin[k+1])
    std::vector<uint32_t> componentBegin, componentPatches;     // component c's patches, likewise
    std::vector<double> sixVolume;                              // per patch: six times its signed volume (mm^3)
    std::vector<engine::Aabb> bounds;                           // per patch
    // The vertices renumbered in patch order (by first use, patch after patch), so that a copy of
    // whole patches looks up vertices nearly in sequence: inputOf[k] is the input vertex of ordered
    // vertex k, orderOf its inverse (#V; 0xffffffff for a vertex no triangle uses).
    std::vector<uint32_t> inputOf, orderOf;
    std::vector<uint32_t> vertexBegin, vertices;  // patch p's vertices (ordered ids) in order of first use by
                                                  // its triangles: [vertexBegin[p], vertexBegin[p+1])
    std::vector<uint8_t> corners;       // per entry of triangles, 3: each corner's place among its patch's vertices
    std::vector<uint8_t> sharedVertex;  // per entry of vertices: a triangle of another patch uses it too
    uint32_t count() const { return uint32_t(begin.size() - 1); }
    uint32_t size(uint32_t p) const { return begin[p + 1] - begin[p]; }
  };
  const Patches& patches() const { return *patches_; }
  // Shared with the pieces that keep marks on the input (the largest piece of a cut).
  const std::shared_ptr<const Patches>& sharedPatches() const { return patches_; }

 private:
  const engine::TriMesh* mesh_;
  const engine::AabbTree* tree_;
  engine::MeshAdjacency adjacency_;
  engine::Components components_;
  double volume_, area_;
  std::vector<uint8_t> referenced_;
  std::vector<uint32_t> componentBegin_, componentOrder_;
  std::vector<double> componentVolume_;
  std::vector<engine::Aabb> componentBounds_;
  std::shared_ptr<const Patches> patches_;
};

}  // namespace cut
