#pragma once
// Connectivity of a TriMesh: half-edge opposites, boundary loops, connected components, welding,
// orientation check and repair.
// Half-edge h = 3 t + i runs from triangles[t][i] to triangles[t][(i + 1) % 3].

#include <cstdint>
#include <vector>

#include "engine/mesh.h"

namespace engine {

constexpr uint32_t kBorder = 0xffffffffu;       // opposite() of a half-edge on the mesh border
constexpr uint32_t kNonManifold = 0xfffffffeu;  // opposite() of a half-edge on an edge of 3+ triangles

inline uint32_t triangleOf(uint32_t h) { return h / 3; }
inline uint32_t nextHalfEdge(uint32_t h) { return h - h % 3 + (h % 3 + 1) % 3; }
inline uint32_t prevHalfEdge(uint32_t h) { return h - h % 3 + (h % 3 + 2) % 3; }

// Edge adjacency. Built in O(#T) with a counting sort on the smaller endpoint (no hashing).
// Does not keep a reference to the mesh; rebuild it after the mesh's triangles change.
class MeshAdjacency {
 public:
  explicit MeshAdjacency(const TriMesh& mesh);

  // The half-edge of the other triangle on the same edge, kBorder, or kNonManifold.
  uint32_t opposite(uint32_t h) const { return opposite_[h]; }
  size_t nHalfEdges() const { return opposite_.size(); }
  size_t nEdges() const { return nEdges_; }                  // undirected edges
  size_t nBoundaryEdges() const { return nBoundary_; }       // edges of one triangle
  size_t nNonManifoldEdges() const { return nNonManifold_; }  // edges of three or more triangles
  size_t nInconsistentEdges() const { return nInconsistent_; }  // two triangles traversing it the same way
  size_t nNonManifoldVertices() const { return nNonManifoldVertices_; }  // star is not one fan
  bool isClosed() const { return nBoundary_ == 0 && nNonManifold_ == 0; }
  bool isManifold() const { return nNonManifold_ == 0 && nNonManifoldVertices_ == 0; }
  bool isConsistentlyOriented() const { return nInconsistent_ == 0; }

 private:
  std::vector<uint32_t> opposite_;
  size_t nEdges_ = 0, nBoundary_ = 0, nNonManifold_ = 0, nInconsistent_ = 0, nNonManifoldVertices_ = 0;
};

// Vertex one-rings in compressed rows: neighbours of v are ring[offsets[v] .. offsets[v + 1]).
struct VertexRings {
  std::vector<uint32_t> offsets;
  std::vector<uint32_t> ring;
};
VertexRings vertexRings(const TriMesh& mesh);

// Closed loops of border vertices, each in the order of its border half-edges.
std::vector<std::vector<uint32_t>> boundaryLoops(const TriMesh& mesh, const MeshAdjacency& adjacency);

// Components of triangles connected through shared edges (as CGAL's connected_components counts them).
struct Components {
  std::vector<uint32_t> ofTriangle;  // #T, component id in [0, count)
  uint32_t count = 0;
};
Components connectedComponents(const TriMesh& mesh, const MeshAdjacency& adjacency);

// Merges vertices closer than tolerance (mm; 0 merges exact duplicates only), drops triangles that
// then repeat a vertex, and drops vertices no triangle uses. Returns the number of vertices removed.
size_t weldVertices(TriMesh& mesh, double tolerance = 0.0);

// Gives each extra fan of a non-manifold vertex (triangles meeting only at that vertex, like two cones
// tip to tip) its own copy of the vertex, at the same position. Returns the number of copies added.
// Edges of three or more triangles are left alone.
size_t splitNonManifoldVertices(TriMesh& mesh);

// The triangles whose centroid lies within radius (mm) of centre, as a mesh of their own (only the
// vertices they use, in order of first use).
TriMesh trianglesAround(const TriMesh& mesh, const Vec3& centre, double radius);

// Flips triangles so that each edge-connected component is consistently oriented, then turns every
// closed component outward: positive signed volume, except a component nested inside an odd number
// of others (a cavity, such as an air pocket in bone), which faces inward. orientable is false,
// the rest still repaired, when a component is not orientable (a Moebius strip) or not edge-manifold.
// Cost O(#T) plus O(#T) per closed component when there are several (up to 256; beyond, each
// closed component is simply turned to positive volume).
struct OrientResult {
  bool orientable = true;
  size_t flipped = 0;
};
OrientResult orientOutward(TriMesh& mesh);

}  // namespace engine
