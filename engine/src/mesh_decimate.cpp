#include "engine/mesh_decimate.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "engine/error.h"
#include "engine/mesh_topology.h"

namespace engine {

namespace {

// Below this |det A| / (trace A / 3)^3 the quadric minimum is not trusted (a flat or cylindrical patch).
constexpr double kIllConditioned = 1e-8;
// A new triangle with sin(smallest angle) below this is degenerate whatever the parameters say.
constexpr double kDegenerateSin = 1e-6;
// The queue is rebuilt without its stale entries when it holds more than this many entries per live triangle: a
// live triangle has 1.5 edges and an edge at most one current entry, so at least half of the entries are stale.
constexpr size_t kQueueEntriesPerTriangle = 3;
// Queue refills after the queue ran dry short of the target: edges refused earlier may have become valid.
constexpr int kMaxPasses = 8;
constexpr uint32_t kDeadTriangle = 0xffffffffu;

// Symmetric 4x4 quadric of Garland-Heckbert section 5: Q(x) = x^T A x + 2 b.x + c, a sum of squared plane
// distances (mm^2) in coordinates relative to the mesh's bounding-box centre.
struct Quadric {
  double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0, b0 = 0, b1 = 0, b2 = 0, c = 0;

  void addPlane(const Vec3& n, double d) {  // plane n.x + d = 0, |n| = 1
    a00 += n.x * n.x, a01 += n.x * n.y, a02 += n.x * n.z, a11 += n.y * n.y, a12 += n.y * n.z, a22 += n.z * n.z;
    b0 += n.x * d, b1 += n.y * d, b2 += n.z * d, c += d * d;
  }
  Quadric& operator+=(const Quadric& q) {
    a00 += q.a00, a01 += q.a01, a02 += q.a02, a11 += q.a11, a12 += q.a12, a22 += q.a22;
    b0 += q.b0, b1 += q.b1, b2 += q.b2, c += q.c;
    return *this;
  }
  double operator()(const Vec3& x) const {
    const double v = x.x * (a00 * x.x + 2 * (a01 * x.y + a02 * x.z + b0)) + x.y * (a11 * x.y + 2 * (a12 * x.z + b1)) +
                     x.z * (a22 * x.z + 2 * b2) + c;
    return std::max(v, 0.0);  // rounding can make a zero error slightly negative
  }
  // The minimiser of Q by Cramer's rule; false when A is too close to singular.
  bool minimiser(Vec3& x) const {
    const double c00 = a11 * a22 - a12 * a12, c01 = a02 * a12 - a01 * a22, c02 = a01 * a12 - a02 * a11;
    const double det = a00 * c00 + a01 * c01 + a02 * c02;
    const double mean = (a00 + a11 + a22) / 3.0;
    if (!(mean > 0.0) || std::abs(det) <= kIllConditioned * mean * mean * mean) return false;
    const double c11 = a00 * a22 - a02 * a02, c12 = a01 * a02 - a00 * a12, c22 = a00 * a11 - a01 * a01;
    // x = -A^-1 b, A^-1 = adj(A) / det with the symmetric cofactors above.
    x = -Vec3(c00 * b0 + c01 * b1 + c02 * b2, c01 * b0 + c11 * b1 + c12 * b2, c02 * b0 + c12 * b1 + c22 * b2) / det;
    return std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z);
  }
};

// 16 bytes, so that the heap's sift-down touches fewer cache lines. The cost orders the queue only: the bound is
// checked again in double precision before a collapse. stamp = version(u) + version(v) at push time; versions only
// grow, so the sum is unchanged exactly when neither endpoint has changed since.
struct Candidate {
  float cost = 0;  // mm^2
  uint32_t u = 0, v = 0, stamp = 0;
};

// A 4-ary min-heap on cost: half the depth of a binary heap, with a node's four children in one or two cache lines,
// so the sift-down that dominates the queue's cost misses the cache about half as often.
class CandidateQueue {
 public:
  bool empty() const { return h_.empty(); }
  size_t size() const { return h_.size(); }
  void clear() { h_.clear(); }
  void pushUnordered(const Candidate& c) { h_.push_back(c); }  // then heapify()
  void push(const Candidate& c) {
    h_.push_back(c);
    siftUp(h_.size() - 1);
  }
  Candidate pop() {  // precondition: !empty()
    const Candidate top = h_[0];
    const Candidate last = h_.back();
    h_.pop_back();
    if (!h_.empty()) siftDown(0, last);
    return top;
  }
  template <class Keep>
  void keepOnly(Keep keep) {
    h_.erase(std::remove_if(h_.begin(), h_.end(), [&](const Candidate& c) { return !keep(c); }), h_.end());
    heapify();
  }
  void heapify() {
    for (size_t i = h_.size() / 4 + 1; i-- > 0;)
      if (i < h_.size()) siftDown(i, h_[i]);
  }

 private:
  void siftUp(size_t i) {
    const Candidate c = h_[i];
    while (i > 0) {
      const size_t parent = (i - 1) / 4;
      if (!(c.cost < h_[parent].cost)) break;
      h_[i] = h_[parent];
      i = parent;
    }
    h_[i] = c;
  }
  void siftDown(size_t i, const Candidate c) {
    const size_t n = h_.size();
    for (;;) {
      const size_t first = 4 * i + 1;
      if (first >= n) break;
      size_t best = first;
      for (size_t k = first + 1; k < std::min(first + 4, n); ++k)
        if (h_[k].cost < h_[best].cost) best = k;
      if (!(h_[best].cost < c.cost)) break;
      h_[i] = h_[best];
      i = best;
    }
    h_[i] = c;
  }
  std::vector<Candidate> h_;
};

// sin^2 of the smallest interior angle of (a, b, c) and the doubled area vector, for quality checks.
double sinMinAngleSq(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& cross) {
  const double l0 = glm::dot(b - a, b - a), l1 = glm::dot(c - b, c - b), l2 = glm::dot(a - c, a - c);
  const double prod = l0 * l1 * l2;
  if (!(prod > 0.0)) return 0.0;
  // The smallest angle faces the shortest edge: sin = |cross| * lmin / (l0 l1 l2) with lengths, not squares.
  return glm::dot(cross, cross) * std::min({l0, l1, l2}) / prod;
}

class Decimator {
 public:
  Decimator(TriMesh& mesh, const MeshAdjacency& adjacency, const DecimateParams& p)
      : mesh_(mesh), adjacency_(adjacency), p_(p) {}

  DecimateResult run() {
    DecimateResult result;
    result.trianglesBefore = mesh_.nTriangles();
    result.verticesBefore = mesh_.nVertices();
    setUp();
    const size_t target = p_.targetTriangles;  // 0: as far as maxError allows
    const double maxCost = p_.maxError > 0 ? p_.maxError * p_.maxError : HUGE_VAL;
    bool errorBoundHit = false;
    for (int pass = 0; pass < kMaxPasses && nLive_ > target && !errorBoundHit; ++pass) {
      fillQueue();
      const size_t collapsesBefore = result.collapses;
      while (!heap_.empty() && nLive_ > target) {
        if (heap_.size() > kQueueEntriesPerTriangle * nLive_) dropStaleEntries();
        const Candidate e = heap_.pop();
        if (!current(e)) continue;
        if (double(e.cost) > maxCost) {  // the queue is in order of cost: every edge left costs more
          errorBoundHit = true;
          break;
        }
        double cost = 0;
        if (collapse(e.u, e.v, maxCost, cost)) {
          ++result.collapses;
          result.maxQuadricError = std::max(result.maxQuadricError, std::sqrt(cost));
        }
      }
      heap_.clear();
      if (result.collapses == collapsesBefore) break;
    }
    compact();
    result.trianglesAfter = mesh_.nTriangles();
    result.verticesAfter = mesh_.nVertices();
    return result;
  }

 private:
  Vec3 local(uint32_t v) const { return mesh_.positions[v] - centre_; }
  // A removed triangle keeps its slot until compact(), marked in its first corner (saves a flag array's cache miss).
  bool dead(uint32_t t) const { return mesh_.triangles[t][0] == kDeadTriangle; }

  bool current(const Candidate& e) const {
    return !dead_[e.u] && !dead_[e.v] && version_[e.u] + version_[e.v] == e.stamp;
  }

  void dropStaleEntries() {
    heap_.keepOnly([&](const Candidate& e) { return current(e); });
  }

  void setUp() {
    const size_t nV = mesh_.nVertices(), nT = mesh_.nTriangles();
    centre_ = mesh_.bounds().center();
    dead_.assign(nV, 0);
    locked_.assign(nV, 0);
    version_.assign(nV, 0);
    mark_.assign(nV, 0);
    quadric_.assign(nV, Quadric());
    nLive_ = nT;

    std::vector<uint32_t> count(nV, 0);
    for (const Tri& t : mesh_.triangles)
      for (uint32_t v : t) ++count[v];
    vtris_.resize(nV);
    for (size_t v = 0; v < nV; ++v) vtris_[v].reserve(count[v]);
    for (uint32_t t = 0; t < nT; ++t)
      for (uint32_t v : mesh_.triangles[t]) vtris_[v].push_back(t);

    // Unweighted plane quadrics, so that sqrt(Q) bounds the distance to every merged plane (mm).
    for (uint32_t t = 0; t < nT; ++t) {
      const Tri& tri = mesh_.triangles[t];
      if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0]) {
        for (uint32_t v : tri) locked_[v] = 1;  // a repeated index: leave that corner of the mesh alone
        continue;
      }
      const Vec3 a = local(tri[0]), b = local(tri[1]), c = local(tri[2]);
      const Vec3 n = glm::cross(b - a, c - a);
      const double len = glm::length(n);
      if (!(len > 0.0)) continue;  // a degenerate triangle has no plane; its neighbours' planes still count
      const Vec3 unit = n / len;
      Quadric q;
      q.addPlane(unit, -glm::dot(unit, a));
      for (uint32_t v : tri) quadric_[v] += q;
    }

    // Border vertices stay (the border keeps its edges exactly), and so do vertices whose star is not one fan.
    for (uint32_t h = 0; h < adjacency_.nHalfEdges(); ++h)
      if (adjacency_.opposite(h) == kBorder) {
        const Tri& tri = mesh_.triangles[triangleOf(h)];
        locked_[tri[h % 3]] = locked_[tri[(h % 3 + 1) % 3]] = 1;
      }
    for (uint32_t v = 0; v < nV; ++v)
      if (!locked_[v] && !vtris_[v].empty() && fanSize(v) != vtris_[v].size()) locked_[v] = 1;
  }

  // Triangles reached from the first triangle of v by crossing the edges at v (both ways at a border).
  size_t fanSize(uint32_t v) const {
    const std::vector<uint32_t>& star = vtris_[v];
    const uint32_t t0 = star[0];
    auto halfEdgesAt = [&](uint32_t t, uint32_t& in, uint32_t& out) {  // the two half-edges of t touching v
      const Tri& tri = mesh_.triangles[t];
      const uint32_t i = tri[0] == v ? 0 : tri[1] == v ? 1 : 2;
      out = 3 * t + i;
      in = 3 * t + (i + 2) % 3;
    };
    size_t visited = 1;
    for (int direction = 0; direction < 2; ++direction) {
      uint32_t in = 0, out = 0;
      halfEdgesAt(t0, in, out);
      uint32_t exit = direction == 0 ? out : in;
      for (size_t steps = 0; steps <= star.size(); ++steps) {
        const uint32_t o = adjacency_.opposite(exit);
        if (o == kBorder || o == kNonManifold) break;
        const uint32_t t = triangleOf(o);
        if (t == t0) return visited;  // closed fan: walked all the way round
        ++visited;
        halfEdgesAt(t, in, out);
        exit = o == in ? out : in;
      }
    }
    return visited;
  }

  void push(uint32_t u, uint32_t v) {
    Vec3 x;
    heap_.push({float(placement(u, v, x, nullptr)), u, v, version_[u] + version_[v]});
  }

  void fillQueue() {
    heap_.clear();
    const size_t nV = mesh_.nVertices();
    for (uint32_t u = 0; u < nV; ++u) {
      if (dead_[u] || locked_[u]) continue;
      const uint32_t stamp = nextStamps(1);
      for (uint32_t t : vtris_[u]) {
        if (dead(t)) continue;
        for (uint32_t w : mesh_.triangles[t])
          if (w > u && !locked_[w] && mark_[w] != stamp) {
            mark_[w] = stamp;
            Vec3 x;
            heap_.pushUnordered({float(placement(u, w, x, nullptr)), u, w, version_[u] + version_[w]});
          }
      }
    }
    heap_.heapify();
  }

  // The quadric cost (mm^2) of merging u and v, and where the merged vertex goes (local coordinates).
  // *endpoint is set to u or v when the position is exactly that endpoint's, else to kBorder.
  double placement(uint32_t u, uint32_t v, Vec3& x, uint32_t* endpoint) const {
    Quadric q = quadric_[u];
    q += quadric_[v];
    const Vec3 pu = local(u), pv = local(v), mid = 0.5 * (pu + pv);
    if (endpoint) *endpoint = kBorder;
    if (q.minimiser(x) && glm::dot(x - mid, x - mid) <= glm::dot(pv - pu, pv - pu)) return q(x);
    // Ties go to the midpoint (flat patches), which keeps triangles rounder than an endpoint would.
    x = mid;
    double best = q(mid);
    uint32_t at = kBorder;
    if (const double cu = q(pu); cu < best) best = cu, x = pu, at = u;
    if (const double cv = q(pv); cv < best) best = cv, x = pv, at = v;
    if (endpoint) *endpoint = at;
    return best;
  }

  // n fresh consecutive mark values; the first is returned.
  uint32_t nextStamps(uint32_t n) {
    if (stamp_ > 0xffffff00u) {  // about to wrap: old marks could collide with new ones
      std::fill(mark_.begin(), mark_.end(), 0);
      stamp_ = 0;
    }
    const uint32_t first = stamp_ + 1;
    stamp_ += n;
    return first;
  }

  // Drops dead triangles from the star of v, in place; returns the live count.
  size_t prune(uint32_t v) {
    std::vector<uint32_t>& star = vtris_[v];
    star.erase(std::remove_if(star.begin(), star.end(), [&](uint32_t t) { return dead(t); }), star.end());
    return star.size();
  }

  static uint32_t third(const Tri& tri, uint32_t a, uint32_t b) {
    for (uint32_t w : tri)
      if (w != a && w != b) return w;
    return kBorder;
  }

  // Checks a collapse of edge (u, v) and does it when every guarantee holds and its quadric cost (mm^2) is at most
  // maxCost; false leaves the mesh as it was.
  bool collapse(uint32_t u, uint32_t v, double maxCost, double& cost) {
    if (locked_[u] || locked_[v]) return false;
    const size_t nu = prune(u), nv = prune(v);

    // The two triangles on the edge and their opposite vertices.
    uint32_t opp[2] = {kBorder, kBorder};
    int nEdgeTris = 0;
    for (uint32_t t : vtris_[u]) {
      const Tri& tri = mesh_.triangles[t];
      if (tri[0] != v && tri[1] != v && tri[2] != v) continue;
      if (nEdgeTris == 2) return false;
      opp[nEdgeTris++] = third(tri, u, v);
    }
    if (nEdgeTris != 2 || opp[0] == opp[1]) return false;

    // Link condition: the common neighbours of u and v are exactly the two opposite vertices.
    const uint32_t stampU = nextStamps(2), stampCommon = stampU + 1;
    for (uint32_t t : vtris_[u])
      for (uint32_t w : mesh_.triangles[t]) mark_[w] = stampU;
    for (uint32_t t : vtris_[v])
      for (uint32_t w : mesh_.triangles[t]) {
        if (w == u || w == v || (mark_[w] != stampU && mark_[w] != stampCommon)) continue;
        if (w != opp[0] && w != opp[1]) return false;
        mark_[w] = stampCommon;
      }
    // A tetrahedron passes the vertex link condition but would collapse to two coincident triangles.
    if (nu == 3 && nv == 3 && prune(opp[0]) == 3 && prune(opp[1]) == 3) return false;

    Vec3 x;
    uint32_t endpoint = kBorder;
    cost = placement(u, v, x, &endpoint);
    if (cost > maxCost) return false;

    // Geometry: no flipped, degenerate or needle triangle among those that survive with a moved corner.
    const double sinMin = std::sin(p_.minAngleDeg * std::numbers::pi / 180.0);
    const double sinMinSq = sinMin * sinMin;
    double oldWorstSq = HUGE_VAL, newWorstSq = HUGE_VAL;
    for (uint32_t s : {u, v})
      for (uint32_t t : vtris_[s]) {
        const Tri& tri = mesh_.triangles[t];
        Vec3 corner[3] = {local(tri[0]), local(tri[1]), local(tri[2])};
        const Vec3 oldCross = glm::cross(corner[1] - corner[0], corner[2] - corner[0]);
        const uint32_t other = s == u ? v : u;
        const bool onEdge = tri[0] == other || tri[1] == other || tri[2] == other;
        if (s == u || !onEdge)
          oldWorstSq = std::min(oldWorstSq, sinMinAngleSq(corner[0], corner[1], corner[2], oldCross));
        if (onEdge) continue;  // one of the edge's two triangles: removed, not moved
        for (int i = 0; i < 3; ++i)
          if (tri[i] == s) corner[i] = x;
        const Vec3 newCross = glm::cross(corner[1] - corner[0], corner[2] - corner[0]);
        const double oldLenSq = glm::dot(oldCross, oldCross), newLenSq = glm::dot(newCross, newCross);
        if (!(newLenSq > 0.0)) return false;
        if (oldLenSq > 0.0 && glm::dot(oldCross, newCross) <= p_.minNormalDot * std::sqrt(oldLenSq * newLenSq))
          return false;
        newWorstSq = std::min(newWorstSq, sinMinAngleSq(corner[0], corner[1], corner[2], newCross));
      }
    if (newWorstSq < std::max(std::min(sinMinSq, oldWorstSq), kDegenerateSin * kDegenerateSin)) return false;

    // Do it: v's triangles move to u (the edge's two are removed), u takes the merged quadric and position.
    for (uint32_t t : vtris_[v]) {
      Tri& tri = mesh_.triangles[t];
      if (tri[0] == u || tri[1] == u || tri[2] == u) {
        tri[0] = kDeadTriangle;
        --nLive_;
        continue;
      }
      for (uint32_t& w : tri)
        if (w == v) w = u;
      vtris_[u].push_back(t);
    }
    vtris_[v].clear();
    vtris_[v].shrink_to_fit();
    prune(u);  // the two edge triangles; other stars drop them when next used
    dead_[v] = 1;
    ++version_[v];
    ++version_[u];
    quadric_[u] += quadric_[v];
    if (endpoint == v)
      mesh_.positions[u] = mesh_.positions[v];
    else if (endpoint != u)
      mesh_.positions[u] = x + centre_;

    const uint32_t stamp = nextStamps(1);
    mark_[u] = stamp;
    for (uint32_t t : vtris_[u])
      for (uint32_t w : mesh_.triangles[t])
        if (mark_[w] != stamp) {
          mark_[w] = stamp;
          if (!locked_[w]) push(u, w);
        }
    return true;
  }

  // Keeps live triangles in their order and the vertices they use in theirs.
  void compact() {
    size_t nT = 0;
    for (size_t t = 0; t < mesh_.triangles.size(); ++t)
      if (!dead(t)) mesh_.triangles[nT++] = mesh_.triangles[t];
    mesh_.triangles.resize(nT);
    std::vector<char> used(mesh_.nVertices(), 0);
    for (const Tri& tri : mesh_.triangles)
      for (uint32_t w : tri) used[w] = 1;
    std::vector<uint32_t> remap(mesh_.nVertices(), kBorder);
    uint32_t nV = 0;
    for (size_t v = 0; v < used.size(); ++v)
      if (used[v]) {
        remap[v] = nV;
        mesh_.positions[nV++] = mesh_.positions[v];
      }
    mesh_.positions.resize(nV);
    for (Tri& tri : mesh_.triangles)
      for (uint32_t& w : tri) w = remap[w];
  }

  TriMesh& mesh_;
  const MeshAdjacency& adjacency_;
  const DecimateParams& p_;
  Vec3 centre_{0.0};
  std::vector<std::vector<uint32_t>> vtris_;  // live and dead triangles at each vertex; pruned on use
  std::vector<char> dead_, locked_;
  std::vector<uint32_t> version_, mark_;
  std::vector<Quadric> quadric_;
  CandidateQueue heap_;
  uint32_t stamp_ = 0;
  size_t nLive_ = 0;
};

}  // namespace

DecimateResult decimate(TriMesh& mesh, const DecimateParams& p) {
  if (!(p.maxError >= 0.0) || !std::isfinite(p.maxError))
    throw GeometryError("decimate: maxError " + std::to_string(p.maxError) + " mm is not a finite value >= 0");
  if (!(p.minAngleDeg >= 0.0 && p.minAngleDeg < 60.0))
    throw GeometryError("decimate: minAngleDeg " + std::to_string(p.minAngleDeg) + " is not in [0, 60)");
  if (!(p.minNormalDot >= -1.0 && p.minNormalDot < 1.0))
    throw GeometryError("decimate: minNormalDot " + std::to_string(p.minNormalDot) + " is not in [-1, 1)");
  mesh.validate();
  if (mesh.nVertices() >= kNonManifold)
    throw GeometryError("decimate: " + std::to_string(mesh.nVertices()) + " vertices exceed 32-bit indices");
  if (mesh.empty()) return DecimateResult{};
  const MeshAdjacency adjacency(mesh);
  if (adjacency.nNonManifoldEdges() > 0)
    throw GeometryError("decimate: the mesh has " + std::to_string(adjacency.nNonManifoldEdges()) +
                        " non-manifold edges (three or more triangles); repair it first");
  if ((p.targetTriangles == 0 || p.targetTriangles >= mesh.nTriangles()) && p.maxError == 0.0) {
    DecimateResult r;
    r.trianglesBefore = r.trianglesAfter = mesh.nTriangles();
    r.verticesBefore = r.verticesAfter = mesh.nVertices();
    return r;  // nothing asked for: not even the compaction changes the mesh
  }
  return Decimator(mesh, adjacency, p).run();
}

}  // namespace engine
