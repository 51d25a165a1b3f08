#include "engine/aabb_tree.h"

#include <algorithm>
#include <cmath>
#include <future>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

namespace engine {

namespace {

constexpr uint32_t kLeafSize = 4;

double boxDistance2(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  const Vec3 d = glm::max(glm::max(lo - p, p - hi), Vec3(0.0));
  return glm::dot(d, d);
}

// Slab test: entry distance of the ray into the box, or infinity when it misses within (tMin, tMax).
double rayBoxEntry(const Vec3& o, const Vec3& invDir, const Vec3& lo, const Vec3& hi, double tMin, double tMax) {
  for (int a = 0; a < 3; ++a) {
    double t0 = (lo[a] - o[a]) * invDir[a], t1 = (hi[a] - o[a]) * invDir[a];
    if (t0 > t1) std::swap(t0, t1);
    // NaN (0 * inf when the origin lies on a slab plane of a parallel ray) keeps the interval.
    if (t0 > tMin) tMin = t0;
    if (t1 < tMax) tMax = t1;
    if (tMin > tMax) return AabbTree::kInfinity;
  }
  return tMin;
}

// Moeller-Trumbore; returns t and the barycentrics (u, v) of corners b and c.
bool intersectTriangle(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c, double& t,
                       double& u, double& v) {
  const Vec3 e1 = b - a, e2 = c - a;
  const Vec3 pv = glm::cross(d, e2);
  const double det = glm::dot(e1, pv);
  if (det == 0.0 || !std::isfinite(det)) return false;
  const double inv = 1.0 / det;
  const Vec3 tv = o - a;
  u = glm::dot(tv, pv) * inv;
  if (u < 0.0 || u > 1.0) return false;
  const Vec3 qv = glm::cross(tv, e1);
  v = glm::dot(d, qv) * inv;
  if (v < 0.0 || u + v > 1.0) return false;
  t = glm::dot(e2, qv) * inv;
  return true;
}

}  // namespace

Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Vec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = va + vb + vc;
  if (denom == 0.0) return a;  // degenerate triangle: a corner is as good as any
  const double v = vb / denom, w = vc / denom;
  return a + ab * v + ac * w;
}

AabbTree::AabbTree(const TriMesh& mesh) : mesh_(&mesh) {
  const uint32_t nt = uint32_t(mesh.triangles.size());
  if (nt == 0) return;
  // Sorting compact records by value (not indices into the mesh) keeps the median splits in cache.
  std::vector<Primitive> prims(nt);
  for (uint32_t t = 0; t < nt; ++t) {
    const Tri& tri = mesh.triangles[t];
    const Vec3 c = (mesh.positions[tri[0]] + mesh.positions[tri[1]] + mesh.positions[tri[2]]) / 3.0;
    prims[t] = {{float(c.x), float(c.y), float(c.z)}, t};
  }
  nodes_.reserve(2 * (nt / kLeafSize + 1));
  build(nodes_, prims, 0, nt, 0);
  order_.resize(nt);
  for (uint32_t i = 0; i < nt; ++i) order_[i] = prims[i].triangle;
}

// Builds the subtree of prims[begin, end) into nodes in depth-first order and returns its root.
// Boxes are merged bottom-up. The two halves of the top split are built on two threads, each into
// its own array, then spliced.
uint32_t AabbTree::build(std::vector<Node>& nodes, std::vector<Primitive>& prims, uint32_t begin, uint32_t end,
                         int depth) {
  const uint32_t index = uint32_t(nodes.size());
  nodes.push_back({});
  if (end - begin <= kLeafSize) {
    Aabb box;
    for (uint32_t i = begin; i < end; ++i)
      for (uint32_t v : mesh_->triangles[prims[i].triangle]) box.extend(mesh_->positions[v]);
    nodes[index] = {box.lo, box.hi, begin, end - begin};
    return index;
  }
  float lo[3] = {prims[begin].c[0], prims[begin].c[1], prims[begin].c[2]}, hi[3] = {lo[0], lo[1], lo[2]};
  for (uint32_t i = begin + 1; i < end; ++i)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], prims[i].c[a]), hi[a] = std::max(hi[a], prims[i].c[a]);
  const float ex = hi[0] - lo[0], ey = hi[1] - lo[1], ez = hi[2] - lo[2];
  const int axis = ex >= ey && ex >= ez ? 0 : (ey >= ez ? 1 : 2);
  // Split at the middle of the centroids' extent (one pass); fall back to the median when that
  // leaves a side nearly empty, so the depth stays logarithmic.
  const float split = 0.5f * (lo[axis] + hi[axis]);
  uint32_t mid = uint32_t(std::partition(prims.begin() + begin, prims.begin() + end,
                                         [axis, split](const Primitive& p) { return p.c[axis] < split; }) -
                          prims.begin());
  if (mid - begin < (end - begin) / 8 || end - mid < (end - begin) / 8) {
    mid = begin + (end - begin) / 2;
    std::nth_element(prims.begin() + begin, prims.begin() + mid, prims.begin() + end,
                     [axis](const Primitive& a, const Primitive& b) { return a.c[axis] < b.c[axis]; });
  }
  uint32_t right;
  Node rightRoot;
  if (depth == 0 && end - begin > 20000) {
    std::vector<Node> rightNodes;
    rightNodes.reserve(nodes.capacity() / 2);
    auto job = std::async(std::launch::async, [&] { build(rightNodes, prims, mid, end, depth + 1); });
    build(nodes, prims, begin, mid, depth + 1);
    job.get();
    right = uint32_t(nodes.size());
    for (Node& n : rightNodes)
      if (n.count == 0) n.first += right;
    nodes.insert(nodes.end(), rightNodes.begin(), rightNodes.end());
  } else {
    build(nodes, prims, begin, mid, depth + 1);
    right = build(nodes, prims, mid, end, depth + 1);
  }
  rightRoot = nodes[right];
  const Node& leftRoot = nodes[index + 1];
  nodes[index] = {glm::min(leftRoot.lo, rightRoot.lo), glm::max(leftRoot.hi, rightRoot.hi), right, 0};
  return index;
}

std::optional<AabbTree::Closest> AabbTree::closestPoint(const Vec3& p, double maxDistance) const {
  if (nodes_.empty()) return std::nullopt;
  double best2 = maxDistance < kInfinity ? maxDistance * maxDistance : kInfinity;
  std::optional<Closest> best;
  struct Entry {
    uint32_t node;
    double d2;
  };
  Entry stack[128];
  int top = 0;
  stack[top++] = {0, boxDistance2(p, nodes_[0].lo, nodes_[0].hi)};
  while (top > 0) {
    const Entry e = stack[--top];
    if (e.d2 > best2) continue;
    const Node& node = nodes_[e.node];
    if (node.count > 0) {
      for (uint32_t i = node.first; i < node.first + node.count; ++i) {
        const Tri& tri = mesh_->triangles[order_[i]];
        const Vec3 q = closestPointOnTriangle(p, mesh_->positions[tri[0]], mesh_->positions[tri[1]],
                                              mesh_->positions[tri[2]]);
        const double d2 = glm::dot(q - p, q - p);
        if (d2 <= best2) {
          best2 = d2;
          best = Closest{q, order_[i], 0.0};
        }
      }
      continue;
    }
    // Push the farther child first so the nearer one is explored first.
    const uint32_t l = e.node + 1, r = node.first;
    const double dl = boxDistance2(p, nodes_[l].lo, nodes_[l].hi), dr = boxDistance2(p, nodes_[r].lo, nodes_[r].hi);
    if (dl <= dr) {
      if (dr <= best2) stack[top++] = {r, dr};
      if (dl <= best2) stack[top++] = {l, dl};
    } else {
      if (dl <= best2) stack[top++] = {l, dl};
      if (dr <= best2) stack[top++] = {r, dr};
    }
  }
  if (best) best->distance = std::sqrt(best2);
  return best;
}

std::optional<AabbTree::RayHit> AabbTree::rayCast(const Vec3& origin, const Vec3& direction, double tMin,
                                                   double tMax) const {
  if (nodes_.empty()) return std::nullopt;
  const Vec3 invDir = 1.0 / direction;
  std::optional<RayHit> best;
  uint32_t stack[128];
  int top = 0;
  if (rayBoxEntry(origin, invDir, nodes_[0].lo, nodes_[0].hi, tMin, tMax) < kInfinity) stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (rayBoxEntry(origin, invDir, node.lo, node.hi, tMin, tMax) == kInfinity) continue;
    if (node.count > 0) {
      for (uint32_t i = node.first; i < node.first + node.count; ++i) {
        const Tri& tri = mesh_->triangles[order_[i]];
        double t, u, v;
        if (intersectTriangle(origin, direction, mesh_->positions[tri[0]], mesh_->positions[tri[1]],
                              mesh_->positions[tri[2]], t, u, v) &&
            t > tMin && t < tMax) {
          tMax = t;
          best = RayHit{t, order_[i], u, v};
        }
      }
      continue;
    }
    const uint32_t l = uint32_t(&node - nodes_.data()) + 1, r = node.first;
    const double el = rayBoxEntry(origin, invDir, nodes_[l].lo, nodes_[l].hi, tMin, tMax);
    const double er = rayBoxEntry(origin, invDir, nodes_[r].lo, nodes_[r].hi, tMin, tMax);
    if (el <= er) {
      if (er < kInfinity) stack[top++] = r;
      if (el < kInfinity) stack[top++] = l;
    } else {
      if (el < kInfinity) stack[top++] = l;
      if (er < kInfinity) stack[top++] = r;
    }
  }
  return best;
}

bool AabbTree::isInside(const Vec3& p) const {
  if (nodes_.empty()) return false;
  if (boxDistance2(p, nodes_[0].lo, nodes_[0].hi) > 0.0) return false;
  // Directions with no simple ratio between components, so axis-aligned and diagonal features of
  // the mesh are rarely grazed; a ray that hits within kGraze of an edge is not trusted.
  static const Vec3 kDirections[] = {
      {0.5773502691896258, 0.5773502691896258 * 1.0001, 0.5773502691896258 * 0.9998}, {0.2113, -0.7887, 0.5774},
      {-0.6312, 0.4521, 0.6302}, {0.8134, 0.1287, -0.5672}, {-0.3322, -0.5413, -0.7723}, {0.1092, 0.9711, -0.2124},
      {-0.9055, -0.2218, 0.3617}, {0.4471, -0.3311, -0.8308}, {-0.1563, 0.6917, -0.7051}};
  constexpr double kGraze = 1e-9;
  int votesInside = 0, votes = 0;
  for (const Vec3& d : kDirections) {
    int crossings = 0;
    bool grazed = false;
    const Vec3 invDir = 1.0 / d;
    visit([&](const Vec3& lo, const Vec3& hi) { return rayBoxEntry(p, invDir, lo, hi, 0.0, kInfinity) < kInfinity; },
          [&](uint32_t t) {
            const Tri& tri = mesh_->triangles[t];
            const Vec3 &a = mesh_->positions[tri[0]], &b = mesh_->positions[tri[1]], &c = mesh_->positions[tri[2]];
            double tt, u, v;
            // Test against a slightly grown triangle so near-edge hits are seen and the ray rejected.
            const Vec3 e1 = b - a, e2 = c - a, pv = glm::cross(d, e2);
            const double det = glm::dot(e1, pv);
            if (std::abs(det) < 1e-300) return;
            const double inv = 1.0 / det;
            const Vec3 tv = p - a;
            u = glm::dot(tv, pv) * inv;
            const Vec3 qv = glm::cross(tv, e1);
            v = glm::dot(d, qv) * inv;
            tt = glm::dot(e2, qv) * inv;
            if (u < -kGraze || v < -kGraze || u + v > 1.0 + kGraze || tt < 0.0) return;
            if (u < kGraze || v < kGraze || u + v > 1.0 - kGraze || tt < kGraze) grazed = true;
            ++crossings;
          });
    if (grazed) continue;
    ++votes;
    votesInside += crossings & 1;
    if (votes == 3) break;
  }
  return votesInside * 2 > votes;
}

std::vector<uint32_t> AabbTree::trianglesNearPlane(const Vec3& n, double offset, double slack) const {
  std::vector<uint32_t> out;
  visit(
      [&](const Vec3& lo, const Vec3& hi) {
        // Range of dot(n, x) over the box: centre +- the projected half extent.
        const Vec3 c = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
        const double center = glm::dot(n, c) - offset, radius = glm::dot(glm::abs(n), h);
        return std::abs(center) <= radius + slack;
      },
      [&](uint32_t t) {
        const Tri& tri = mesh_->triangles[t];
        double lo = kInfinity, hi = -kInfinity;
        for (uint32_t v : tri) {
          const double s = glm::dot(n, mesh_->positions[v]) - offset;
          lo = std::min(lo, s);
          hi = std::max(hi, s);
        }
        if (lo <= slack && hi >= -slack) out.push_back(t);
      });
  return out;
}

}  // namespace engine
