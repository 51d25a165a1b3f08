#include "haptic/collision_model.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "engine/aabb_tree.h"

namespace haptic {

namespace {

// Closest point on triangle abc (Ericson 5.1.5) and its feature: 0 face, 1..3 corners a, b, c,
// 4..6 edges ab, bc, ca.
template <class V>
V closestWithFeature(const V& p, const V& a, const V& b, const V& c, int& feature) {
  using S = typename V::value_type;
  const V ab = b - a, ac = c - a, ap = p - a;
  const S d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= S(0) && d2 <= S(0)) return feature = 1, a;
  const V bp = p - b;
  const S d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= S(0) && d4 <= d3) return feature = 2, b;
  const S vc = d1 * d4 - d3 * d2;
  if (vc <= S(0) && d1 >= S(0) && d3 <= S(0)) return feature = 4, a + ab * (d1 / (d1 - d3));
  const V cp = p - c;
  const S d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= S(0) && d5 <= d6) return feature = 3, c;
  const S vb = d5 * d2 - d1 * d6;
  if (vb <= S(0) && d2 >= S(0) && d6 <= S(0)) return feature = 6, a + ac * (d2 / (d2 - d6));
  const S va = d3 * d6 - d5 * d4;
  if (va <= S(0) && (d4 - d3) >= S(0) && (d5 - d6) >= S(0))
    return feature = 5, b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const S denom = va + vb + vc;
  feature = 0;
  if (denom == S(0)) return a;
  return a + ab * (vb / denom) + ac * (vc / denom);
}

}  // namespace

std::shared_ptr<const CollisionModel> CollisionModel::build(std::shared_ptr<const engine::FragmentGeometry> geometry,
                                                            const CollisionModelParams& params) {
  auto model = std::make_shared<CollisionModel>();
  const engine::TriMesh& mesh = geometry->mesh();
  model->grid_ = DistanceGrid::build(mesh, params.grid);
  model->samples_ = surfaceSamples(mesh, params.samples);
  const engine::MeshAdjacency adjacency(mesh);
  model->packed_.resize(mesh.nTriangles());
  std::vector<Vec3> vertexNormals(mesh.nVertices(), Vec3(0.0));
  for (size_t t = 0; t < mesh.nTriangles(); ++t) {
    const engine::Tri& tri = mesh.triangles[t];
    PackedTriangle& p = model->packed_[t];
    const Vec3 n =
        glm::cross(mesh.positions[tri[1]] - mesh.positions[tri[0]], mesh.positions[tri[2]] - mesh.positions[tri[0]]);
    const double len = glm::length(n);
    const Vec3 unit = len > 0.0 ? n / len : Vec3(0.0);
    p.normal = glm::vec3(unit);
    for (int i = 0; i < 3; ++i) {
      p.corner[i] = glm::vec3(mesh.positions[tri[i]]);
      p.opposite[i] = adjacency.opposite(uint32_t(3 * t + i));
      const Vec3 e1 = mesh.positions[tri[(i + 1) % 3]] - mesh.positions[tri[i]];
      const Vec3 e2 = mesh.positions[tri[(i + 2) % 3]] - mesh.positions[tri[i]];
      const double l1 = glm::length(e1), l2 = glm::length(e2);
      if (l1 == 0.0 || l2 == 0.0) continue;
      const double angle = std::acos(std::clamp(glm::dot(e1, e2) / (l1 * l2), -1.0, 1.0));
      vertexNormals[tri[i]] += angle * unit;  // angle-weighted (Baerentzen and Aanaes)
    }
  }
  model->vertexNormals_.resize(mesh.nVertices());
  for (size_t v = 0; v < mesh.nVertices(); ++v) {
    const double len = glm::length(vertexNormals[v]);
    model->vertexNormals_[v] = glm::vec3(len > 0.0 ? vertexNormals[v] / len : Vec3(0.0));
  }
  model->geometry_ = std::move(geometry);
  return model;
}

Vec3 CollisionModel::pseudoNormal(uint32_t t, const Vec3& c) const noexcept {
  const PackedTriangle& p = packed_[t];
  int feature = 0;
  (void)closestWithFeature(glm::vec3(c), p.corner[0], p.corner[1], p.corner[2], feature);
  return featureNormal(t, feature);
}

Vec3 CollisionModel::featureNormal(uint32_t t, int feature) const noexcept {
  const PackedTriangle& p = packed_[t];
  if (feature >= 1 && feature <= 3) return Vec3(vertexNormals_[geometry_->mesh().triangles[t][feature - 1]]);
  if (feature >= 4) {
    const uint32_t o = p.opposite[feature - 4];
    if (o < engine::kNonManifold) {
      const Vec3 n = Vec3(p.normal) + Vec3(packed_[o / 3].normal);
      const double len = glm::length(n);
      if (len > 0.0) return n / len;
    }
  }
  return Vec3(p.normal);
}

bool CollisionModel::closest(const Vec3& q, uint32_t& warm, double bound, bool verify,
                             SignedClosest& out) const noexcept {
  WarmStart w;
  w.triangle = warm;
  const bool ok = closest(q, w, bound, verify, out);
  warm = w.triangle;
  return ok;
}

bool CollisionModel::closest(const Vec3& q, WarmStart& warm, double bound, bool verify,
                             SignedClosest& out) const noexcept {
  const engine::TriMesh& m = geometry_->mesh();
  if (m.empty()) return false;
  uint32_t best = kNoTriangle;
  if (warm.triangle < m.nTriangles()) {
    // Walk downhill from the last triangle over its edge neighbours and, when the closest point is a
    // corner, over the corner's fan, until no neighbour is nearer (a local minimum). In float: only
    // the choice of triangle is made here; the answer is computed again in double below.
    const glm::vec3 qf(q);
    auto evaluate = [&](uint32_t t, int& f) {
      const PackedTriangle& p = packed_[t];
      const glm::vec3 c = closestWithFeature(qf, p.corner[0], p.corner[1], p.corner[2], f);
      return glm::dot(c - qf, c - qf);
    };
    best = warm.triangle;
    int feature = 0;
    float best2 = evaluate(best, feature);
    // Certified shortcut: at the last full walk every edge neighbour was farther by margin; distances
    // are 1-Lipschitz, so while q has moved less than margin / 2 since then and the closest point is
    // still inside the face, the walk would stop here again.
    const float moved = glm::length(qf - glm::vec3(warm.qx, warm.qy, warm.qz));
    if (!(feature == 0 && 2.0f * moved < warm.margin)) {
      float neighbour2 = 3.4e38f;
      for (int iteration = 0; iteration < 64; ++iteration) {
        uint32_t next = best;
        int nextFeature = feature;
        float next2 = best2;
        neighbour2 = 3.4e38f;
        auto consider = [&](uint32_t t) {
          // A triangle is never nearer than its plane: most neighbours are dismissed by one dot product.
          const PackedTriangle& p = packed_[t];
          const float plane = glm::dot(qf - p.corner[0], p.normal);
          if (plane * plane >= next2) {
            neighbour2 = std::min(neighbour2, plane * plane);  // a lower bound keeps the margin safe
            return;
          }
          int f = 0;
          const float d2 = evaluate(t, f);
          if (d2 < neighbour2) neighbour2 = d2;
          if (d2 < next2) next2 = d2, next = t, nextFeature = f;
        };
        for (uint32_t i = 0; i < 3; ++i) {
          const uint32_t o = packed_[best].opposite[i];
          if (o < engine::kNonManifold) consider(o / 3);
        }
        if (feature >= 1 && feature <= 3) {
          uint32_t h = 3 * best + uint32_t(feature - 1);  // leaves the corner
          for (int turn = 0; turn < 64; ++turn) {
            const uint32_t ph = engine::prevHalfEdge(h);
            const uint32_t o = packed_[ph / 3].opposite[ph % 3];
            if (o >= engine::kNonManifold || o / 3 == best) break;
            consider(o / 3);
            h = o;
          }
        }
        if (next == best) break;
        best = next, best2 = next2, feature = nextFeature;
      }
      // Less a float rounding allowance, so the certificate errs on the safe side.
      warm.margin = feature == 0 ? std::max(0.0f, std::sqrt(neighbour2) - std::sqrt(best2) - 1e-4f) : 0.0f;
      warm.qx = qf.x, warm.qy = qf.y, warm.qz = qf.z;
    }
    // The grid knows an upper bound of the distance: a walk that ended farther away stopped at a local
    // minimum that is not the nearest surface.
    if (verify || double(best2) > bound * bound * (1.0 + 1e-6) + 1e-9) {
      const auto hit = geometry_->tree().closestPoint(q, (std::sqrt(double(best2)) + 1e-4) * (1.0 + 1e-9));
      if (hit && hit->triangle != best) {
        best = hit->triangle;
        warm.margin = 0.0f;
      }
    }
  } else {
    auto hit =
        geometry_->tree().closestPoint(q, bound < 1e30 ? bound * (1.0 + 1e-9) + 1e-9 : engine::AabbTree::kInfinity);
    if (!hit) hit = geometry_->tree().closestPoint(q);
    if (!hit) return false;
    best = hit->triangle;
    warm.margin = 0.0f;
  }
  const PackedTriangle& p = packed_[best];
  int feature = 0;
  const Vec3 c(closestWithFeature(glm::vec3(q), p.corner[0], p.corner[1], p.corner[2], feature));
  const Vec3 n = featureNormal(best, feature);
  const double d = glm::length(q - c);
  out.point = c;
  out.normal = n;
  out.distance = glm::dot(q - c, n) < 0.0 ? -d : d;
  out.triangle = best;
  warm.triangle = best;
  // Float corners: keep 1e-4 mm in hand so that the certificate stays on the safe side.
  warm.clearance = out.distance > 1e-4 ? float(out.distance - 1e-4) : 0.0f;
  warm.cx = float(q.x), warm.cy = float(q.y), warm.cz = float(q.z);
  return true;
}

}  // namespace haptic
