#pragma once
// AabbTree: a bounding-volume hierarchy over the triangles of a TriMesh, shared by cut/ (straddling
// triangles, inner contour by ray casting) and haptic/ (closest points, inside tests).
// Built in O(n log n) by median splits on both cores; about 0.1 s for 1M triangles.
// Holds a reference: the mesh must outlive the tree and keep its positions and triangles.

#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "engine/mesh.h"

namespace engine {

class AabbTree {
 public:
  explicit AabbTree(const TriMesh& mesh);

  struct Closest {
    Vec3 point;          // closest point on the surface
    uint32_t triangle;   // the triangle it lies on
    double distance;     // mm
  };
  // Closest surface point to p. Empty only when the mesh has no triangles or none is within maxDistance.
  std::optional<Closest> closestPoint(const Vec3& p, double maxDistance = kInfinity) const;

  struct RayHit {
    double t;            // hit at origin + t * direction (t in direction's units)
    uint32_t triangle;
    double u, v;         // barycentric coordinates of corners 1 and 2
  };
  // First hit with t in (tMin, tMax); direction need not be unit length.
  std::optional<RayHit> rayCast(const Vec3& origin, const Vec3& direction, double tMin = 0.0,
                                double tMax = kInfinity) const;

  // Whether p lies inside a closed mesh, by the parity of ray crossings. Rays that graze an edge or a
  // vertex are discarded and another direction is taken; the answer is the majority of three clean
  // rays. Precondition: closed, edge-manifold mesh (otherwise the answer is a best guess).
  bool isInside(const Vec3& p) const;

  // Triangles whose corners are not all on one side of the plane dot(n, x) = offset (within slack mm):
  // the straddling triangles of a planar cut, found without visiting the whole mesh.
  std::vector<uint32_t> trianglesNearPlane(const Vec3& n, double offset, double slack) const;

  // Visits every triangle whose box passes boxTest(lo, hi); the visitor gets the triangle index.
  template <class BoxTest, class Visitor>
  void visit(const BoxTest& boxTest, const Visitor& visitor) const;

  const TriMesh& mesh() const { return *mesh_; }
  Aabb bounds() const { return nodes_.empty() ? Aabb{} : Aabb{nodes_[0].lo, nodes_[0].hi}; }
  size_t nNodes() const { return nodes_.size(); }

  static constexpr double kInfinity = std::numeric_limits<double>::infinity();

 private:
  struct Node {
    Vec3 lo, hi;
    uint32_t first;  // leaf: first index into order_; inner: index of the right child (left is next)
    uint32_t count;  // leaf: number of triangles; inner: 0
  };
  struct Primitive {
    float c[3];  // centroid
    uint32_t triangle;
  };
  uint32_t build(std::vector<Node>& nodes, std::vector<Primitive>& prims, uint32_t begin, uint32_t end, int depth);

  const TriMesh* mesh_;
  std::vector<Node> nodes_;
  std::vector<uint32_t> order_;  // triangle indices, leaves refer to ranges of it
};

template <class BoxTest, class Visitor>
void AabbTree::visit(const BoxTest& boxTest, const Visitor& visitor) const {
  if (nodes_.empty()) return;
  uint32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (!boxTest(node.lo, node.hi)) continue;
    if (node.count > 0) {
      for (uint32_t i = node.first; i < node.first + node.count; ++i) visitor(order_[i]);
    } else {
      stack[top++] = node.first;
      stack[top++] = uint32_t(&node - nodes_.data()) + 1;
    }
  }
}

// Closest point to p on triangle abc (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace engine
