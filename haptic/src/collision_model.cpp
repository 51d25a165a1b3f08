#include "haptic/collision_model.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "engine/aabb_tree.h"

namespace haptic {

namespace {

// Closest point on triangle abc (Ericson 5.1.5) and its feature: 0 face, 1..3 corners a, b, c,
// 4..6 edges ab, bc, ca.
Vec3 closestWithFeature(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, int& feature) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return feature = 1, a;
  const Vec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return feature = 2, b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return feature = 4, a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return feature = 3, c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return feature = 6, a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return feature = 5, b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = va + vb + vc;
  feature = 0;
  if (denom == 0.0) return a;
  return a + ab * (vb / denom) + ac * (vc / denom);
}

double distance2ToTriangle(const engine::TriMesh& m, uint32_t t, const Vec3& p) {
  const engine::Tri& tri = m.triangles[t];
  const Vec3 q = engine::closestPointOnTriangle(p, m.positions[tri[0]], m.positions[tri[1]], m.positions[tri[2]]);
  return glm::dot(q - p, q - p);
}

}  // namespace

std::shared_ptr<const CollisionModel> CollisionModel::build(std::shared_ptr<const engine::FragmentGeometry> geometry,
                                                            const CollisionModelParams& params) {
  auto model = std::make_shared<CollisionModel>();
  const engine::TriMesh& mesh = geometry->mesh();
  model->grid_ = DistanceGrid::build(mesh, params.grid);
  model->samples_ = surfaceSamples(mesh, params.samples);
  const engine::MeshAdjacency adjacency(mesh);
  model->opposite_.resize(adjacency.nHalfEdges());
  for (uint32_t h = 0; h < adjacency.nHalfEdges(); ++h) model->opposite_[h] = adjacency.opposite(h);
  model->faceNormals_.resize(mesh.nTriangles());
  model->vertexNormals_.assign(mesh.nVertices(), Vec3(0.0));
  for (size_t t = 0; t < mesh.nTriangles(); ++t) {
    const engine::Tri& tri = mesh.triangles[t];
    const Vec3 n = glm::cross(mesh.positions[tri[1]] - mesh.positions[tri[0]], mesh.positions[tri[2]] - mesh.positions[tri[0]]);
    const double len = glm::length(n);
    const Vec3 unit = len > 0.0 ? n / len : Vec3(0.0);
    model->faceNormals_[t] = unit;
    for (int i = 0; i < 3; ++i) {
      const Vec3 e1 = mesh.positions[tri[(i + 1) % 3]] - mesh.positions[tri[i]];
      const Vec3 e2 = mesh.positions[tri[(i + 2) % 3]] - mesh.positions[tri[i]];
      const double l1 = glm::length(e1), l2 = glm::length(e2);
      if (l1 == 0.0 || l2 == 0.0) continue;
      const double angle = std::acos(std::clamp(glm::dot(e1, e2) / (l1 * l2), -1.0, 1.0));
      model->vertexNormals_[tri[i]] += angle * unit;
    }
  }
  for (Vec3& n : model->vertexNormals_) {
    const double len = glm::length(n);
    if (len > 0.0) n /= len;
  }
  model->geometry_ = std::move(geometry);
  return model;
}

Vec3 CollisionModel::pseudoNormal(uint32_t t, const Vec3& c) const noexcept {
  const engine::TriMesh& m = geometry_->mesh();
  const engine::Tri& tri = m.triangles[t];
  int feature = 0;
  (void)closestWithFeature(c, m.positions[tri[0]], m.positions[tri[1]], m.positions[tri[2]], feature);
  return featureNormal(t, feature);
}

Vec3 CollisionModel::featureNormal(uint32_t t, int feature) const noexcept {
  const engine::Tri& tri = geometry_->mesh().triangles[t];
  if (feature >= 1 && feature <= 3) return vertexNormals_[tri[feature - 1]];
  if (feature >= 4) {
    const uint32_t h = 3 * t + uint32_t(feature == 4 ? 0 : (feature == 5 ? 1 : 2));
    const uint32_t o = opposite_[h];
    if (o < engine::kNonManifold) {
      const Vec3 n = faceNormals_[t] + faceNormals_[o / 3];
      const double len = glm::length(n);
      if (len > 0.0) return n / len;
    }
  }
  return faceNormals_[t];
}

bool CollisionModel::closest(const Vec3& q, uint32_t& warm, double bound, bool verify,
                             SignedClosest& out) const noexcept {
  const engine::TriMesh& m = geometry_->mesh();
  if (m.empty()) return false;
  uint32_t best = kNoTriangle;
  double best2 = 0.0;
  if (warm < m.nTriangles()) {
    // Walk to the edge neighbour that is nearer, until none is (a local minimum).
    best = warm;
    best2 = distance2ToTriangle(m, best, q);
    for (int iteration = 0; iteration < 32; ++iteration) {
      uint32_t next = best;
      for (uint32_t i = 0; i < 3; ++i) {
        const uint32_t o = opposite_[3 * best + i];
        if (o >= engine::kNonManifold) continue;
        const double d2 = distance2ToTriangle(m, o / 3, q);
        if (d2 < best2) best2 = d2, next = o / 3;
      }
      if (next == best) break;
      best = next;
    }
    if (verify) {
      const auto hit = geometry_->tree().closestPoint(q, std::sqrt(best2) * (1.0 - 1e-12));
      if (hit) best = hit->triangle;
    }
  } else {
    auto hit = geometry_->tree().closestPoint(q, bound < 1e30 ? bound * (1.0 + 1e-9) + 1e-9 : engine::AabbTree::kInfinity);
    if (!hit) hit = geometry_->tree().closestPoint(q);
    if (!hit) return false;
    best = hit->triangle;
  }
  const engine::Tri& tri = m.triangles[best];
  int feature = 0;
  const Vec3 c = closestWithFeature(q, m.positions[tri[0]], m.positions[tri[1]], m.positions[tri[2]], feature);
  const Vec3 n = featureNormal(best, feature);
  const double d = glm::length(q - c);
  out.point = c;
  out.normal = n;
  out.distance = glm::dot(q - c, n) < 0.0 ? -d : d;
  out.triangle = best;
  warm = best;
  return true;
}

}  // namespace haptic
