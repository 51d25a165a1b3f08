#include "cut/contour_cut.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <numeric>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include "contour_cdt.h"
#include "cut/contour_gap.h"
#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"

namespace cut {

using engine::Tri;
using engine::TriMesh;
using engine::Vec3;

namespace {

constexpr uint32_t kNone = 0xffffffffu;
// A walk may pass through a vertex that walks at most this many points before or after it passed (the
// contour lingering near the vertex); beyond, going through it again would make the contour touch itself.
constexpr uint32_t kNearWalks = 8;

double nowMs() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

uint64_t edgeKey(uint32_t a, uint32_t b) { return uint64_t(std::min(a, b)) << 32 | std::max(a, b); }

std::string at(const Vec3& p) {
  char s[96];
  std::snprintf(s, sizeof s, "(%.2f, %.2f, %.2f)", p.x, p.y, p.z);
  return s;
}

double tetVolume(const Vec3& a, const Vec3& b, const Vec3& c) { return glm::dot(a, glm::cross(b, c)) / 6.0; }

double pointSegmentDistance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  const double t = len2 > 0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return glm::length(p - (a + t * ab));
}

// max(worst, distance from x to the nearest segment seg(s) for s in ids): the segments are visited from
// *hint (the nearest one, left there) and the scan stops at the first one no farther than worst, which
// cannot raise it; the result is the full maximum all the same.
template <class Seg>
double raiseToNearest(double worst, const Vec3& x, std::span<const uint32_t> ids, const Seg& seg, size_t* hint) {
  const size_t n = ids.size(), start = hint && *hint < n ? *hint : 0;
  double best = 1e300;
  size_t nearest = start;
  for (size_t k = 0; k < n; ++k) {
    const size_t i = start + k < n ? start + k : start + k - n;
    const auto [a, b] = seg(ids[i]);
    const double d = pointSegmentDistance(x, a, b);
    if (d <= worst) {
      if (hint) *hint = i;
      return worst;
    }
    if (d < best) best = d, nearest = i;
  }
  if (hint) *hint = nearest;
  return std::max(worst, best);
}

// Parameter s in [0, 1] of the point of segment p0 p1 closest to segment q0 q1 (Ericson, 5.1.9).
double closestOnSegmentToSegment(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  const Vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = glm::dot(d1, d1), e = glm::dot(d2, d2), f = glm::dot(d2, r);
  if (a <= 0) return 0.0;
  const double c = glm::dot(d1, r);
  if (e <= 0) return std::clamp(-c / a, 0.0, 1.0);
  const double b = glm::dot(d1, d2), denom = a * e - b * b;
  double s = denom > 1e-300 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0) {
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1) {
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return s;
}

// The mesh being cut: a copy of the input with edge opposites kept up to date under local changes.
struct Work {
  std::vector<Vec3> pos;
  std::vector<Tri> tri;
  std::vector<uint32_t> opp;
  std::vector<uint32_t> parent;                                  // input triangle of each working triangle
  std::unordered_map<uint32_t, std::vector<uint32_t>> children;  // input triangle -> working triangles added
  std::unordered_set<uint32_t> modified;                         // working triangles < nT0 that changed
  uint32_t nT0 = 0, nV0 = 0;

  uint32_t origin(uint32_t t) const { return parent[t]; }
  Vec3 corner(uint32_t t, int i) const { return pos[tri[t][i]]; }
  Vec3 normal(uint32_t t) const {
    const Vec3 n = glm::cross(corner(t, 1) - corner(t, 0), corner(t, 2) - corner(t, 0));
    const double l = glm::length(n);
    return l > 0 ? n / l : Vec3(0, 0, 1);
  }
  double area(uint32_t t) const {
    return 0.5 * glm::length(glm::cross(corner(t, 1) - corner(t, 0), corner(t, 2) - corner(t, 0)));
  }
  void touch(uint32_t t) {
    if (t < nT0) modified.insert(t);
  }
  uint32_t addTriangle(const Tri& t, uint32_t from) {
    const uint32_t id = uint32_t(tri.size());
    tri.push_back(t);
    opp.insert(opp.end(), 3, engine::kBorder);
    parent.push_back(from);
    children[from].push_back(id);
    return id;
  }
  void link(uint32_t h, uint32_t o) {
    opp[h] = o;
    if (o < engine::kNonManifold) opp[o] = h;
  }
  int cornerOf(uint32_t t, uint32_t v) const {
    for (int i = 0; i < 3; ++i)
      if (tri[t][i] == v) return i;
    return -1;
  }
  // Barycentric coordinates of p projected on triangle t's plane.
  std::array<double, 3> barycentric(uint32_t t, const Vec3& p) const {
    const Vec3 a = corner(t, 0), v0 = corner(t, 1) - a, v1 = corner(t, 2) - a, v2 = p - a;
    const double d00 = glm::dot(v0, v0), d01 = glm::dot(v0, v1), d11 = glm::dot(v1, v1);
    const double d20 = glm::dot(v2, v0), d21 = glm::dot(v2, v1), den = d00 * d11 - d01 * d01;
    if (!(den > 0)) return {1.0 / 3, 1.0 / 3, 1.0 / 3};
    const double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
    return {1.0 - v - w, v, w};
  }
  // The working triangle among those of input triangle `from` that holds p (they are coplanar).
  uint32_t locate(uint32_t from, const Vec3& p) const {
    uint32_t best = from;
    auto b = barycentric(from, p);
    double score = std::min({b[0], b[1], b[2]});
    auto it = children.find(from);
    if (it == children.end()) return best;
    for (uint32_t t : it->second) {
      b = barycentric(t, p);
      const double s = std::min({b[0], b[1], b[2]});
      if (s > score) score = s, best = t;
    }
    return best;
  }
  // Triangles around v, starting at f (which holds v), in fan order.
  void fan(uint32_t v, uint32_t f, std::vector<uint32_t>& out) const {
    out.clear();
    const int k = cornerOf(f, v);
    if (k < 0) return;
    const uint32_t h0 = 3 * f + uint32_t(k);
    uint32_t h = h0;
    for (int guard = 0; guard < 4096; ++guard) {
      out.push_back(engine::triangleOf(h));
      const uint32_t o = opp[engine::prevHalfEdge(h)];
      if (o >= engine::kNonManifold) break;
      h = o;
      if (h == h0) return;
    }
    h = h0;
    for (int guard = 0; guard < 4096; ++guard) {
      const uint32_t o = opp[h];
      if (o >= engine::kNonManifold) return;
      h = engine::nextHalfEdge(o);
      out.push_back(engine::triangleOf(h));
    }
  }
};

// A point of the contour: an existing vertex, a point on an edge, or a traced point inside a triangle.
enum class NodeKind : uint8_t { Vertex, Edge, Inside };
struct Node {
  NodeKind kind = NodeKind::Inside;
  uint32_t a = 0, b = 0;  // Vertex: a; Edge: the edge's endpoints; Inside: a = traced point index
  Vec3 p{0.0};
  uint32_t seg = 0;     // traced segment it came from (for the deviation measure)
  uint32_t id = kNone;  // vertex id once inserted
};
// The stretch of contour between two nodes lies in one triangle, or runs along an existing edge.
struct Gap {
  uint32_t triangle = kNone;
  bool alongEdge = false;
};

struct SegmentWalk {
  std::vector<Node> crossings;
  std::vector<Gap> gaps;  // crossings.size() + 1
};

// One traced contour on one surface (the outer, or for solid cuts also the inner).
struct Track {
  std::vector<Vec3> points;
  std::vector<uint32_t> triangle;  // working triangle of each point
  std::vector<SegmentWalk> walks;  // walks[i]: points[i] -> points[i + 1] (the last closes a closed contour)
  std::unordered_map<uint32_t, std::vector<uint32_t>> pointsIn;     // working triangle -> point indices
  std::unordered_map<uint32_t, std::vector<uint32_t>> touched;      // working triangle -> walks crossing it
  std::unordered_map<uint32_t, std::vector<uint32_t>> vertexWalks;  // vertex -> walks passing through it
  std::set<uint32_t> dirty;
  // After finish's sampling:
  std::vector<Node> nodes;  // the vertex contour
  std::vector<Gap> gaps;    // gaps[k]: nodes[k] -> nodes[k + 1] (cyclic when closed)
  bool closed = false, endsOnBorder = false;
  std::vector<uint32_t> region;  // the fragment side's triangles
  std::vector<uint32_t> loop;    // vertex ids in order
};

}  // namespace

struct ContourCutSession::Impl {
  const CutTarget& target;
  const engine::AabbTree& tree;
  ContourCutParams params;
  Work work;
  Track tracks[2];
  int nTracks = 1;
  double tau = 0, delta = 0;
  Vec3 direction{0.0};
  ContourCutReport report;
  double tProject = 0, tRefine = 0, tIntersect = 0;
  bool finished = false;
  std::vector<uint32_t> fanScratch;

  Impl(const CutTarget& t, const engine::AabbTree& tr, const ContourCutParams& p) : target(t), tree(tr), params(p) {
    const TriMesh& mesh = t.mesh();
    if (!(p.tau > 0) || !std::isfinite(p.tau)) throw CutError("tau must be a positive number of mm");
    if (mesh.empty()) throw CutError("the mesh is empty");
    const engine::MeshAdjacency& adjacency = t.adjacency();
    if (adjacency.nNonManifoldEdges() > 0)
      throw CutError("the mesh has " + std::to_string(adjacency.nNonManifoldEdges()) +
                     " non-manifold edges; repair it first (skullcut repair)");
    if (!adjacency.isConsistentlyOriented())
      throw CutError("the mesh is not consistently oriented; repair it first (skullcut repair)");
    if (p.solid) {
      if (!adjacency.isClosed()) throw CutError("a solid cut needs a closed mesh");
      const double l = glm::length(p.direction);
      if (!(l > 0) || !std::isfinite(l)) throw CutError("a solid cut needs a non-zero blade direction");
      direction = p.direction / l;
      nTracks = 2;
    }
    tau = p.tau;
    delta = 5.0 * tau * tau;
    // Room to grow, so that the cut never copies the whole mesh to append a vertex or a triangle.
    const size_t extraV = mesh.nVertices() / 16 + 4096, extraT = mesh.nTriangles() / 16 + 8192;
    work.pos.reserve(mesh.nVertices() + extraV);
    work.pos.assign(mesh.positions.begin(), mesh.positions.end());
    work.tri.reserve(mesh.nTriangles() + extraT);
    work.tri.assign(mesh.triangles.begin(), mesh.triangles.end());
    work.opp.reserve(3 * (mesh.nTriangles() + extraT));
    work.parent.reserve(mesh.nTriangles() + extraT);
    work.parent.resize(mesh.nTriangles());
    std::iota(work.parent.begin(), work.parent.end(), 0u);
    stamp.assign(work.tri.capacity(), 0);  // the searches' marks, allocated before the blade lifts
    work.nT0 = uint32_t(mesh.nTriangles());
    work.nV0 = uint32_t(mesh.nVertices());
    work.opp.resize(adjacency.nHalfEdges());  // within the reserved capacity
    for (size_t h = 0; h < work.opp.size(); ++h) work.opp[h] = adjacency.opposite(uint32_t(h));
    report.tau = tau;
    report.upsilon = tau;
    report.delta = delta;
    report.solid = p.solid;
    report.inputVolume = t.volume();
  }

  // === Refinement (3.3.2): split edge i of t at its midpoint, and the triangle across it.
  void split(uint32_t t, int i) {
    const Tri T = work.tri[t];
    const uint32_t a = T[i], b = T[(i + 1) % 3], c = T[(i + 2) % 3];
    const uint32_t hab = 3 * t + uint32_t(i);
    const uint32_t oBc = work.opp[3 * t + uint32_t((i + 1) % 3)], oCa = work.opp[3 * t + uint32_t((i + 2) % 3)];
    const uint32_t ho = work.opp[hab];
    const uint32_t m = uint32_t(work.pos.size());
    work.pos.push_back(0.5 * (work.pos[a] + work.pos[b]));
    const uint32_t from = work.origin(t);
    work.touch(t);
    work.tri[t] = {a, m, c};
    const uint32_t t2 = work.addTriangle({m, b, c}, from);
    work.link(3 * t + 1, 3 * t2 + 2);  // m->c with c->m
    work.link(3 * t + 2, oCa);
    work.link(3 * t2 + 1, oBc);
    uint32_t u = kNone, u2 = kNone;
    if (ho < engine::kNonManifold) {
      u = engine::triangleOf(ho);
      const int j = int(ho % 3);
      const Tri U = work.tri[u];
      const uint32_t d = U[(j + 2) % 3];  // U[j] = b, U[j+1] = a
      const uint32_t oAd = work.opp[3 * u + uint32_t((j + 1) % 3)], oDb = work.opp[3 * u + uint32_t((j + 2) % 3)];
      const uint32_t fromU = work.origin(u);
      work.touch(u);
      work.tri[u] = {b, m, d};
      u2 = work.addTriangle({m, a, d}, fromU);
      work.link(3 * u + 1, 3 * u2 + 2);  // m->d with d->m
      work.link(3 * u + 2, oDb);
      work.link(3 * u2 + 1, oAd);
      work.link(3 * t + 0, 3 * u2 + 0);  // a->m with m->a
      work.link(3 * t2 + 0, 3 * u + 0);  // m->b with b->m
    } else {
      work.opp[3 * t + 0] = engine::kBorder;
      work.opp[3 * t2 + 0] = engine::kBorder;
    }
    ++report.refinementSplits;
    for (int k = 0; k < nTracks; ++k) {
      Track& track = tracks[k];
      for (auto [old, added] : {std::pair{t, t2}, std::pair{u, u2}}) {
        if (old == kNone) continue;
        if (auto it = track.touched.find(old); it != track.touched.end()) {
          track.dirty.insert(it->second.begin(), it->second.end());
          track.touched.erase(it);
        }
        auto it = track.pointsIn.find(old);
        if (it == track.pointsIn.end()) continue;
        std::vector<uint32_t> points = std::move(it->second);
        track.pointsIn.erase(it);
        for (uint32_t pi : points) {
          const auto b0 = work.barycentric(old, track.points[pi]), b1 = work.barycentric(added, track.points[pi]);
          const uint32_t in = std::min({b1[0], b1[1], b1[2]}) > std::min({b0[0], b0[1], b0[2]}) ? added : old;
          track.triangle[pi] = in;
          track.pointsIn[in].push_back(pi);
        }
      }
    }
  }

  // Splits the triangle holding point pi until its area is at most delta.
  void refine(Track& track, uint32_t pi) {
    for (int guard = 0; guard < 64; ++guard) {
      const uint32_t t = track.triangle[pi];
      if (work.area(t) <= delta) return;
      int best = -1;
      double shortest = 1e300;
      for (int i = 0; i < 3; ++i) {
        const Vec3 mid = 0.5 * (work.corner(t, i) + work.corner(t, (i + 1) % 3));
        const double l = glm::length(work.corner(t, (i + 2) % 3) - mid);
        // No split that makes an edge shorter than tau: the halves, the median, the neighbour's median.
        if (glm::length(work.corner(t, i) - mid) < tau || l < tau) continue;
        const uint32_t o = work.opp[3 * t + uint32_t(i)];
        if (o < engine::kNonManifold &&
            glm::length(work.pos[work.tri[engine::triangleOf(o)][(o % 3 + 2) % 3]] - mid) < tau)
          continue;
        if (l < shortest) shortest = l, best = i;
      }
      if (best < 0) return;
      split(t, best);
    }
  }

  // A crossing that does not take an end of its edge keeps tau/2 from it (1e-3 of the edge at least):
  // a new edge that short would be a sliver; the crossing moves by less than tau/2 along the edge.
  double clampOnEdge(uint32_t x, uint32_t y, double s) const {
    const double len = glm::length(work.pos[y] - work.pos[x]);
    const double margin = std::clamp(0.5 * tau / std::max(len, 1e-300), 1e-3, 0.5);
    return std::clamp(s, margin, 1 - margin);
  }

  // === Intersection points (3.3.3): walk over the surface from point i to the next one.
  SegmentWalk walk(const Track& track, uint32_t i) {
    const uint32_t j = (i + 1) % uint32_t(track.points.size());
    const Vec3 s0 = track.points[i], s1 = track.points[j];
    const uint32_t goal = track.triangle[j];
    SegmentWalk out;
    Vec3 p = s0;
    uint32_t t = track.triangle[i], atVertex = kNone;
    int excluded = -1;
    std::vector<uint32_t> visited;  // vertices this walk passed: never snapped to twice
    std::vector<uint32_t> crossed;  // triangles crossed since the last vertex
    auto snap = [&](const Vec3& e, std::initializer_list<uint32_t> candidates) {
      uint32_t best = kNone;
      double bestDistance = tau;
      for (uint32_t w : candidates) {
        if (std::find(visited.begin(), visited.end(), w) != visited.end()) continue;
        if (auto it = track.vertexWalks.find(w); it != track.vertexWalks.end()) {
          bool far = false;  // passed by a walk that is not a neighbour of this one: it would touch itself
          const uint32_t n = uint32_t(track.points.size());
          for (uint32_t other : it->second) {
            const uint32_t d = other > i ? other - i : i - other;
            far |= std::min(d, n - d) > kNearWalks;
          }
          if (far) continue;
        }
        const double d = glm::length(work.pos[w] - e);
        if (d < bestDistance && pointSegmentDistance(work.pos[w], s0, s1) < tau) bestDistance = d, best = w;
      }
      return best;
    };
    for (int step = 0; step < 20000; ++step) {
      if (atVertex == kNone) {
        if (t == goal) {
          out.gaps.push_back({t, false});
          return out;
        }
        if (std::find(crossed.begin(), crossed.end(), t) != crossed.end()) {
          // Circling round a vertex (the segment passes right over it): go through that vertex.
          uint32_t w = kNone;
          double nearest = 1e300;
          for (int k = 0; k < 3; ++k) {
            const uint32_t c = work.tri[t][k];
            const double d = pointSegmentDistance(work.pos[c], s0, s1);
            if (d < nearest && std::find(visited.begin(), visited.end(), c) == visited.end()) nearest = d, w = c;
          }
          if (w == kNone) {
            throw CutError("the contour cannot be followed over the surface near " + at(p));
          }
          out.gaps.push_back({t, false});
          out.crossings.push_back({NodeKind::Vertex, w, 0, work.pos[w], i, kNone});
          atVertex = w;
          visited.push_back(w);
          crossed.clear();
          continue;
        }
        crossed.push_back(t);
        // Leave t: clip the ray from p towards q (in t's plane) against t's edges.
        const Vec3 n = work.normal(t);
        Vec3 d = s1 - p;
        d -= glm::dot(d, n) * n;
        int exitEdge = -1;
        double exitS = 1e300;
        for (int k = 0; k < 3; ++k) {
          if (k == excluded) continue;
          const Vec3 x = work.corner(t, k), y = work.corner(t, (k + 1) % 3);
          const Vec3 inward = glm::cross(n, y - x);
          const double speed = glm::dot(d, inward);
          if (!(speed < 0)) continue;
          const double s = std::max(glm::dot(p - x, inward), 0.0) / -speed;
          if (s < exitS) exitS = s, exitEdge = k;
        }
        if (exitEdge < 0 || exitS >= 1.0 - 1e-9) {
          // q lies in t (projected), but was located in the goal triangle next to it: it is on their
          // shared edge or vertex, where the contour passes from one to the other.
          int shared = -1;
          for (int k = 0; k < 3 && shared < 0; ++k) {
            const uint32_t o = work.opp[3 * t + uint32_t(k)];
            if (o < engine::kNonManifold && engine::triangleOf(o) == goal) shared = k;
          }
          if (shared >= 0) {
            const uint32_t x = work.tri[t][shared], y = work.tri[t][(shared + 1) % 3];
            const double s = clampOnEdge(x, y, closestOnSegmentToSegment(work.pos[x], work.pos[y], s1, s1));
            const Vec3 e = work.pos[x] + s * (work.pos[y] - work.pos[x]);
            out.gaps.push_back({t, false});
            const uint32_t w = snap(e, {x, y});
            if (w != kNone) {
              out.crossings.push_back({NodeKind::Vertex, w, 0, work.pos[w], i, kNone});
            } else {
              out.crossings.push_back({NodeKind::Edge, x, y, e, i, kNone});
            }
            out.gaps.push_back({goal, false});
            return out;
          }
          for (int k = 0; k < 3; ++k) {
            const uint32_t w = work.tri[t][k];
            if (work.cornerOf(goal, w) < 0 || glm::length(work.pos[w] - s1) >= tau) continue;
            out.gaps.push_back({t, false});
            out.crossings.push_back({NodeKind::Vertex, w, 0, work.pos[w], i, kNone});
            out.gaps.push_back({goal, false});
            return out;
          }
        }
        if (exitEdge < 0) {  // q lies straight above p: leave through the edge nearest to q
          double nearest = 1e300;
          for (int k = 0; k < 3; ++k) {
            if (k == excluded) continue;
            const double dist = pointSegmentDistance(s1, work.corner(t, k), work.corner(t, (k + 1) % 3));
            if (dist < nearest) nearest = dist, exitEdge = k;
          }
        }
        const uint32_t x = work.tri[t][exitEdge], y = work.tri[t][(exitEdge + 1) % 3],
                       c = work.tri[t][(exitEdge + 2) % 3];
        const double s = clampOnEdge(x, y, closestOnSegmentToSegment(work.pos[x], work.pos[y], s0, s1));
        const Vec3 e = work.pos[x] + s * (work.pos[y] - work.pos[x]);
        out.gaps.push_back({t, false});
        const uint32_t w = snap(e, {x, y, c});
        if (w != kNone) {
          out.crossings.push_back({NodeKind::Vertex, w, 0, work.pos[w], i, kNone});
          atVertex = w;
          visited.push_back(w);
          continue;  // t holds w
        }
        const uint32_t o = work.opp[3 * t + uint32_t(exitEdge)];
        if (o >= engine::kNonManifold) throw CutError("the contour leaves the mesh over its border near " + at(e));
        out.crossings.push_back({NodeKind::Edge, x, y, e, i, kNone});
        t = engine::triangleOf(o);
        excluded = int(o % 3);
        p = e;
      } else {
        const uint32_t v = atVertex;
        work.fan(v, t, fanScratch);
        if (std::find(fanScratch.begin(), fanScratch.end(), goal) != fanScratch.end()) {
          out.gaps.push_back({goal, false});
          return out;
        }
        // The fan triangle whose wedge at v holds the direction to q; else the one whose far edge is nearest.
        uint32_t best = kNone;
        double bestScore = 1e300;
        bool bestInWedge = false;
        for (uint32_t g : fanScratch) {
          const int k = work.cornerOf(g, v);
          const Vec3 x = work.corner(g, (k + 1) % 3), y = work.corner(g, (k + 2) % 3), n = work.normal(g);
          Vec3 qp = s1 - work.pos[v];
          qp -= glm::dot(qp, n) * n;
          const bool inWedge =
              glm::dot(glm::cross(x - work.pos[v], qp), n) >= 0 && glm::dot(glm::cross(qp, y - work.pos[v]), n) >= 0;
          const double sx = closestOnSegmentToSegment(x, y, work.pos[v], s1);
          const double score = pointSegmentDistance(x + sx * (y - x), work.pos[v], s1);
          if ((inWedge && !bestInWedge) || (inWedge == bestInWedge && score < bestScore))
            best = g, bestScore = score, bestInWedge = inWedge;
        }
        if (best == kNone)
          throw CutError("the contour cannot be followed over the surface (no fan) near " + at(work.pos[v]));
        const uint32_t g = best;
        const int k = work.cornerOf(g, v);
        const uint32_t x = work.tri[g][(k + 1) % 3], y = work.tri[g][(k + 2) % 3];
        const double s = clampOnEdge(x, y, closestOnSegmentToSegment(work.pos[x], work.pos[y], s0, s1));
        const Vec3 e = work.pos[x] + s * (work.pos[y] - work.pos[x]);
        const uint32_t w = snap(e, {x, y});
        if (w != kNone) {
          out.gaps.push_back({g, true});
          out.crossings.push_back({NodeKind::Vertex, w, 0, work.pos[w], i, kNone});
          atVertex = w;
          visited.push_back(w);
          t = g;
          continue;
        }
        out.gaps.push_back({g, false});
        const uint32_t o = work.opp[3 * g + uint32_t((k + 1) % 3)];
        if (o >= engine::kNonManifold) throw CutError("the contour leaves the mesh over its border near " + at(e));
        out.crossings.push_back({NodeKind::Edge, x, y, e, i, kNone});
        t = engine::triangleOf(o);
        excluded = int(o % 3);
        p = e;
        atVertex = kNone;
      }
    }
    throw CutError("the contour cannot be followed over the surface near " + at(s0));
  }

  void storeWalk(Track& track, uint32_t i, SegmentWalk w) {
    for (const Gap& g : w.gaps) track.touched[g.triangle].push_back(i);
    if (i < track.walks.size())
      for (const Node& n : track.walks[i].crossings)
        if (n.kind == NodeKind::Vertex) {
          auto& v = track.vertexWalks[n.a];
          v.erase(std::remove(v.begin(), v.end(), i), v.end());
        }
    for (const Node& n : w.crossings)
      if (n.kind == NodeKind::Vertex) track.vertexWalks[n.a].push_back(i);
    if (track.walks.size() <= i) track.walks.resize(i + 1);
    track.walks[i] = std::move(w);
  }

  void rewalkDirty(Track& track) {
    while (!track.dirty.empty()) {
      const uint32_t i = *track.dirty.begin();
      track.dirty.erase(track.dirty.begin());
      if (i >= track.walks.size()) continue;
      ++report.rewalks;
      try {
        storeWalk(track, i, walk(track, i));
      } catch (...) {
        track.dirty.insert(i);
        throw;
      }
    }
  }

  Vec3 project(const Vec3& p, uint32_t& triangle) const {
    const auto c = tree.closestPoint(p, params.maxOffSurface);
    if (!c)
      throw CutError("the contour leaves the surface: " + at(p) + " is farther than " +
                     std::to_string(params.maxOffSurface) + " mm from it");
    triangle = work.locate(c->triangle, c->point);
    return c->point;
  }

  void addTo(Track& track, const Vec3& p, uint32_t triangle) {
    const uint32_t pi = uint32_t(track.points.size());
    track.points.push_back(p);
    track.triangle.push_back(triangle);
    track.pointsIn[triangle].push_back(pi);
    double t0 = nowMs();
    refine(track, pi);
    double t1 = nowMs();
    tRefine += t1 - t0;
    try {
      rewalkDirty(track);
      if (pi > 0) storeWalk(track, pi - 1, walk(track, pi - 1));
    } catch (...) {
      auto& in = track.pointsIn[track.triangle[pi]];
      in.erase(std::remove(in.begin(), in.end(), pi), in.end());
      track.points.pop_back();
      track.triangle.pop_back();
      if (track.walks.size() > (pi > 0 ? pi - 1 : 0)) track.walks.resize(pi > 0 ? pi - 1 : 0);
      tIntersect += nowMs() - t1;
      throw;
    }
    tIntersect += nowMs() - t1;
  }

  void addPoint(const Vec3& raw) {
    if (finished) throw CutError("the contour cut is already finished");
    if (!std::isfinite(raw.x) || !std::isfinite(raw.y) || !std::isfinite(raw.z))
      throw CutError("a contour point is not a finite number");
    const double t0 = nowMs();
    uint32_t outerTri = 0, innerTri = 0;
    const Vec3 outer = project(raw, outerTri);
    Vec3 inner{0.0};
    if (params.solid) {
      const Vec3 n = work.normal(outerTri);
      if (glm::dot(n, direction) >= 0)
        throw CutError("the blade direction points out of the bone at " + at(outer) + "; reverse --direction");
      const auto hit = tree.rayCast(outer, direction, 1e-6 * std::max(1.0, glm::length(outer)));
      if (!hit) throw CutError("the blade direction finds no inner surface beyond " + at(outer));
      const TriMesh& mesh = target.mesh();
      const Tri& ht = mesh.triangles[hit->triangle];
      inner = (1 - hit->u - hit->v) * mesh.positions[ht[0]] + hit->u * mesh.positions[ht[1]] +
              hit->v * mesh.positions[ht[2]];
      innerTri = work.locate(hit->triangle, inner);
      if (glm::dot(work.normal(innerTri), direction) <= 0)
        throw CutError("the blade direction does not leave the bone wall beyond " + at(outer));
    }
    tProject += nowMs() - t0;
    addTo(tracks[0], outer, outerTri);
    if (params.solid) {
      try {
        addTo(tracks[1], inner, innerTri);
      } catch (...) {
        // keep the two tracks in step: forget the outer point too
        Track& t = tracks[0];
        const uint32_t pi = uint32_t(t.points.size() - 1);
        auto& in = t.pointsIn[t.triangle[pi]];
        in.erase(std::remove(in.begin(), in.end(), pi), in.end());
        t.points.pop_back();
        t.triangle.pop_back();
        if (pi > 0) t.walks.resize(pi - 1);
        throw;
      }
    }
  }

  bool isBorderVertex(uint32_t v, uint32_t f) const {
    const int k = work.cornerOf(f, v);
    if (k < 0) return false;
    const uint32_t h0 = 3 * f + uint32_t(k);
    uint32_t h = h0;
    for (int guard = 0; guard < 4096; ++guard) {
      const uint32_t o = work.opp[engine::prevHalfEdge(h)];
      if (o >= engine::kNonManifold) return true;
      h = o;
      if (h == h0) return false;
    }
    return false;
  }

  // === Sampling (3.3.4): Douglas-Peucker between intersection points; the vertex contour of a track.
  void sample(Track& track) {
    const uint32_t n = uint32_t(track.points.size());
    // The fine contour: traced points and the crossings between them.
    std::vector<Node> fine;
    std::vector<Gap> gaps;
    const uint32_t nWalks = track.closed ? n : n - 1;
    for (uint32_t i = 0; i < n; ++i) {
      fine.push_back({NodeKind::Inside, i, 0, track.points[i], i, kNone});
      if (i >= nWalks) break;
      const SegmentWalk& w = track.walks[i];
      for (size_t k = 0; k < w.crossings.size(); ++k) {
        gaps.push_back(w.gaps[k]);
        fine.push_back(w.crossings[k]);
      }
      gaps.push_back(w.gaps.back());
    }
    // gaps.size() == fine.size() when closed (the last gap returns to fine[0]), fine.size() - 1 when open.
    // Open contours: ends within tau of the border move onto it.
    if (!track.closed) {
      bool onBorder[2] = {false, false};
      for (int end = 0; end < 2; ++end) {
        Node& node = end == 0 ? fine.front() : fine.back();
        const uint32_t t = end == 0 ? gaps.front().triangle : gaps.back().triangle;
        double best = tau;
        Node moved;
        for (int k = 0; k < 3; ++k) {
          if (work.opp[3 * t + uint32_t(k)] != engine::kBorder) continue;
          const uint32_t x = work.tri[t][k], y = work.tri[t][(k + 1) % 3];
          const Vec3 ex = work.pos[x], ey = work.pos[y];
          const double len2 = glm::dot(ey - ex, ey - ex);
          const double s = std::clamp(glm::dot(node.p - ex, ey - ex) / len2, 0.0, 1.0);
          const Vec3 e = ex + s * (ey - ex);
          const double d = glm::length(e - node.p);
          if (d >= best) continue;
          best = d;
          moved = {NodeKind::Edge, x, y, e, node.seg, kNone};
          for (uint32_t w : {x, y})
            if (glm::length(work.pos[w] - e) < tau) moved = {NodeKind::Vertex, w, 0, work.pos[w], node.seg, kNone};
        }
        for (int k = 0; k < 3; ++k) {  // a border vertex of t (its triangle may touch the border only there)
          const uint32_t w = work.tri[t][k];
          const double d = glm::length(work.pos[w] - node.p);
          if (d >= best || !isBorderVertex(w, t)) continue;
          best = d;
          moved = {NodeKind::Vertex, w, 0, work.pos[w], node.seg, kNone};
        }
        if (best < tau) {
          node = moved;
          onBorder[end] = true;
        }
      }
      track.endsOnBorder = onBorder[0] && onBorder[1];
    }
    // A closed contour starts at a crossing, so that what lingers at a vertex is not split by the start.
    if (track.closed) {
      size_t r = 0;
      for (size_t k = 0; k < fine.size(); ++k)
        if (fine[k].kind == NodeKind::Edge) {
          r = k;
          break;
        }
      std::rotate(fine.begin(), fine.begin() + long(r), fine.end());
      std::rotate(gaps.begin(), gaps.begin() + long(r), gaps.end());
    }
    // Merge nodes that coincide (a traced point on an edge it crosses): keep the vertex or edge point.
    // Where the contour comes back to a vertex it passed, staying within tau of it, it stays there.
    {
      const double eps = 1e-4 * tau;
      auto rank = [](const Node& x) { return x.kind == NodeKind::Vertex ? 2 : (x.kind == NodeKind::Edge ? 1 : 0); };
      std::vector<Node> f2;
      std::vector<Gap> g2;
      std::unordered_map<uint32_t, size_t> vertexAt;
      for (size_t k = 0; k < fine.size(); ++k) {
        if (!f2.empty() && glm::length(fine[k].p - f2.back().p) < eps &&
            !(fine[k].kind == NodeKind::Vertex && f2.back().kind == NodeKind::Vertex && fine[k].a != f2.back().a)) {
          if (rank(fine[k]) > rank(f2.back())) f2.back() = fine[k];
          if (f2.back().kind == NodeKind::Vertex) vertexAt[f2.back().a] = f2.size() - 1;
          continue;  // the gap k-1 (between them) is dropped by not pushing it
        }
        if (fine[k].kind == NodeKind::Vertex) {
          auto it = vertexAt.find(fine[k].a);
          if (it != vertexAt.end() && it->second < f2.size() && f2[it->second].kind == NodeKind::Vertex &&
              f2[it->second].a == fine[k].a) {
            const size_t j = it->second;
            bool near = true;
            for (size_t i = j + 1; i < f2.size() && near; ++i) near = glm::length(f2[i].p - fine[k].p) < tau;
            if (near) {
              f2.resize(j + 1);
              g2.resize(j);
              continue;  // the next gap pushed is the one after this visit of the vertex
            }
          }
        }
        if (k > 0) g2.push_back(gaps[k - 1]);
        f2.push_back(fine[k]);
        if (fine[k].kind == NodeKind::Vertex) vertexAt[fine[k].a] = f2.size() - 1;
      }
      if (track.closed) {
        g2.push_back(gaps.back());
        if (f2.size() > 1 && glm::length(f2.back().p - f2.front().p) < eps) {
          if (rank(f2.back()) > rank(f2.front())) f2.front() = f2.back();
          f2.pop_back();
          g2.pop_back();  // the zero-length gap back to the first node
        }
      }
      fine.swap(f2);
      gaps.swap(g2);
    }
    const size_t m = fine.size();
    std::vector<uint8_t> keep(m, 0);
    std::vector<size_t> anchors;
    for (size_t k = 0; k < m; ++k)
      if (fine[k].kind != NodeKind::Inside) anchors.push_back(k);
    if (!track.closed) {
      keep[0] = keep[m - 1] = 1;
      if (anchors.empty() || anchors.front() != 0) anchors.insert(anchors.begin(), 0);
      if (anchors.back() != m - 1) anchors.push_back(m - 1);
    } else if (anchors.size() < 2) {
      const size_t first = anchors.empty() ? 0 : anchors[0];
      size_t far = first;
      double farthest = -1;
      for (size_t k = 0; k < m; ++k) {
        const double d = glm::length(fine[k].p - fine[first].p);
        if (d > farthest) farthest = d, far = k;
      }
      anchors = {std::min(first, far), std::max(first, far)};
    }
    for (size_t a : anchors) keep[a] = 1;
    const double upsilon = tau;
    auto douglasPeucker = [&](size_t from, size_t to) {  // indices mod m, from < to (to may exceed m)
      std::vector<std::pair<size_t, size_t>> stack{{from, to}};
      while (!stack.empty()) {
        const auto [a, b] = stack.back();
        stack.pop_back();
        if (b <= a + 1) continue;
        double worst = upsilon;
        size_t at = 0;
        for (size_t k = a + 1; k < b; ++k) {
          const double d = pointSegmentDistance(fine[k % m].p, fine[a % m].p, fine[b % m].p);
          if (d > worst) worst = d, at = k;
        }
        if (at == 0) continue;
        keep[at % m] = 1;
        stack.push_back({a, at});
        stack.push_back({at, b});
      }
    };
    for (size_t k = 0; k + 1 < anchors.size(); ++k) douglasPeucker(anchors[k], anchors[k + 1]);
    if (track.closed) douglasPeucker(anchors.back(), anchors.front() + m);
    // A closed contour needs three points at least.
    if (track.closed) {
      for (int guard = 0; guard < 2 && std::count(keep.begin(), keep.end(), uint8_t(1)) < 3; ++guard) {
        double worst = -1;
        size_t at = 0;
        std::vector<size_t> kept;
        for (size_t k = 0; k < m; ++k)
          if (keep[k]) kept.push_back(k);
        for (size_t s = 0; s < kept.size(); ++s) {
          const size_t a = kept[s], b = s + 1 < kept.size() ? kept[s + 1] : kept[0] + m;
          for (size_t k = a + 1; k < b; ++k) {
            const double d = pointSegmentDistance(fine[k % m].p, fine[a].p, fine[b % m].p);
            if (d > worst) worst = d, at = k % m;
          }
        }
        if (worst < 0) break;
        keep[at] = 1;
      }
      if (std::count(keep.begin(), keep.end(), uint8_t(1)) < 3)
        throw CutError("the closed contour is too small for tau: it has fewer than three points");
    }
    // The vertex contour: kept nodes; the gap after each is the fine gap after it (its stretch's triangle).
    track.nodes.clear();
    track.gaps.clear();
    for (size_t k = 0; k < m; ++k) {
      if (!keep[k]) continue;
      track.nodes.push_back(fine[k]);
      if (k < gaps.size()) track.gaps.push_back(gaps[k]);
    }
    if (!track.closed) track.gaps.resize(track.nodes.size() - 1);
    // Samples that lie on an edge of their triangle become edge points of that edge.
    for (size_t k = 0; k < track.nodes.size(); ++k) {
      Node& node = track.nodes[k];
      if (node.kind != NodeKind::Inside) continue;
      ++report.samples;
      const uint32_t t = track.gaps[std::min(k, track.gaps.size() - 1)].triangle;
      for (int e = 0; e < 3; ++e) {
        const uint32_t x = work.tri[t][e], y = work.tri[t][(e + 1) % 3];
        if (pointSegmentDistance(node.p, work.pos[x], work.pos[y]) < 1e-3 * tau) {
          const double s = closestOnSegmentToSegment(work.pos[x], work.pos[y], node.p, node.p);
          node = {NodeKind::Edge, x, y, work.pos[x] + s * (work.pos[y] - work.pos[x]), node.seg, kNone};
          break;
        }
      }
    }
    report.tracedPoints += n;
  }

  // === Short segments: no new edge shorter than tau (DESIGN.md). Where two consecutive nodes of a vertex
  // contour come closer than tau (crossings of two edges near a thin corner that lies farther than tau
  // from the traced contour), a new node lies within tau of an end of its edge, or a chord's triangle
  // cannot be re-triangulated without a short edge (chordEdgesOk), the stretch around them is re-routed:
  // each crossing may slide along its edge or move onto one of its ends, and consecutive crossings of
  // edges sharing a corner may merge into it, as long as the vertex contour stays within tau of the
  // traced one and every new edge there is tau long at least (rerouteStretch). Cost: a dynamic programme
  // over about a hundred options a node at most, for the short stretches only.
  size_t rerouted = 0;  // stretches of the vertex contour re-routed
  // Where a re-routed contour failed to insert (it crossed or touched itself): left as sampled, not taken.
  std::unordered_set<uint32_t> frozenTriangles, frozenVertices;
  uint32_t failedTriangle = kNone, failedVertex = kNone;
  bool insertApplied = false;  // insert() has begun to change the working mesh

  // Corners of the triangles on node n's edge (Edge nodes) or holding it (Inside nodes); before and after
  // are the triangles of the contour's stretches before and after n.
  void cornersAround(const Node& node, uint32_t before, uint32_t after, std::vector<uint32_t>& out) const {
    out.clear();
    const std::array<uint32_t, 2> t = trianglesAround(node, before, after);
    for (uint32_t f : t)
      if (f != kNone)
        for (uint32_t v : work.tri[f]) out.push_back(v);
  }
  // The working triangles (one or two) that node n lies in: both triangles of its edge, or the one it is
  // inside. None for a vertex.
  std::array<uint32_t, 2> trianglesAround(const Node& n, uint32_t before, uint32_t after) const {
    std::array<uint32_t, 2> out{kNone, kNone};
    if (n.kind == NodeKind::Vertex) return out;
    for (uint32_t t : {after, before}) {
      if (t == kNone) continue;
      if (n.kind == NodeKind::Inside) return {t, kNone};
      for (int i = 0; i < 3; ++i) {
        const uint32_t x = work.tri[t][i], y = work.tri[t][(i + 1) % 3];
        if (!((x == n.a && y == n.b) || (x == n.b && y == n.a))) continue;
        const uint32_t o = work.opp[3 * t + uint32_t(i)];
        return {t, o < engine::kNonManifold ? engine::triangleOf(o) : kNone};
      }
    }
    return out;
  }
  // The triangles of the stretches before and after node k of a track.
  std::pair<uint32_t, uint32_t> gapsAround(const Track& track, size_t k) const {
    const size_t nG = track.gaps.size();
    const uint32_t after = track.gaps[k < nG ? k : nG - 1].triangle;
    const uint32_t before = track.gaps[k > 0 ? k - 1 : (track.closed ? nG - 1 : 0)].triangle;
    return {before, after};
  }
  void nodeCorners(const Track& track, size_t k, std::vector<uint32_t>& out) const {
    const auto [before, after] = gapsAround(track, k);
    cornersAround(track.nodes[k], before, after, out);
  }
  std::array<uint32_t, 2> nodeTriangles(const Track& track, size_t k, const Node& n) const {
    const auto [before, after] = gapsAround(track, k);
    return trianglesAround(n, before, after);
  }
  // Whether the insertion may join node o (lying in triangles ot) and a new node lying in triangles qt:
  // they share a triangle, or o is a vertex of one of qt.
  bool shareTriangle(const Node& o, const std::array<uint32_t, 2>& ot, const std::array<uint32_t, 2>& qt) const {
    for (uint32_t q : qt) {
      if (q == kNone) continue;
      if (o.kind == NodeKind::Vertex ? work.cornerOf(q, o.a) >= 0 : (q == ot[0] || q == ot[1])) return true;
    }
    return false;
  }
  // Whether a chord between nodes x and y is an edge of the input (between two of its vertices: the
  // chord of two corners is an edge of their triangle), so not a new edge however short.
  bool inputEdge(const Node& x, const Node& y) const {
    return x.kind == NodeKind::Vertex && y.kind == NodeKind::Vertex && x.a < work.nV0 && y.a < work.nV0;
  }
  // Whether the chord x -> y of the contour in triangle t leaves t's insertion free of new edges shorter
  // than tau where t holds only x and y: two crossings of edges A B and B C give the quad A x y C, whose
  // diagonal the insertion chooses (one of A y and x C must be tau long); a crossing of an edge that the
  // chord does not leave over (the other end a corner of that edge, or on the same edge) is joined to the
  // opposite corner; a point inside keeps tau from every corner. The ends of a crossing's own edge are
  // checked with its options.
  bool chordEdgesOk(const Node& x, const Node& y, uint32_t t) const {
    if (t == kNone) return true;
    const Tri& T = work.tri[t];
    auto far = [&](const Node& n, uint32_t c) { return glm::length(work.pos[c] - n.p) >= tau; };
    auto opposite = [&](const Node& n) {  // the corner of t not on n's edge
      for (uint32_t c : T)
        if (c != n.a && c != n.b) return c;
      return kNone;
    };
    for (const Node* n : {&x, &y})
      if (n->kind == NodeKind::Inside)
        for (uint32_t c : T)
          if (!far(*n, c)) return false;
    if (x.kind == NodeKind::Edge && y.kind == NodeKind::Edge) {
      uint32_t B = kNone;
      for (uint32_t u : {x.a, x.b})
        if (u == y.a || u == y.b) B = u;
      if (B == kNone || std::minmax(x.a, x.b) == std::minmax(y.a, y.b)) {  // the same edge: both joined to the corner
        const uint32_t c = opposite(x);
        return c == kNone || (far(x, c) && far(y, c));
      }
      const uint32_t A = x.a == B ? x.b : x.a, C = y.a == B ? y.b : y.a;
      return far(x, C) || far(y, A);
    }
    for (const auto& [e, o] : {std::pair{&x, &y}, std::pair{&y, &x}}) {
      if (e->kind != NodeKind::Edge) continue;
      if (o->kind == NodeKind::Vertex && o->a != e->a && o->a != e->b) continue;  // the chord to the opposite corner
      if (o->kind == NodeKind::Inside) continue;  // a triangulation with a point inside: checked above
      const uint32_t c = opposite(*e);
      if (c != kNone && !far(*e, c)) return false;
    }
    return true;
  }
  struct Near {
    Vec3 p;
    std::array<uint32_t, 2> triangles;
  };

  // The traced segments of the track from segment lo - 3 to hi + 3, in order along the contour (round the
  // start of a closed one, clipped to the ends of an open one).
  static std::vector<uint32_t> tracedSegmentsAround(const Track& track, long lo, long hi) {
    const uint32_t nT = uint32_t(track.points.size()), nSeg = track.closed ? nT : nT - 1;
    std::vector<uint32_t> segs;
    lo -= 3, hi += 3;
    if (track.closed && hi < lo + 3) hi += nT;
    for (long s = lo; s <= hi && segs.size() < nSeg; ++s) {
      if (track.closed) {
        segs.push_back(uint32_t(((s % long(nT)) + long(nT)) % long(nT)));
      } else if (s >= 0 && s < long(nSeg)) {
        segs.push_back(uint32_t(s));
      }
    }
    return segs;
  }
  // Distance (mm) from x to the traced segments segs of the track.
  static double tracedDistanceTo(const Track& track, const std::vector<uint32_t>& segs, const Vec3& x) {
    const uint32_t nT = uint32_t(track.points.size());
    double best = 1e300;
    for (uint32_t s : segs) best = std::min(best, pointSegmentDistance(x, track.points[s], track.points[(s + 1) % nT]));
    return best;
  }
  // Traced segment s of the track (the last one of a closed track runs back to its start).
  static std::pair<const Vec3&, const Vec3&> tracedSegment(const Track& track, uint32_t s) {
    return {track.points[s], track.points[(s + 1) % track.points.size()]};
  }
  // Whether x lies within r (mm) of one of the traced segments segs: the first one near enough answers,
  // tried from *hint on (null: from the start; see raiseToNearest).
  static bool tracedWithin(const Track& track, const std::vector<uint32_t>& segs, const Vec3& x, double r,
                           size_t* hint = nullptr) {
    auto seg = [&](uint32_t s) { return tracedSegment(track, s); };
    return raiseToNearest(r, x, segs, seg, hint) <= r;
  }
  // max(floor, the largest distance from the traced segments segs of samples along chord a b): the ends
  // are left out (they are within tau already); a value above budget or limit as soon as it exceeds one
  // of them. The scans start at traced segment near (one near a).
  static double chordDeviationFrom(const Track& track, const std::vector<uint32_t>& segs, const Vec3& a, const Vec3& b,
                                   uint32_t near, double limit, double floor, double budget) {
    const uint32_t nT = uint32_t(track.points.size());
    auto seg = [&](uint32_t s) { return tracedSegment(track, s); };
    double worst = floor;
    size_t hint = segs.empty() ? 0 : (near + nT - segs[0]) % nT;  // segs run on from segs[0]
    for (int j : {4, 2, 6, 1, 3, 5, 7}) {
      worst = raiseToNearest(worst, a + (j / 8.0) * (b - a), segs, seg, &hint);
      if (worst > limit || worst >= budget) break;
    }
    return worst;
  }

  // Re-routes nodes [from, from + count) of the track (the others stay) by dynamic programming over
  // their options (stay, slide along the edge, move onto an end of it; consecutive crossings that move
  // onto the same corner merge into it): each chord tau long at least and within tau of the traced
  // contour, each new vertex tau from the corners and nodes around it; the route of least deviation.
  bool rerouteStretch(Track& track, size_t from, size_t count, const std::unordered_set<uint32_t>& usedVertices,
                      bool expand) {
    const size_t m = track.nodes.size();
    const bool closed = track.closed;
    const uint32_t nT = uint32_t(track.points.size());
    if (count == 0 || count + 2 > m) return false;
    if (!closed && (from == 0 || from + count >= m)) return false;  // an open contour's ends stay on the border
    if (closed && (from == 0 || from + count + 1 > m)) {  // no wrap: rotate the start (gaps follow their nodes)
      const size_t r = (from + m - 1) % m;
      std::rotate(track.nodes.begin(), track.nodes.begin() + long(r), track.nodes.end());
      std::rotate(track.gaps.begin(), track.gaps.begin() + long(r), track.gaps.end());
      from = 1;
    }
    if (!frozenTriangles.empty())
      for (size_t i = from > 0 ? from - 1 : 0; i <= std::min(from + count, track.gaps.size() - 1); ++i)
        if (frozenTriangles.count(track.gaps[i].triangle)) return false;
    const bool hasLeft = from > 0, hasRight = from + count < m;
    const Node* left = hasLeft ? &track.nodes[from - 1] : nullptr;
    const Node* right = hasRight ? &track.nodes[from + count] : nullptr;
    const std::vector<uint32_t> segs = tracedSegmentsAround(track, long((left ? *left : track.nodes[from]).seg),
                                                            long((right ? *right : track.nodes[from + count - 1]).seg));
    const double limit = tau * (1 - 1e-6);
    auto tracedDistance = [&](const Vec3& x) { return tracedDistanceTo(track, segs, x); };
    size_t withinHint = 0;
    auto withinLimit = [&](const Vec3& x) { return tracedWithin(track, segs, x, limit, &withinHint); };
    // max(floor, the chord's deviation): below floor (the route's cost so far) and past budget (a route no
    // cheaper than one found) its exact value is not needed.
    auto chordDeviation = [&](const Node& a, const Node& b, double floor, double budget) {
      return chordDeviationFrom(track, segs, a.p, b.p, a.seg, limit, floor, budget);
    };
    // New nodes outside the stretch near it, with their triangles: an option must keep tau from those
    // that share a triangle with it (the insertion joins points of one triangle only).
    std::vector<Near> others;
    {
      engine::Aabb box;
      for (size_t i = from; i < from + count; ++i) box.extend(track.nodes[i].p);
      box.lo -= Vec3(6 * tau), box.hi += Vec3(6 * tau);
      auto inBox = [&](const Vec3& q) {
        return glm::all(glm::lessThanEqual(box.lo, q)) && glm::all(glm::lessThanEqual(q, box.hi));
      };
      for (int t = 0; t < nTracks; ++t)
        for (size_t i = 0; i < tracks[t].nodes.size(); ++i) {
          if (&tracks[t] == &track && i >= from && i < from + count) continue;
          const Node& q = tracks[t].nodes[i];
          if (q.kind == NodeKind::Vertex || !inBox(q.p)) continue;
          others.push_back({q.p, nodeTriangles(tracks[t], i, q)});
        }
    }
    // The stretch's nodes, each with the triangle of the stretch after it. A vertex the walk took,
    // between two triangles of its fan (not along an edge), gives way to the crossings of the fan's edges
    // between them on the shorter side: each may still move onto the vertex, consecutive ones merging,
    // so the route through the vertex stays among the options.
    std::vector<Node> sn;
    std::vector<uint32_t> sg, own;  // the triangle after each node; the vertex an expanded crossing may take
    std::vector<uint8_t> sgAlong;   // whether the stretch after the node runs along an edge
    const uint32_t gapBefore = track.gaps[from - 1].triangle;
    for (size_t i = 0; i < count; ++i) {
      const Node& n = track.nodes[from + i];
      const uint32_t before = sn.empty() ? gapBefore : sg.back(), after = track.gaps[from + i].triangle;
      if (n.kind == NodeKind::Vertex && before != after && !track.gaps[from + i - 1].alongEdge &&
          !track.gaps[from + i].alongEdge && !isBorderVertex(n.a, before)) {
        work.fan(n.a, before, fanScratch);
        const size_t nf = fanScratch.size();
        const size_t k2 = size_t(std::find(fanScratch.begin(), fanScratch.end(), after) - fanScratch.begin());
        if (k2 < nf && std::min(k2, nf - k2) <= (expand ? 6u : 1u)) {
          std::vector<uint32_t> side;  // before, ..., after around the vertex
          if (k2 <= nf - k2) {
            side.assign(fanScratch.begin(), fanScratch.begin() + long(k2) + 1);
          } else {
            side.push_back(fanScratch[0]);
            for (size_t j = nf - 1; j >= k2; --j) side.push_back(fanScratch[j]);
          }
          bool ok = true;
          std::vector<Node> crossings;
          for (size_t j = 0; j + 1 < side.size() && ok; ++j) {
            uint32_t z = kNone;
            for (uint32_t c : work.tri[side[j]])
              if (c != n.a && work.cornerOf(side[j + 1], c) >= 0) z = c;
            if (z == kNone) {
              ok = false;
              break;
            }
            const Vec3 x = work.pos[n.a], y = work.pos[z];
            const double len = glm::length(y - x);
            double sBest = 0.5, dBest = 1e300;
            for (int q = 1; q < 16; ++q) {
              const double d = tracedDistance(x + (q / 16.0) * (y - x));
              if (d < dBest) dBest = d, sBest = q / 16.0;
            }
            if (len > 2 * tau) sBest = std::clamp(sBest, tau / len, 1 - tau / len);
            crossings.push_back({NodeKind::Edge, n.a, z, x + sBest * (y - x), n.seg, kNone});
          }
          if (ok) {
            for (size_t j = 0; j < crossings.size(); ++j) {
              sn.push_back(crossings[j]);
              sg.push_back(side[j + 1]);
              sgAlong.push_back(0);
              own.push_back(n.a);
            }
            continue;
          }
        }
      }
      sn.push_back(n);
      sg.push_back(after);
      sgAlong.push_back(track.gaps[from + i].alongEdge);
      own.push_back(kNone);
    }
    const size_t N = sn.size();
    auto beforeOf = [&](size_t i) { return i == 0 ? gapBefore : sg[i - 1]; };
    std::vector<uint32_t> corners;
    std::vector<std::vector<Node>> options(N);
    for (size_t i = 0; i < N; ++i) {
      const Node& n = sn[i];
      // A crossing keeps tau from its edge's ends; from the opposite corners as the chords allow
      // (chordEdgesOk). A point inside keeps tau from the corners of its triangle.
      cornersAround(n, beforeOf(i), sg[i], corners);
      if (n.kind == NodeKind::Edge) corners = {n.a, n.b};
      std::vector<Node> all{n};
      // Where a crossing of edge u v may go: tau from the edge's ends and from the corners around it and
      // the new nodes sharing a triangle with it, within tau of the traced contour. The feasible runs are
      // found every tau/8 and their ends by bisection (the ends matter: a zig-zag over thin corners takes
      // the extremes), and each run gives its ends and the samples inside it.
      auto slides = [&](uint32_t u, uint32_t v) {
        const Vec3 x = work.pos[u], y = work.pos[v];
        const double len = glm::length(y - x);
        if (len < 2 * tau) return;
        const Node probe{NodeKind::Edge, u, v, x, n.seg, kNone};
        const std::array<uint32_t, 2> ot = trianglesAround(probe, beforeOf(i), sg[i]);
        auto at = [&](double d) { return x + (d / len) * (y - x); };
        auto feasible = [&](double d) {
          const Vec3 q = at(d);
          for (uint32_t c : corners)
            if (glm::length(work.pos[c] - q) < tau) return false;
          for (const Near& o : others)
            if (glm::length(o.p - q) < tau && shareTriangle(probe, ot, o.triangles)) return false;
          return withinLimit(q);
        };
        const int steps = std::max(1, std::min(96, int(std::ceil((len - 2 * tau) / (tau / 8)))));
        const double lo = tau * (1 + 1e-9), hi = len - tau * (1 + 1e-9), h = (hi - lo) / steps;
        auto edgeOf = [&](double in, double out) {  // bisects between a feasible and an infeasible distance
          for (int k = 0; k < 7; ++k) {
            const double mid = 0.5 * (in + out);
            (feasible(mid) ? in : out) = mid;
          }
          return in;
        };
        bool previous = false;
        for (int j = 0; j <= steps; ++j) {
          const double d = lo + j * h;
          const bool ok = feasible(d);
          if (ok && !previous && j > 0) all.push_back({NodeKind::Edge, u, v, at(edgeOf(d, d - h)), n.seg, kNone});
          if (!ok && previous) all.push_back({NodeKind::Edge, u, v, at(edgeOf(d - h, d)), n.seg, kNone});
          if (ok) all.push_back({NodeKind::Edge, u, v, at(d), n.seg, kNone});
          previous = ok;
        }
      };
      if (n.kind == NodeKind::Edge) {
        for (uint32_t w : {n.a, n.b})
          if (w == own[i] || (own[i] == kNone && !usedVertices.count(w) && !frozenVertices.count(w)))
            all.push_back({NodeKind::Vertex, w, 0, work.pos[w], n.seg, kNone});
        slides(n.a, n.b);
      }
      for (const Node& o : all) {
        bool ok = true;
        if (o.kind != NodeKind::Vertex)
          for (uint32_t c : corners) ok = ok && glm::length(work.pos[c] - o.p) >= tau;
        const std::array<uint32_t, 2> ot = trianglesAround(o, beforeOf(i), sg[i]);
        for (const Near& q : others) ok = ok && !(glm::length(q.p - o.p) < tau && shareTriangle(o, ot, q.triangles));
        if (ok && withinLimit(o.p)) options[i].push_back(o);
      }
      if (options[i].empty()) return false;
    }
    auto same = [](const Node& x, const Node& y) {
      return x.kind == NodeKind::Vertex && y.kind == NodeKind::Vertex && x.a == y.a;
    };
    // Transition x -> y: a merge (the same corner) or a chord; returns its deviation, or inf.
    const double inf = 1e300;
    // Whether x lies on y's edge (or y on x's): a chord between them runs along that edge.
    auto onEdgeOf = [](const Node& x, const Node& y) {
      if (y.kind != NodeKind::Edge) return false;
      if (x.kind == NodeKind::Vertex) return x.a == y.a || x.a == y.b;
      return x.kind == NodeKind::Edge && std::minmax(x.a, x.b) == std::minmax(y.a, y.b);
    };
    // max(floor, the deviation of the chord x -> y), or inf where it may not be taken.
    auto step = [&](const Node& x, const Node& y, const Node& ox, const Node& oy, uint32_t t, double floor,
                    double budget) {
      if (same(x, y)) return floor;
      if (glm::length(y.p - x.p) < tau && !inputEdge(x, y)) return inf;
      if (!chordEdgesOk(x, y, t)) return inf;
      // Along an edge the contour keeps its direction (else it would fold back over itself).
      if ((onEdgeOf(x, y) || onEdgeOf(y, x)) && glm::dot(y.p - x.p, oy.p - ox.p) <= 0) return inf;
      const double d = chordDeviation(x, y, floor, budget);
      return d <= limit ? d : inf;
    };
    // Skipping nodes: crossings of one edge E (where the contour runs along it, weaving over it) may be
    // left out when the route before and after them lies on E too: the chord between runs along E. A new
    // point on E is joined to the corners opposite E on both sides, which must be tau from it.
    auto onEdge = [](const Node& x, std::pair<uint32_t, uint32_t> e) {
      if (x.kind == NodeKind::Vertex) return x.a == e.first || x.a == e.second;
      return x.kind == NodeKind::Edge && std::pair(std::min(x.a, x.b), std::max(x.a, x.b)) == e;
    };
    auto alongStep = [&](const Node& x, const Node& y, const Node& ox, const Node& oy, std::pair<uint32_t, uint32_t> e,
                         uint32_t t, double floor, double budget) {
      if (same(x, y) || !onEdge(x, e) || !onEdge(y, e)) return inf;
      if (glm::length(y.p - x.p) < tau && !inputEdge(x, y)) return inf;
      if (glm::dot(y.p - x.p, oy.p - ox.p) <= 0) return inf;
      for (const Node* n : {&x, &y})
        if (n->kind == NodeKind::Edge && !oppositeCornersClear(t, e.first, e.second, n->p)) return inf;
      const double d = chordDeviation(x, y, floor, budget);
      return d <= limit ? d : inf;
    };
    // The edge shared by nodes (j, i) exclusive, all crossings of it; none when they are not.
    constexpr long kMostSkipped = 4;
    auto skippedEdge = [&](long j, long i) -> std::optional<std::pair<uint32_t, uint32_t>> {
      if (i - j < 2 || i - j - 1 > kMostSkipped) return std::nullopt;
      if (sn[size_t(j + 1)].kind != NodeKind::Edge) return std::nullopt;
      const Node& first = sn[size_t(j + 1)];
      const std::pair<uint32_t, uint32_t> e{std::min(first.a, first.b), std::max(first.a, first.b)};
      for (long k = j + 1; k < i; ++k)
        if (!onEdge(sn[size_t(k)], e) || sn[size_t(k)].kind != NodeKind::Edge) return std::nullopt;
      return e;
    };
    std::vector<std::vector<double>> cost(N);
    std::vector<std::vector<int>> back(N);
    std::vector<std::vector<long>> backNode(N);  // the node the route comes from (i - 1, or before when skipping)
    std::vector<size_t> order;                   // options of node i - 1 by their cost
    // Routes to y (an option of node i, or right when i is N; oy its node as sampled) that skip crossings
    // of one edge just before it: the cheapest lowers best, with the option and the node it comes from
    // (-1 and -1: from left).
    auto relaxSkips = [&](long i, const Node& y, const Node& oy, double& best, int& fromOption, long& fromNode) {
      for (long j = i - 2; j >= -1; --j) {
        const auto e = skippedEdge(j, i);
        if (!e) break;  // more skipped nodes cannot all be on one edge either
        if (!onEdge(y, *e)) continue;
        if (j < 0) {
          const double c = alongStep(*left, y, *left, oy, *e, gapBefore, 0.0, best);
          if (c < best) best = c, fromOption = -1, fromNode = -1;
          continue;
        }
        for (size_t a = 0; a < options[size_t(j)].size(); ++a) {
          const double bound = cost[size_t(j)][a];
          if (bound >= best) continue;
          const double c = alongStep(options[size_t(j)][a], y, sn[size_t(j)], oy, *e, sg[size_t(j)], bound, best);
          if (c < best) best = c, fromOption = int(a), fromNode = j;
        }
      }
    };
    for (size_t i = 0; i < N; ++i) {
      cost[i].assign(options[i].size(), inf);
      back[i].assign(options[i].size(), -1);
      backNode[i].assign(options[i].size(), long(i) - 1);
      if (i > 0) {
        order.resize(options[i - 1].size());
        std::iota(order.begin(), order.end(), size_t(0));
        std::sort(order.begin(), order.end(), [&](size_t x, size_t y) { return cost[i - 1][x] < cost[i - 1][y]; });
      }
      for (size_t b = 0; b < options[i].size(); ++b) {
        const Node& y = options[i][b];
        if (i == 0) {
          if (!same(*left, y)) cost[i][b] = step(*left, y, *left, sn[0], gapBefore, 0.0, inf);
        } else {
          for (size_t a : order) {  // the cheapest routes first: the rest cannot do better once bound >= best
            const double bound = cost[i - 1][a];
            if (bound >= inf || bound >= cost[i][b]) break;
            const double c = step(options[i - 1][a], y, sn[i - 1], sn[i], sg[i - 1], bound, cost[i][b]);
            if (c < cost[i][b]) cost[i][b] = c, back[i][b] = int(a);
          }
        }
        relaxSkips(long(i), y, sn[i], cost[i][b], back[i][b], backNode[i][b]);
      }
    }
    int at = -1;
    long atNode = long(N) - 1;
    double bestCost = inf;
    for (size_t b = 0; b < options[N - 1].size(); ++b) {
      double c = cost[N - 1][b];
      if (c >= inf) continue;
      if (same(options[N - 1][b], *right)) continue;
      c = step(options[N - 1][b], *right, sn[N - 1], *right, sg[N - 1], c, bestCost);
      if (c < bestCost) bestCost = c, at = int(b);
    }
    relaxSkips(long(N), *right, *right, bestCost, at, atNode);  // skipping the last nodes
    if (bestCost >= inf) return false;
    // The route, node by node (skipped nodes left out); a skip makes the stretch before it run along an edge.
    std::vector<std::pair<size_t, Node>> route;
    std::vector<uint8_t> alongAfter;  // per route node: the chord after it skips nodes
    bool leftAlong = false;
    {
      long i = atNode;
      long next = long(N);  // the node after i in the route (N: right)
      while (i >= 0) {
        route.push_back({size_t(i), options[size_t(i)][size_t(at)]});
        alongAfter.push_back(next - i > 1);
        const int a = back[size_t(i)][size_t(at)];
        const long j = backNode[size_t(i)][size_t(at)];
        next = i;
        i = j;
        at = a;
      }
      leftAlong = next > 0;
      std::reverse(route.begin(), route.end());
      std::reverse(alongAfter.begin(), alongAfter.end());
    }
    // The new stretch: merged corners once; a node's gap is the stretch after it (after a merge, the one
    // after the last merged node).
    std::vector<Node> nodes;
    std::vector<Gap> gaps;
    std::vector<uint8_t> skipAlong;
    for (size_t r = 0; r < route.size(); ++r) {
      const size_t i = route[r].first;
      const Node& n = route[r].second;
      const Gap g{sg[i], alongAfter[r] != 0 || sgAlong[i] != 0};
      if (!nodes.empty() && same(nodes.back(), n)) {
        gaps.back() = g;
        skipAlong.back() = alongAfter[r];
        continue;
      }
      nodes.push_back(n);
      gaps.push_back(g);
      skipAlong.push_back(alongAfter[r]);
    }
    // Checks over the whole new stretch: no vertex twice, no fold, and the traced contour within tau of
    // the new vertex contour.
    std::vector<Vec3> chain{left->p};
    for (const Node& n : nodes) chain.push_back(n.p);
    chain.push_back(right->p);
    {  // no fold: the contour never turns straight back (along an edge it would run over itself)
      std::vector<Vec3> wide = chain;
      wide.insert(wide.begin(), track.nodes[(from + m - 2) % m].p);
      wide.push_back(track.nodes[(from + count + 1) % m].p);
      const size_t first = !closed && from < 2 ? 1 : 0,
                   last = !closed && from + count + 1 >= m ? wide.size() - 1 : wide.size();
      for (size_t i = first; i + 2 < last; ++i) {
        const Vec3 u = wide[i + 1] - wide[i], v = wide[i + 2] - wide[i + 1];
        if (glm::dot(u, v) < 0 && glm::length(glm::cross(u, v)) <= 1e-6 * glm::length(u) * glm::length(v)) return false;
      }
    }
    for (size_t i = 0; i < nodes.size(); ++i) {
      if (nodes[i].kind == NodeKind::Vertex) {
        for (size_t j = i + 1; j < nodes.size(); ++j)
          if (same(nodes[i], nodes[j])) return false;
        if (same(*left, nodes[i]) || same(*right, nodes[i])) return false;
      }
    }
    {
      std::vector<std::pair<Vec3, Vec3>> oldChords, newChords;
      for (size_t i = from - 1; i + 1 <= std::min(from + count, m - 1); ++i)
        oldChords.push_back({track.nodes[i].p, track.nodes[i + 1].p});
      for (size_t i = 0; i + 1 < chain.size(); ++i) newChords.push_back({chain[i], chain[i + 1]});
      std::vector<std::pair<Vec3, Vec3>> around;  // chords beyond the stretch, four each way
      for (long d = 1; d <= 4; ++d) {
        const long lo = long(from) - 1 - d, hi = long(from + count) + d;
        if (lo >= 0 || closed)
          around.push_back({track.nodes[size_t((lo % long(m) + long(m)) % long(m))].p,
                            track.nodes[size_t(((lo + 1) % long(m) + long(m)) % long(m))].p});
        if (hi < long(m) || closed)
          around.push_back({track.nodes[size_t((hi - 1) % long(m))].p, track.nodes[size_t(hi % long(m))].p});
      }
      for (uint32_t s : segs)
        for (int i = 0; i <= 4; ++i) {
          const Vec3 x = track.points[s] + (i / 4.0) * (track.points[(s + 1) % nT] - track.points[s]);
          double was = 1e300, now = 1e300;
          for (const auto& [a, b] : around) was = std::min(was, pointSegmentDistance(x, a, b));
          now = was;
          for (const auto& [a, b] : oldChords) was = std::min(was, pointSegmentDistance(x, a, b));
          if (was > tau) continue;  // served by chords farther off
          for (const auto& [a, b] : newChords) now = std::min(now, pointSegmentDistance(x, a, b));
          if (now > limit) return false;
        }
    }
    // The nearest traced segment of each node, in order along the contour (for the deviation measure).
    size_t lo = 0;
    for (Node& n : nodes) {
      size_t best = lo;
      double d = 1e300;
      for (size_t i = lo; i < segs.size(); ++i) {
        const double e = pointSegmentDistance(n.p, track.points[segs[i]], track.points[(segs[i] + 1) % nT]);
        if (e < d) d = e, best = i;
      }
      n.seg = segs[best];
      lo = best;
    }
    bool changed = nodes.size() != count;
    for (size_t i = 0; i < nodes.size() && !changed; ++i) changed = nodes[i].p != track.nodes[from + i].p;
    if (!changed) return false;
    track.nodes.erase(track.nodes.begin() + long(from), track.nodes.begin() + long(from + count));
    track.nodes.insert(track.nodes.begin() + long(from), nodes.begin(), nodes.end());
    track.gaps.erase(track.gaps.begin() + long(from), track.gaps.begin() + long(from + count));
    track.gaps.insert(track.gaps.begin() + long(from), gaps.begin(), gaps.end());
    // A crossing (maybe where a vertex was) never has a stretch along an edge next to it, unless the
    // stretch skips crossings of that edge.
    for (size_t j = 0; j < nodes.size(); ++j)
      if (nodes[j].kind == NodeKind::Edge) {
        track.gaps[from + j - 1].alongEdge = false;
        track.gaps[from + j].alongEdge = false;
      }
    if (leftAlong) track.gaps[from - 1].alongEdge = true;
    for (size_t j = 0; j < nodes.size(); ++j)
      if (skipAlong[j]) track.gaps[from + j].alongEdge = true;
    ++rerouted;
    return true;
  }

  // The nodes of a track that would give a new edge shorter than tau: a chord shorter than tau (not an
  // input edge), a new node within tau of an end of its edge (or a corner of its triangle, inside one), a
  // chord whose triangle cannot be re-triangulated without a short edge (chordEdgesOk), a vertex taken twice.
  std::vector<uint8_t> badNodes(const Track& track) const {
    std::vector<uint32_t> corners;
    const size_t m = track.nodes.size();
    std::vector<uint8_t> bad(m, 0);
    std::unordered_map<uint32_t, int> taken;
    for (int u = 0; u < nTracks; ++u)
      for (const Node& n : tracks[u].nodes)
        if (n.kind == NodeKind::Vertex) ++taken[n.a];
    for (size_t k = 0; k < m; ++k)
      if (track.nodes[k].kind == NodeKind::Vertex && taken[track.nodes[k].a] > 1) bad[k] = 1;
    for (size_t k = 0; k < m; ++k) {
      if (!track.closed && k + 1 >= m) break;
      const size_t k1 = (k + 1) % m;
      if (glm::length(track.nodes[k1].p - track.nodes[k].p) < tau && !inputEdge(track.nodes[k], track.nodes[k1]))
        bad[k] = bad[k1] = 1;
    }
    for (size_t k = 0; k < m; ++k) {
      const Node& n = track.nodes[k];
      if (n.kind == NodeKind::Vertex) continue;
      nodeCorners(track, k, corners);
      if (n.kind == NodeKind::Edge) corners = {n.a, n.b};  // the opposite corners: as the chords allow
      for (uint32_t c : corners)
        if (glm::length(work.pos[c] - n.p) < tau) bad[k] = 1;
    }
    for (size_t k = 0; k < m; ++k) {
      if (!track.closed && k + 1 >= m) break;
      const size_t k1 = (k + 1) % m;
      if (!track.gaps[k].alongEdge && !chordEdgesOk(track.nodes[k], track.nodes[k1], track.gaps[k].triangle))
        bad[k] = bad[k1] = 1;
    }
    return bad;
  }

  // === Dropping a node: where the insertion would join two nodes that are not consecutive on the contour
  // by an edge shorter than tau (crossings a and c of two edges of one triangle round a vertex V the
  // contour passes, a V or V c running along an edge of that triangle), a or c is left out and its
  // neighbours are joined directly, inside the triangle they share, when that chord keeps every promise.
  // Whether node n (node k of the track) lies in working triangle t.
  bool nodeIn(const Track& track, size_t k, const Node& n, uint32_t t) const {
    if (t == kNone) return false;
    if (n.kind == NodeKind::Vertex) return work.cornerOf(t, n.a) >= 0;
    if (n.kind == NodeKind::Edge) return work.cornerOf(t, n.a) >= 0 && work.cornerOf(t, n.b) >= 0;
    const auto [before, after] = gapsAround(track, k);
    return t == before || t == after;
  }
  // Whether the nodes [lo, hi] of the track (indices may run past the end of a closed contour; for an open
  // one, lo may be 0 or hi m - 1: an end goes) may be replaced by repl: every new chord tau long (or an
  // input edge) and within tau of the traced contour, and the traced contour within tau of the new chords.
  bool replacementOk(const Track& track, long lo, long hi, const std::vector<Node>& repl) const {
    const long m = long(track.nodes.size());
    const bool closed = track.closed;
    const uint32_t nT = uint32_t(track.points.size());
    auto at = [&](long i) -> const Node& { return track.nodes[size_t(((i % m) + m) % m)]; };
    const bool hasLeft = closed || lo > 0, hasRight = closed || hi + 1 < m;
    std::vector<const Node*> chain;
    if (hasLeft) chain.push_back(&at(lo - 1));
    for (const Node& n : repl) chain.push_back(&n);
    if (hasRight) chain.push_back(&at(hi + 1));
    if (chain.empty()) return false;
    const std::vector<uint32_t> segs =
        tracedSegmentsAround(track, long(at(hasLeft ? lo - 1 : lo).seg), long(at(hasRight ? hi + 1 : hi).seg));
    const double limit = tau * (1 - 1e-6);
    for (size_t i = 0; i + 1 < chain.size(); ++i) {
      const Node &x = *chain[i], &y = *chain[i + 1];
      if (glm::length(y.p - x.p) < tau && !inputEdge(x, y)) return false;
      size_t hint = 0;
      for (int j = 0; j <= 8; ++j)
        if (!tracedWithin(track, segs, x.p + (j / 8.0) * (y.p - x.p), limit, &hint)) return false;
    }
    // No fold: the contour never turns straight back.
    std::vector<Vec3> wide;
    if (closed || lo - 2 >= 0) wide.push_back(at(lo - 2).p);
    for (const Node* n : chain) wide.push_back(n->p);
    if (closed || hi + 2 < m) wide.push_back(at(hi + 2).p);
    for (size_t i = 0; i + 2 < wide.size(); ++i) {
      const Vec3 u = wide[i + 1] - wide[i], v = wide[i + 2] - wide[i + 1];
      if (glm::dot(u, v) < 0 && glm::length(glm::cross(u, v)) <= 1e-6 * glm::length(u) * glm::length(v)) return false;
    }
    std::vector<std::pair<Vec3, Vec3>> around, oldChords, newChords;
    for (long d = 1; d <= 4; ++d) {
      const long a = lo - 1 - d, b = hi + 1 + d;
      if (closed || a >= 0) around.push_back({at(a).p, at(a + 1).p});
      if (closed || b < m) around.push_back({at(b - 1).p, at(b).p});
    }
    for (long i = hasLeft ? lo - 1 : lo; i < (hasRight ? hi + 1 : hi); ++i) oldChords.push_back({at(i).p, at(i + 1).p});
    for (size_t i = 0; i + 1 < chain.size(); ++i) newChords.push_back({chain[i]->p, chain[i + 1]->p});
    std::vector<Vec3> probes;
    for (uint32_t q : segs)
      for (int i = 0; i <= 4; ++i)
        probes.push_back(track.points[q] + (i / 4.0) * (track.points[(q + 1) % nT] - track.points[q]));
    for (const Vec3& x : probes) {
      double was = 1e300;
      for (const auto& [a, b] : around) was = std::min(was, pointSegmentDistance(x, a, b));
      double now = was;
      for (const auto& [a, b] : oldChords) was = std::min(was, pointSegmentDistance(x, a, b));
      if (was > tau) continue;
      for (const auto& [a, b] : newChords) now = std::min(now, pointSegmentDistance(x, a, b));
      if (chain.size() == 1) now = std::min(now, glm::length(x - chain[0]->p));
      if (now > limit) return false;
    }
    return true;
  }
  // Leaves node k of the track out (not an end of an open one), its neighbours joined inside a triangle
  // they share, not along an edge of it.
  bool dropNode(Track& track, size_t k) {
    const size_t m = track.nodes.size();
    if (m < (track.closed ? 4u : 3u) || (!track.closed && (k == 0 || k + 1 >= m))) return false;
    const size_t p = (k + m - 1) % m, q = (k + 1) % m;
    const Node &P = track.nodes[p], &Q = track.nodes[q];
    uint32_t t = kNone;
    for (uint32_t c : {track.gaps[p].triangle, track.gaps[k].triangle})
      if (nodeIn(track, p, P, c) && nodeIn(track, q, Q, c)) {
        t = c;
        break;
      }
    if (t == kNone || frozenTriangles.count(t)) return false;
    // Along an edge of t (both on one edge): the chord is that edge, no constraint; a crossing on it is
    // joined to the corners opposite it on both sides, which must be tau from it.
    bool along = false;
    if (P.kind != NodeKind::Inside && Q.kind != NodeKind::Inside) {
      std::set<uint32_t> ends{P.a, Q.a};
      if (P.kind == NodeKind::Edge) ends.insert(P.b);
      if (Q.kind == NodeKind::Edge) ends.insert(Q.b);
      along = ends.size() <= 2;
      if (along) {
        if (ends.size() < 2) return false;
        for (const Node* n : {&P, &Q})
          if (n->kind == NodeKind::Edge && !oppositeCornersClear(t, *ends.begin(), *ends.rbegin(), n->p)) return false;
      }
    }
    if (!along && !chordEdgesOk(P, Q, t)) return false;
    if (!replacementOk(track, long(k), long(k), {})) return false;
    const std::vector<Node> nodes = track.nodes;
    const std::vector<Gap> gaps = track.gaps;
    const size_t badBefore = badCount(track);
    track.gaps[p] = {t, along};
    track.nodes.erase(track.nodes.begin() + long(k));
    track.gaps.erase(track.gaps.begin() + long(k));
    if (badCount(track) > badBefore) {
      track.nodes = nodes;
      track.gaps = gaps;
      return false;
    }
    return true;
  }
  // Whether p, a point on edge (u, v) of working triangle t, is tau from the corners opposite that edge in
  // t and in the triangle across it (the insertion joins a crossing to both); true when t lacks the edge.
  bool oppositeCornersClear(uint32_t t, uint32_t u, uint32_t v, const Vec3& p) const {
    for (int k = 0; k < 3; ++k) {
      if (std::minmax(work.tri[t][k], work.tri[t][(k + 1) % 3]) != std::minmax(u, v)) continue;
      const uint32_t o = work.opp[3 * t + uint32_t(k)];
      if (glm::length(work.pos[work.tri[t][(k + 2) % 3]] - p) < tau) return false;
      if (o < engine::kNonManifold && glm::length(work.pos[work.tri[engine::triangleOf(o)][(o % 3 + 2) % 3]] - p) < tau)
        return false;
    }
    return true;
  }
  // Whether a node at x in triangles ct stays tau from every other node sharing a triangle with it (the
  // nodes `mine` of the track, the one that moves and its neighbours, left out).
  bool clearOfOtherNodes(const Track& track, std::array<size_t, 3> mine, const Vec3& x,
                         const std::array<uint32_t, 2>& ct) const {
    for (int u = 0; u < nTracks; ++u)
      for (size_t i = 0; i < tracks[u].nodes.size(); ++i) {
        if (&tracks[u] == &track && (i == mine[0] || i == mine[1] || i == mine[2])) continue;
        const Node& o = tracks[u].nodes[i];
        if (glm::length(o.p - x) < tau && shareTriangle(o, nodeTriangles(tracks[u], i, o), ct)) return false;
      }
    return true;
  }
  // Slides crossing k of the track along its edge until it is tau from point away (another node of one of
  // its triangles), keeping every promise (the least move that does); false when none does.
  bool slideApart(Track& track, size_t k, const Vec3& away) {
    const size_t m = track.nodes.size();
    if (!track.closed && (k == 0 || k + 1 >= m)) return false;
    const Node n = track.nodes[k];
    if (n.kind != NodeKind::Edge) return false;
    const size_t p = (k + m - 1) % m, q = (k + 1) % m;
    const Vec3 x = work.pos[n.a], y = work.pos[n.b];
    if (frozenTriangles.count(track.gaps[p].triangle) || frozenTriangles.count(track.gaps[k].triangle)) return false;
    const double len = glm::length(y - x);
    if (len < 2 * tau) return false;
    const double s0 = glm::dot(n.p - x, y - x) / (len * len);
    std::vector<double> ss;
    for (int j = 0; j <= 64; ++j) ss.push_back(tau / len * (1 + 1e-9) + j / 64.0 * (1 - 2 * tau / len * (1 + 1e-9)));
    std::sort(ss.begin(), ss.end(), [&](double u, double v) { return std::abs(u - s0) < std::abs(v - s0); });
    const std::vector<Node> nodes = track.nodes;
    const size_t badBefore = badCount(track);
    for (double sv : ss) {
      Node c = n;
      c.p = x + sv * (y - x);
      if (glm::length(c.p - away) < tau) continue;
      if (!track.gaps[p].alongEdge && !chordEdgesOk(track.nodes[p], c, track.gaps[p].triangle)) continue;
      if (!track.gaps[k].alongEdge && !chordEdgesOk(c, track.nodes[q], track.gaps[k].triangle)) continue;
      if (!clearOfOtherNodes(track, {k, p, q}, c.p, nodeTriangles(track, k, c)) ||
          !replacementOk(track, long(k), long(k), {c}))
        continue;
      track.nodes[k] = c;
      if (badCount(track) <= badBefore) return true;
      track.nodes = nodes;
    }
    return false;
  }
  // The ends of an incision (an open contour's end not on the mesh border) may go: where the end or its
  // neighbour would give a new edge shorter than tau, the end is left out or moved onto a corner of its
  // stretch's triangle (within tau of the traced contour, a vertex not taken), one or two steps, when the
  // contour's short stretches become fewer.
  bool onBorder(const Track& track, size_t k) const {
    const Node& n = track.nodes[k];
    const uint32_t t = track.gaps[std::min(k, track.gaps.size() - 1)].triangle;
    if (n.kind == NodeKind::Vertex) return isBorderVertex(n.a, t);
    if (n.kind != NodeKind::Edge) return false;
    for (int e = 0; e < 3; ++e) {
      const uint32_t x = work.tri[t][e], y = work.tri[t][(e + 1) % 3];
      if (std::minmax(x, y) == std::minmax(n.a, n.b)) return work.opp[3 * t + uint32_t(e)] == engine::kBorder;
    }
    return false;
  }
  size_t badCount(const Track& track) const {
    const std::vector<uint8_t> bad = badNodes(track);
    return size_t(std::count(bad.begin(), bad.end(), uint8_t(1)));
  }
  // One step at an end (front or back): drop it (which < 0) or move it onto corner `which` of its
  // stretch's triangle.
  bool endStep(Track& track, bool front, int which) {
    const size_t m = track.nodes.size();
    if (m < 3) return false;
    const size_t e = front ? 0 : m - 1, nb = front ? 1 : m - 2, g = front ? 0 : m - 2;
    if (onBorder(track, e)) return false;
    if (which < 0) {
      if (!replacementOk(track, long(e), long(e), {})) return false;
      track.nodes.erase(track.nodes.begin() + long(e));
      track.gaps.erase(track.gaps.begin() + long(g));
      return true;
    }
    const uint32_t t = track.gaps[g].triangle;
    if (t == kNone || frozenTriangles.count(t)) return false;
    const uint32_t w = work.tri[t][size_t(which)];
    const Node& N = track.nodes[nb];
    const Node E = track.nodes[e];
    if (E.kind == NodeKind::Vertex && E.a == w) return false;
    for (int u = 0; u < nTracks; ++u)
      for (const Node& o : tracks[u].nodes)
        if (o.kind == NodeKind::Vertex && o.a == w) return false;
    if (frozenVertices.count(w)) return false;
    Node V{NodeKind::Vertex, w, 0, work.pos[w], E.seg, kNone};
    std::set<uint32_t> ends{w, N.a};
    if (N.kind == NodeKind::Edge) ends.insert(N.b);
    const bool along = N.kind != NodeKind::Inside && ends.size() <= 2;
    if (along && N.kind == NodeKind::Edge && !oppositeCornersClear(t, N.a, N.b, N.p)) return false;
    if (!along && !chordEdgesOk(N, V, t)) return false;
    if (!replacementOk(track, long(e), long(e), {V})) return false;
    track.nodes[e] = V;
    track.gaps[g] = {t, along};
    return true;
  }
  void trimIncisionEnds(Track& track) {
    if (track.closed || track.endsOnBorder) return;
    for (bool front : {true, false}) {
      for (int guard = 0; guard < 3; ++guard) {
        const size_t m = track.nodes.size();
        if (m < 3) break;
        const std::vector<uint8_t> bad = badNodes(track);
        const size_t e = front ? 0 : m - 1, nb = front ? 1 : m - 2;
        if (!bad[e] && !bad[nb]) break;
        const size_t before = size_t(std::count(bad.begin(), bad.end(), uint8_t(1)));
        const std::vector<Node> nodes = track.nodes;
        const std::vector<Gap> gaps = track.gaps;
        bool done = false;
        for (int first = -1; first < 3 && !done; ++first)
          for (int second = -2; second < 3 && !done; ++second) {
            track.nodes = nodes;
            track.gaps = gaps;
            if (!endStep(track, front, first)) continue;
            if (second > -2 && !endStep(track, front, second)) continue;
            done = badCount(track) < before;
          }
        if (!done) {
          track.nodes = nodes;
          track.gaps = gaps;
          break;
        }
      }
    }
  }
  // Nodes a and c round a node V (k - 1, k, k + 1) that the insertion would join by an edge shorter than
  // tau (both new, sharing a triangle): a or c is dropped where it can be.
  void dropCloseNeighbours(Track& track) {
    for (int guard = 0; guard < 16; ++guard) {
      bool changed = false;
      const size_t m = track.nodes.size();
      for (size_t k = 0; k < m && !changed; ++k) {
        if (!track.closed && (k == 0 || k + 1 >= m)) continue;
        const size_t a = (k + m - 1) % m, c = (k + 1) % m;
        const Node &A = track.nodes[a], &C = track.nodes[c];
        if (A.kind == NodeKind::Vertex || C.kind == NodeKind::Vertex || glm::length(A.p - C.p) >= tau) continue;
        if (!shareTriangle(A, nodeTriangles(track, a, A), nodeTriangles(track, c, C))) continue;
        changed = dropNode(track, a) || dropNode(track, c) || slideApart(track, c, A.p) || slideApart(track, a, C.p);
      }
      if (!changed) break;
    }
  }

  // === Samples inside a triangle moved apart. The re-routing moves crossings and vertices only; a sample
  // inside a triangle (NodeKind::Inside) with a chord shorter than tau (a contour smaller than a triangle,
  // Douglas-Peucker's samples then closer than tau) may move within its triangle, off the traced contour
  // but within tau of it: along the contour's normal there (both ways) or away from its neighbours, up to
  // 0.9 tau. A move is kept when every promise holds (replacementOk, tau from the triangle's corners and
  // from the other nodes in it, the traced contour within tau of the new chords) and the short stretches
  // become fewer (badNodes), or as many and shorter by less (so that two moves may take two chords apart).
  // Short chords' deficit: sum over chords shorter than tau (not input edges) of tau minus their length.
  double shortDeficit(const Track& track) const {
    const size_t m = track.nodes.size();
    double sum = 0;
    for (size_t k = 0; k < m; ++k) {
      if (!track.closed && k + 1 >= m) break;
      const Node &x = track.nodes[k], &y = track.nodes[(k + 1) % m];
      const double l = glm::length(y.p - x.p);
      if (l < tau && !inputEdge(x, y)) sum += tau - l;
    }
    return sum;
  }
  // Whether point x lies in working triangle t (in its plane), margin a fraction of its size.
  bool insideTriangle(uint32_t t, const Vec3& x) const {
    const Vec3 nrm = work.normal(t);
    for (int i = 0; i < 3; ++i) {
      const Vec3 a = work.corner(t, i), b = work.corner(t, (i + 1) % 3);
      if (glm::dot(glm::cross(b - a, x - a), nrm) <= 1e-9 * glm::dot(b - a, b - a)) return false;
    }
    return true;
  }
  bool moveInsideNode(Track& track, size_t k) {
    const size_t m = track.nodes.size();
    if (m < 3 || (!track.closed && (k == 0 || k + 1 >= m))) return false;
    const Node n = track.nodes[k];
    if (n.kind != NodeKind::Inside) return false;
    const size_t p = (k + m - 1) % m, q = (k + 1) % m;
    const uint32_t t = track.gaps[k].triangle;
    if (t == kNone || track.gaps[p].triangle != t || track.gaps[p].alongEdge || track.gaps[k].alongEdge ||
        frozenTriangles.count(t))
      return false;
    const Vec3 nrm = work.normal(t);
    auto inPlane = [&](Vec3 v) {
      v -= glm::dot(v, nrm) * nrm;
      const double l = glm::length(v);
      return l > 1e-12 ? v / l : Vec3(0.0);
    };
    const Vec3 P = track.nodes[p].p, Q = track.nodes[q].p;
    const Vec3 side = inPlane(glm::cross(nrm, Q - P));
    std::vector<Vec3> dirs{side, -side, inPlane(n.p - P), inPlane(n.p - Q)};
    Vec3 centre(0.0);  // the local centre of the contour: its nodes up to four each way
    int nCentre = 0;
    for (long d = -4; d <= 4; ++d) {
      const long j = long(k) + d;
      if (!track.closed && (j < 0 || j >= long(m))) continue;
      centre += track.nodes[size_t(((j % long(m)) + long(m)) % long(m))].p, ++nCentre;
    }
    dirs.push_back(inPlane(n.p - centre / double(nCentre)));
    // The traced segments round the node, and the nodes round it after a move (for the traced contour's
    // distance to the chords: replacementOk's chords round a short closed contour hold the old position).
    const std::vector<uint32_t> segs = tracedSegmentsAround(track, long(track.nodes[p].seg), long(track.nodes[q].seg));
    const uint32_t nT = uint32_t(track.points.size());
    const size_t badBefore = badCount(track);
    const double deficitBefore = shortDeficit(track);
    const double limit = tau * (1 - 1e-6);
    auto chordsDistance = [&](const Vec3& x) {
      double best = 1e300;
      const long span = std::min(long(m), 9L);
      for (long d = -span / 2; d < span - span / 2; ++d) {
        const long j = long(k) + d;
        if (!track.closed && (j < 0 || j + 1 >= long(m))) continue;
        const Vec3 a = track.nodes[size_t(((j % long(m)) + long(m)) % long(m))].p;
        const Vec3 b = track.nodes[size_t((((j + 1) % long(m)) + long(m)) % long(m))].p;
        best = std::min(best, pointSegmentDistance(x, a, b));
      }
      return best;
    };
    Node best = n;
    size_t bestBad = badBefore;
    double bestDeficit = deficitBefore, bestMove = 1e300;
    for (const Vec3& dir : dirs) {
      if (glm::length(dir) == 0) continue;
      for (int j = 1; j <= 9; ++j) {
        Node c = n;
        c.p = n.p + (0.1 * j * tau) * dir;
        if (!insideTriangle(t, c.p)) break;
        bool ok = true;
        for (uint32_t v : work.tri[t])
          if (glm::length(work.pos[v] - c.p) < tau) ok = false;
        if (!ok || !chordEdgesOk(track.nodes[p], c, t) || !chordEdgesOk(c, track.nodes[q], t)) continue;
        if (!clearOfOtherNodes(track, {k, p, q}, c.p, {t, kNone}) || !replacementOk(track, long(k), long(k), {c}))
          continue;
        track.nodes[k] = c;
        for (uint32_t s : segs)
          for (int i = 0; i <= 8 && ok; ++i) {
            const Vec3 x = track.points[s] + (i / 8.0) * (track.points[(s + 1) % nT] - track.points[s]);
            if (chordsDistance(x) > limit) ok = false;
          }
        const size_t bad = ok ? badCount(track) : badBefore + 1;
        const double deficit = shortDeficit(track);
        track.nodes[k] = n;
        if (!ok) continue;
        const double move = 0.1 * j * tau;
        if (bad < bestBad || (bad == bestBad && deficit < bestDeficit - 1e-9 * tau) ||
            (bad == bestBad && std::abs(deficit - bestDeficit) <= 1e-9 * tau && move < bestMove &&
             (bad < badBefore || deficit < deficitBefore - 1e-9 * tau))) {
          best = c, bestBad = bad, bestDeficit = deficit, bestMove = move;
        }
      }
    }
    if (bestBad > badBefore || (bestBad == badBefore && !(bestDeficit < deficitBefore - 1e-9 * tau))) return false;
    track.nodes[k] = best;
    return true;
  }
  void spreadInsideNodes(Track& track) {
    for (int guard = 0; guard < 8; ++guard) {
      const std::vector<uint8_t> bad = badNodes(track);
      bool changed = false;
      for (size_t k = 0; k < track.nodes.size(); ++k)
        if (bad[k] && track.nodes[k].kind == NodeKind::Inside && moveInsideNode(track, k)) changed = true;
      if (!changed) break;
    }
  }

  // Re-routes every stretch of nodes that would give a new edge shorter than tau (see above).
  void rerouteShortSegments() {
    for (int t = 0; t < nTracks; ++t) {
      Track& track = tracks[t];
      for (int pass = 0; pass < 4; ++pass) {
        std::unordered_set<uint32_t> used;
        for (int u = 0; u < nTracks; ++u)
          for (const Node& n : tracks[u].nodes)
            if (n.kind == NodeKind::Vertex) used.insert(n.a);
        const size_t m = track.nodes.size();
        const std::vector<uint8_t> bad = badNodes(track);
        // Stretches: the bad nodes and pass + 1 more on each side (free to move too), in runs; a stretch
        // that found no route is tried again wider in the next pass.
        const size_t widen = 1 + size_t(pass);
        std::vector<uint8_t> free(m, 0);
        for (size_t k = 0; k < m; ++k)
          if (bad[k])
            for (long d = -long(widen); d <= long(widen); ++d) {
              const long j = long(k) + d;
              if (track.closed) {
                free[size_t((j % long(m) + long(m)) % long(m))] = 1;
              } else if (j >= 0 && j < long(m)) {
                free[size_t(j)] = 1;
              }
            }
        if (!track.closed) free.front() = free.back() = 0;
        if (std::find(bad.begin(), bad.end(), 1) == bad.end()) break;
        // A closed contour starts at a fixed node (one is made fixed when all are free), so that no run
        // wraps round; runs longer than kLongestStretch are cut in pieces (elsewhere in each pass).
        if (track.closed) {
          size_t start = m;
          for (size_t i = 0; i < m && start == m; ++i)
            if (!free[(i + pass * 7) % m]) start = (i + pass * 7) % m;
          if (start == m) start = (pass * 7) % m, free[start] = 0;
          std::rotate(track.nodes.begin(), track.nodes.begin() + long(start), track.nodes.end());
          std::rotate(track.gaps.begin(), track.gaps.begin() + long(start), track.gaps.end());
          std::rotate(free.begin(), free.begin() + long(start), free.end());
        }
        constexpr size_t kLongestStretch = 32;
        std::vector<std::pair<size_t, size_t>> runs;  // (from, count)
        for (size_t k = 0; k < m; ++k) {
          if (!free[k]) continue;
          const bool cut = !runs.empty() && runs.back().second >= kLongestStretch &&
                           (k + pass * (kLongestStretch / 3)) % kLongestStretch == 0;
          if (!runs.empty() && runs.back().first + runs.back().second == k &&
              runs.back().second < 2 * kLongestStretch && !cut) {
            ++runs.back().second;
          } else {
            runs.push_back({k, 1});
          }
        }
        bool changed = false;
        // Back to front so that the indices of the runs not yet done stay valid; a run that reaches the end
        // of a closed contour (rerouteStretch rotates the contour for it) goes last, found from the end.
        std::sort(runs.begin(), runs.end(), [](auto x, auto y) { return x.first > y.first; });
        if (track.closed && !runs.empty() && runs.front().first + runs.front().second == m)
          std::rotate(runs.begin(), runs.begin() + 1, runs.end());
        for (auto [from, count] : runs) {
          if (track.closed && from + count == m) from = track.nodes.size() - count;
          // First with the walk's vertices as they are; where no route is found, round them.
          if (rerouteStretch(track, from, count, used, false) || rerouteStretch(track, from, count, used, true)) {
            changed = true;
            used.clear();
            for (int u = 0; u < nTracks; ++u)
              for (const Node& n : tracks[u].nodes)
                if (n.kind == NodeKind::Vertex) used.insert(n.a);
          }
        }
        if (!changed && pass > 0) break;
      }
      // What the re-routing leaves: incision ends, and nodes that the insertion would join though they are
      // not consecutive. Counted as re-routed, so that a contour that then crosses itself falls back.
      const std::vector<Node> nodes = track.nodes;
      spreadInsideNodes(track);
      trimIncisionEnds(track);
      dropCloseNeighbours(track);
      if (track.nodes.size() != nodes.size() ||
          !std::equal(nodes.begin(), nodes.end(), track.nodes.begin(),
                      [](const Node& x, const Node& y) { return x.p == y.p && x.kind == y.kind; }))
        ++rerouted;
    }
  }

  // === Refinement vertices moved off the contour's way. Where the re-routed contour still has a short
  // stretch round a refinement vertex (3.3.2 puts midpoints 1 to 2 tau beside the contour), the vertex may
  // move within its input triangle (or along the input edge it lies on): the surface stays, as its fan's
  // triangles stay in their planes and keep their orientation. Moves onto the contour or away from it
  // are tried; one is kept when the short stretches round it become fewer. No fan triangle grows past
  // delta (unless it was larger already), no edge of the fan gets shorter than tau, no angle below
  // kSmallestFanAngle (or the fan's smallest, if smaller).
  static constexpr double kSmallestFanAngle = 15.0 * M_PI / 180;

  // The directions vertex v (a refinement vertex, f one of its triangles) may move in: the plane of its
  // input triangle (one direction returned: the plane's normal, plane = true), or the line of the input
  // edge it lies on. False when it may not move (on the border, or where three input triangles meet).
  bool moveFreedom(uint32_t v, uint32_t f, Vec3& axis, bool& plane) {
    if (v < work.nV0 || isBorderVertex(v, f)) return false;
    std::vector<uint32_t> fs;
    work.fan(v, f, fs);
    if (fs.size() < 3) return false;
    std::vector<uint32_t> line;  // the neighbours across which the input triangle changes
    for (size_t i = 0; i < fs.size(); ++i) {
      const uint32_t g = fs[i], h = fs[(i + 1) % fs.size()];
      if (work.origin(g) == work.origin(h)) continue;
      for (uint32_t z : work.tri[g])
        if (z != v && work.cornerOf(h, z) >= 0) line.push_back(z);
    }
    if (line.empty()) {
      plane = true;
      axis = work.normal(f);
      return true;
    }
    if (line.size() != 2) return false;
    const Vec3 a = work.pos[line[0]] - work.pos[v], b = work.pos[line[1]] - work.pos[v];
    if (!(glm::dot(a, b) < 0) || glm::length(glm::cross(a, b)) > 1e-9 * glm::length(a) * glm::length(b)) return false;
    plane = false;
    axis = glm::normalize(b - a);
    return true;
  }

  // Whether v may move to `to` (see above).
  bool moveAllowed(uint32_t v, uint32_t f, const Vec3& to) {
    std::vector<uint32_t> fs;
    work.fan(v, f, fs);
    double oldSmallest = M_PI;
    for (uint32_t g : fs)
      oldSmallest =
          std::min(oldSmallest, engine::triangleMinAngle(work.corner(g, 0), work.corner(g, 1), work.corner(g, 2)));
    const double smallest = std::min(oldSmallest, kSmallestFanAngle);
    // The traced points in the fan: a fan triangle may grow past delta where it then holds none of them
    // (3.3.2 bounds the triangles that hold the contour's points).
    std::vector<Vec3> points;
    for (int k = 0; k < nTracks; ++k)
      for (uint32_t g : fs)
        if (auto it = tracks[k].pointsIn.find(g); it != tracks[k].pointsIn.end())
          for (uint32_t pi : it->second) points.push_back(tracks[k].points[pi]);
    for (uint32_t g : fs) {
      std::array<Vec3, 3> c{work.corner(g, 0), work.corner(g, 1), work.corner(g, 2)};
      const int k = work.cornerOf(g, v);
      const Vec3 n = work.normal(g);
      const double oldArea = work.area(g);
      c[k] = to;
      const Vec3 e = glm::cross(c[1] - c[0], c[2] - c[0]);
      if (!(glm::dot(e, n) > 0)) return false;
      const double area = 0.5 * glm::length(e);
      if (area > std::max(delta, oldArea)) {
        for (const Vec3& q : points) {
          bool in = true;
          for (int i = 0; i < 3 && in; ++i)
            in = glm::dot(glm::cross(c[(i + 1) % 3] - c[i], q - c[i]), n) >= -1e-9 * glm::dot(e, e);
          if (in) return false;
        }
      }
      if (engine::triangleMinAngle(c[0], c[1], c[2]) < smallest) return false;
      if (glm::length(c[(k + 1) % 3] - to) < tau || glm::length(c[(k + 2) % 3] - to) < tau) return false;
    }
    return true;
  }

  // Moves v (f one of its triangles) to `to`: the walks through its fan are walked again, the traced
  // points in its fan go to the fan triangle now holding them.
  void moveVertex(uint32_t v, uint32_t f, const Vec3& to) {
    std::vector<uint32_t> fs;
    work.fan(v, f, fs);
    work.pos[v] = to;
    for (int k = 0; k < nTracks; ++k) {
      Track& track = tracks[k];
      std::vector<uint32_t> points;
      for (uint32_t g : fs) {
        if (auto it = track.touched.find(g); it != track.touched.end())
          track.dirty.insert(it->second.begin(), it->second.end());
        if (auto it = track.pointsIn.find(g); it != track.pointsIn.end()) {
          points.insert(points.end(), it->second.begin(), it->second.end());
          track.pointsIn.erase(it);
        }
      }
      for (uint32_t pi : points) {
        uint32_t in = fs[0];
        double score = -1e300;
        for (uint32_t g : fs) {
          const auto b = work.barycentric(g, track.points[pi]);
          const double s = std::min({b[0], b[1], b[2]});
          if (s > score) score = s, in = g;
        }
        track.triangle[pi] = in;
        track.pointsIn[in].push_back(pi);
      }
    }
  }

  // Number of bad nodes (badNodes) of all tracks within radius of p.
  size_t badNear(const std::vector<std::vector<uint8_t>>& bad, const Vec3& p, double radius) const {
    size_t count = 0;
    for (int k = 0; k < nTracks; ++k)
      for (size_t i = 0; i < tracks[k].nodes.size(); ++i)
        count += bad[k][i] && glm::length(tracks[k].nodes[i].p - p) < radius;
    return count;
  }

  template <class Pipeline>
  void relocateRefinementVertices(Pipeline&& sampleAndReroute) {
    auto allBad = [&] {
      std::vector<std::vector<uint8_t>> bad(nTracks);
      for (int k = 0; k < nTracks; ++k) bad[k] = badNodes(tracks[k]);
      return bad;
    };
    auto total = [](const std::vector<std::vector<uint8_t>>& bad) {
      size_t n = 0;
      for (const auto& b : bad) n += size_t(std::count(b.begin(), b.end(), uint8_t(1)));
      return n;
    };
    std::vector<std::vector<uint8_t>> bad = allBad();
    const size_t badAtStart = total(bad);
    if (badAtStart == 0) return;
    struct Candidate {
      uint32_t v, f;
      Vec3 home;
      std::vector<Vec3> targets;
      size_t next = 0;
      bool settled = false;
    };
    std::vector<Candidate> candidates;
    std::unordered_set<uint32_t> seen;
    for (int k = 0; k < nTracks; ++k) {
      const Track& track = tracks[k];
      const uint32_t nT = uint32_t(track.points.size()), nSeg = track.closed ? nT : nT - 1;
      for (size_t i = 0; i < track.nodes.size(); ++i) {
        if (!bad[k][i]) continue;
        const auto [before, after] = gapsAround(track, i);
        for (uint32_t f : {before, after}) {
          if (f == kNone) continue;
          for (uint32_t v : work.tri[f]) {
            if (v < work.nV0 || glm::length(work.pos[v] - track.nodes[i].p) > 3 * tau || !seen.insert(v).second)
              continue;
            Vec3 axis;
            bool plane = false;
            if (!moveFreedom(v, f, axis, plane)) continue;
            // The nearest point of the traced contour.
            Vec3 c = track.points[0];
            double d = 1e300;
            for (uint32_t s = 0; s < nSeg; ++s) {
              const Vec3 a = track.points[s], b = track.points[(s + 1) % nT], ab = b - a;
              const double l2 = glm::dot(ab, ab);
              const Vec3 q = a + (l2 > 0 ? std::clamp(glm::dot(work.pos[v] - a, ab) / l2, 0.0, 1.0) : 0.0) * ab;
              const double e = glm::length(q - work.pos[v]);
              if (e < d) d = e, c = q;
            }
            Vec3 w = c - work.pos[v];
            w = plane ? w - glm::dot(w, axis) * axis : glm::dot(w, axis) * axis;
            const double l = glm::length(w);
            if (!(l > 1e-9 * tau)) continue;
            const Vec3 u = w / l, p = work.pos[v];
            std::vector<Vec3> targets{p - 1.5 * tau * u, p + w, p - tau * u, p + w + 1.5 * tau * u, p - 0.5 * tau * u};
            if (l > 0.8 * tau)
              targets.insert(targets.begin(), p + (l - 0.8 * tau) * u);  // just within the walk's reach
            candidates.push_back({v, f, p, std::move(targets)});
          }
        }
      }
    }
    if (candidates.empty()) return;
    const double radius = 6 * tau;
    for (int round = 0; round < 5; ++round) {
      std::vector<size_t> moved;
      std::vector<size_t> badBefore(candidates.size(), 0);
      for (size_t c = 0; c < candidates.size(); ++c) {
        Candidate& cand = candidates[c];
        if (cand.settled) continue;
        // Each target, or as far towards it as the fan allows.
        Vec3 to{0.0};
        bool found = false;
        for (; cand.next < cand.targets.size() && !found; ++cand.next)
          for (double s : {1.0, 0.7, 0.5, 0.35, 0.25}) {
            to = cand.home + s * (cand.targets[cand.next] - cand.home);
            if (moveAllowed(cand.v, cand.f, to)) {
              found = true;
              break;
            }
          }
        if (!found) {
          cand.settled = true;
          continue;
        }
        badBefore[c] = badNear(bad, cand.home, radius);
        moveVertex(cand.v, cand.f, to);
        moved.push_back(c);
      }
      if (moved.empty()) break;
      auto revert = [&](const std::vector<size_t>& which) {
        for (size_t c : which) moveVertex(candidates[c].v, candidates[c].f, candidates[c].home);
      };
      try {
        sampleAndReroute();
      } catch (const CutError&) {  // a walk that cannot be followed any more: back to before this round
        revert(moved);
        sampleAndReroute();
        bad = allBad();
        continue;
      }
      std::vector<std::vector<uint8_t>> now = allBad();
      std::vector<size_t> back;
      for (size_t c : moved) {
        if (badNear(now, candidates[c].home, radius) < badBefore[c]) {
          candidates[c].settled = true;
          candidates[c].home = work.pos[candidates[c].v];
        } else {
          back.push_back(c);
        }
      }
      if (!back.empty()) {
        revert(back);
        sampleAndReroute();
        now = allBad();
      }
      bad = std::move(now);
      if (total(bad) == 0) break;
    }
  }

  // === Insertion (3.3.5): constrained Delaunay of every affected triangle.
  std::unordered_map<uint64_t, uint32_t> directed;  // new triangles' half-edges, (from << 32 | to) -> half-edge
  std::vector<uint32_t> newTriangles;

  static uint64_t directedKey(uint32_t a, uint32_t b) { return uint64_t(a) << 32 | b; }

  // The half-edge a -> b or b -> a, looked up among the new triangles and then in hint.
  uint32_t findHalfEdge(uint32_t a, uint32_t b, uint32_t hint) const {
    for (uint64_t key : {directedKey(a, b), directedKey(b, a)})
      if (auto it = directed.find(key); it != directed.end()) return it->second;
    if (hint < work.tri.size())
      for (uint32_t i = 0; i < 3; ++i) {
        const uint32_t x = work.tri[hint][i], y = work.tri[hint][(i + 1) % 3];
        if ((x == a && y == b) || (x == b && y == a)) return 3 * hint + i;
      }
    return kNone;
  }

  // The common cases without a triangulation: one or two edge points, no sample inside, the contour
  // segment (if any) between them or to the opposite corner. Returns nothing for the other cases.
  std::optional<std::vector<Tri>> triangulateSimply(const detail::TriangleInsertion& in) const {
    if (!in.inside.empty() || in.constraints.size() > 1) return std::nullopt;
    int edges = 0, withPoint[3] = {-1, -1, -1};
    for (int i = 0; i < 3; ++i) {
      if (in.onEdge[i].size() > 1) return std::nullopt;
      if (in.onEdge[i].size() == 1) withPoint[edges++] = i;
    }
    const auto& c = in.corners;
    auto isConstraint = [&](uint32_t x, uint32_t y) {
      return in.constraints.empty() || (in.constraints[0].first == x && in.constraints[0].second == y) ||
             (in.constraints[0].first == y && in.constraints[0].second == x);
    };
    if (edges == 0) {
      if (!in.constraints.empty()) {  // a segment between two corners: along an edge already
        const auto [x, y] = in.constraints[0];
        if (std::find(c.begin(), c.end(), x) == c.end() || std::find(c.begin(), c.end(), y) == c.end())
          return std::nullopt;
      }
      return std::vector<Tri>{c};
    }
    if (edges == 1) {
      const int i = withPoint[0];
      const uint32_t a = c[i], b = c[(i + 1) % 3], o = c[(i + 2) % 3], p = in.onEdge[i][0];
      if (!isConstraint(p, o)) return std::nullopt;
      return std::vector<Tri>{{a, p, o}, {p, b, o}};
    }
    if (edges == 2) {
      // Rotate so that the points are on edges k (A->B) and k+1 (B->C), sharing corner B.
      int k = withPoint[0];
      if ((withPoint[0] + 1) % 3 != withPoint[1]) k = withPoint[1];
      const uint32_t A = c[k], B = c[(k + 1) % 3], C = c[(k + 2) % 3];
      const uint32_t p = in.onEdge[k][0], q = in.onEdge[(k + 1) % 3][0];
      if (!isConstraint(p, q)) return std::nullopt;
      const Vec3 &PA = work.pos[A], &PP = work.pos[p], &PQ = work.pos[q], &PC = work.pos[C];
      // The quad A p q C: the diagonal with the larger smallest angle (the Delaunay choice).
      // A diagonal shorter than tau is taken only when the other one is too.
      const double viaAQ = std::min(engine::triangleMinAngle(PA, PP, PQ), engine::triangleMinAngle(PA, PQ, PC));
      const double viaPC = std::min(engine::triangleMinAngle(PA, PP, PC), engine::triangleMinAngle(PP, PQ, PC));
      const bool shortAQ = glm::length(PQ - PA) < tau, shortPC = glm::length(PC - PP) < tau;
      if (shortAQ != shortPC ? shortPC : viaAQ >= viaPC) return std::vector<Tri>{{p, B, q}, {A, p, q}, {A, q, C}};
      return std::vector<Tri>{{p, B, q}, {A, p, C}, {p, q, C}};
    }
    return std::nullopt;
  }

  // Within one re-triangulated triangle (its pieces are coplanar, so a flip keeps the surface): an edge
  // inside it, not a contour segment, that is shorter than tau and has a new end is flipped when its quad
  // is convex and the other diagonal is tau long at least. A few rounds; O(#pieces) each.
  void flipShortEdges(std::vector<Tri>& tris, const detail::TriangleInsertion& in, const Vec3& n) const {
    std::unordered_set<uint64_t> fixed;
    for (const auto& [a, b] : in.constraints) fixed.insert(edgeKey(a, b));
    for (int round = 0; round < 4; ++round) {
      std::unordered_map<uint64_t, std::pair<uint32_t, int>> half;  // directed edge -> (piece, index)
      for (uint32_t k = 0; k < tris.size(); ++k)
        for (int i = 0; i < 3; ++i) half[directedKey(tris[k][i], tris[k][(i + 1) % 3])] = {k, i};
      bool flipped = false;
      std::unordered_set<uint32_t> touched;
      for (uint32_t k = 0; k < tris.size(); ++k)
        for (int i = 0; i < 3; ++i) {
          if (touched.count(k)) break;
          const uint32_t u = tris[k][i], v = tris[k][(i + 1) % 3], x = tris[k][(i + 2) % 3];
          if ((u < work.nV0 && v < work.nV0) || fixed.count(edgeKey(u, v))) continue;
          if (glm::length(work.pos[u] - work.pos[v]) >= tau) continue;
          auto it = half.find(directedKey(v, u));
          if (it == half.end() || touched.count(it->second.first)) continue;
          const auto [k2, j] = it->second;
          const uint32_t y = tris[k2][(j + 2) % 3];
          if (glm::length(work.pos[x] - work.pos[y]) < tau) continue;
          auto ccw = [&](uint32_t a, uint32_t b, uint32_t c) {
            const Vec3 e = glm::cross(work.pos[b] - work.pos[a], work.pos[c] - work.pos[a]);
            return glm::dot(e, n) > 1e-12 * glm::dot(e, e) + 1e-300 && glm::dot(e, n) > 0;
          };
          if (!ccw(u, y, x) || !ccw(y, v, x)) continue;  // the quad u y v x is not convex
          tris[k] = {u, y, x};
          tris[k2] = {y, v, x};
          touched.insert(k);
          touched.insert(k2);
          flipped = true;
          break;
        }
      if (!flipped) return;
    }
  }

  void insert() {
    // Vertex ids: existing vertices keep theirs; edge points and samples become new vertices.
    std::unordered_set<uint32_t> seen;
    std::unordered_map<uint64_t, std::vector<uint32_t>> onEdge;
    std::unordered_map<uint32_t, std::vector<uint32_t>> inside;
    std::unordered_map<uint32_t, std::vector<std::pair<uint32_t, uint32_t>>> constraints;
    std::set<uint32_t> affected;
    for (int k = 0; k < nTracks; ++k) {
      Track& track = tracks[k];
      for (size_t i = 0; i < track.nodes.size(); ++i) {
        Node& node = track.nodes[i];
        if (node.kind == NodeKind::Vertex) {
          node.id = node.a;
          ++report.snappedToVertex;
        } else {
          node.id = uint32_t(work.pos.size());
          work.pos.push_back(node.p);
        }
        const uint32_t gapTriangle = track.gaps[std::min(i, track.gaps.size() - 1)].triangle;
        if (!seen.insert(node.id).second) {
          failedTriangle = gapTriangle;
          if (node.kind == NodeKind::Vertex) failedVertex = node.a;
          throw CutError("the contour touches itself at " + at(node.p));
        }
        if (node.kind == NodeKind::Edge) {
          ++report.intersectionPoints;
          onEdge[edgeKey(node.a, node.b)].push_back(node.id);
          // both triangles of the edge take the point on their border
          uint32_t h = kNone;
          for (uint32_t t : {gapTriangle, i > 0 ? track.gaps[i - 1].triangle : gapTriangle}) {
            h = findHalfEdge(node.a, node.b, t);
            if (h != kNone) break;
          }
          if (h == kNone)
            throw CutError("internal: an edge point is not on an edge of its triangles near " + at(node.p));
          affected.insert(engine::triangleOf(h));
          if (work.opp[h] < engine::kNonManifold) affected.insert(engine::triangleOf(work.opp[h]));
        } else if (node.kind == NodeKind::Inside) {
          inside[gapTriangle].push_back(node.id);
          affected.insert(gapTriangle);
        }
      }
      report.vertexContourPoints += track.nodes.size();
      for (size_t i = 0; i < track.gaps.size(); ++i) {
        const Gap& g = track.gaps[i];
        if (g.alongEdge) continue;
        const uint32_t a = track.nodes[i].id, b = track.nodes[(i + 1) % track.nodes.size()].id;
        constraints[g.triangle].emplace_back(a, b);
        affected.insert(g.triangle);
      }
    }
    // Triangulate all first: a contour that crosses itself fails before anything changes.
    std::vector<std::pair<uint32_t, std::vector<Tri>>> replaced;
    replaced.reserve(affected.size());
    std::unordered_set<uint64_t> borderPieces;  // pieces of the mesh border the contour ends on
    for (uint32_t t : affected) {
      detail::TriangleInsertion in;
      in.corners = work.tri[t];
      for (int i = 0; i < 3; ++i) {
        const uint32_t a = in.corners[i], b = in.corners[(i + 1) % 3];
        auto it = onEdge.find(edgeKey(a, b));
        if (it == onEdge.end()) continue;
        in.onEdge[i] = it->second;
        const Vec3 pa = work.pos[a], ab = work.pos[b] - pa;
        std::sort(in.onEdge[i].begin(), in.onEdge[i].end(), [&](uint32_t x, uint32_t y) {
          return glm::dot(work.pos[x] - pa, ab) < glm::dot(work.pos[y] - pa, ab);
        });
      }
      for (int i = 0; i < 3; ++i) {
        if (work.opp[3 * t + uint32_t(i)] != engine::kBorder) continue;
        uint32_t from = in.corners[i];
        for (uint32_t p : in.onEdge[i]) borderPieces.insert(edgeKey(from, p)), from = p;
        borderPieces.insert(edgeKey(from, in.corners[(i + 1) % 3]));
      }
      if (auto it = inside.find(t); it != inside.end()) in.inside = it->second;
      if (auto it = constraints.find(t); it != constraints.end()) in.constraints = it->second;
      if (std::optional<std::vector<Tri>> simple = triangulateSimply(in)) {
        replaced.emplace_back(t, std::move(*simple));
        continue;
      }
      try {
        replaced.emplace_back(t, detail::triangulateWithContour(work.pos, in));
        flipShortEdges(replaced.back().second, in, work.normal(t));
      } catch (const engine::GeometryError& e) {
        failedTriangle = t;
        const Vec3 c = (work.corner(t, 0) + work.corner(t, 1) + work.corner(t, 2)) / 3.0;
        throw CutError(std::string("the contour crosses itself near ") + at(c) + " (" + e.what() + ")");
      }
    }
    report.affectedTriangles = affected.size();
    insertApplied = true;  // from here on the working mesh changes
    // Apply: the half-edges on the affected region's border keep their outside partners.
    std::unordered_map<uint64_t, uint32_t> outside;
    for (uint32_t t : affected)
      for (uint32_t i = 0; i < 3; ++i) {
        const uint32_t o = work.opp[3 * t + i];
        if (o < engine::kNonManifold && affected.count(engine::triangleOf(o))) continue;
        outside[directedKey(work.tri[t][i], work.tri[t][(i + 1) % 3])] = o;
      }
    for (auto& [t, tris] : replaced) {
      const uint32_t from = work.origin(t);
      work.touch(t);
      work.tri[t] = tris[0];
      newTriangles.push_back(t);
      for (size_t k = 1; k < tris.size(); ++k) newTriangles.push_back(work.addTriangle(tris[k], from));
    }
    for (uint32_t t : newTriangles)
      for (uint32_t i = 0; i < 3; ++i) directed[directedKey(work.tri[t][i], work.tri[t][(i + 1) % 3])] = 3 * t + i;
    for (uint32_t t : newTriangles)
      for (uint32_t i = 0; i < 3; ++i) {
        const uint32_t a = work.tri[t][i], b = work.tri[t][(i + 1) % 3];
        if (auto it = directed.find(directedKey(b, a)); it != directed.end()) {
          work.opp[3 * t + i] = it->second;
        } else if (auto jt = outside.find(directedKey(a, b)); jt != outside.end()) {
          work.link(3 * t + i, jt->second);
        } else if (borderPieces.count(edgeKey(a, b))) {
          work.opp[3 * t + i] = engine::kBorder;
        } else {
          throw CutError("the contour leaves a crack in the mesh near " + at(work.pos[a]));
        }
      }
    // Every contour segment is an edge now (constraints of the triangulation).
    for (int k = 0; k < nTracks; ++k) {
      Track& track = tracks[k];
      for (size_t i = 0; i < track.gaps.size(); ++i) {
        const uint32_t a = track.nodes[i].id, b = track.nodes[(i + 1) % track.nodes.size()].id;
        if (findHalfEdge(a, b, track.gaps[i].triangle) == kNone)
          throw CutError("a contour segment could not be made an edge near " + at(work.pos[a]));
        barrier.insert(edgeKey(a, b));
      }
    }
  }

  // === The cut region (3.3.6): two simultaneous breadth-first searches from the two sides of the
  // first contour edge; the first to finish is the smaller region. False when they meet.
  std::unordered_set<uint64_t> barrier;
  std::vector<uint32_t> stamp;
  uint32_t generation = 0;

  bool separate(Track& track) {
    if (track.nodes.size() < 2 || (!track.closed && !track.endsOnBorder)) return false;
    const uint32_t h = findHalfEdge(track.nodes[0].id, track.nodes[1].id, track.gaps[0].triangle);
    if (h == kNone || work.opp[h] >= engine::kNonManifold) return false;
    if (stamp.size() < work.tri.size()) stamp.resize(work.tri.size(), 0);
    generation += 2;
    const uint32_t mark[2] = {generation, generation + 1};
    std::vector<uint32_t> queue[2] = {{engine::triangleOf(h)}, {engine::triangleOf(work.opp[h])}};
    size_t head[2] = {0, 0};
    stamp[queue[0][0]] = mark[0];
    if (stamp[queue[1][0]] == mark[0]) return false;
    stamp[queue[1][0]] = mark[1];
    for (;;) {
      for (int s = 0; s < 2; ++s) {
        if (head[s] == queue[s].size()) {
          track.region = std::move(queue[s]);
          return true;
        }
        const uint32_t f = queue[s][head[s]++];
        for (uint32_t i = 0; i < 3; ++i) {
          if (barrier.count(edgeKey(work.tri[f][i], work.tri[f][(i + 1) % 3]))) continue;
          const uint32_t o = work.opp[3 * f + i];
          if (o >= engine::kNonManifold) continue;
          const uint32_t g = engine::triangleOf(o);
          if (stamp[g] == mark[s]) continue;
          if (stamp[g] == mark[1 - s]) return false;
          stamp[g] = mark[s];
          queue[s].push_back(g);
        }
      }
    }
  }

  // Deviation between a track's vertex contour and its traced contour (both ways), sampled finely.
  double deviation(const Track& track) const {
    const size_t nT = track.points.size(), nN = track.nodes.size();
    const size_t nSeg = track.closed ? nT : nT - 1, nChord = track.closed ? nN : nN - 1;
    if (nSeg == 0 || nChord == 0) return 0.0;
    auto segWindow = [&](size_t k, auto&& visit) {
      const long sA = long(track.nodes[k].seg), sB0 = long(track.nodes[(k + 1) % nN].seg);
      long sB = sB0;
      if (track.closed && sB < sA) sB += long(nT);
      if (track.closed && k + 1 == nN && sB == sA) sB += long(nT) - 1;  // back round to the start
      for (long s = sA - 8; s <= sB + 8 && s - sA < long(nSeg) + 1; ++s) {
        long w = s;
        if (track.closed) {
          w = ((w % long(nT)) + long(nT)) % long(nT);
        } else if (w < 0 || w >= long(nSeg)) {
          continue;
        }
        visit(size_t(w));
      }
    };
    auto traced = [&](uint32_t s) { return tracedSegment(track, s); };
    auto chord = [&](uint32_t k) {
      return std::pair<const Vec3&, const Vec3&>{track.nodes[k].p, track.nodes[(k + 1) % nN].p};
    };
    double worst = 0;
    std::vector<uint32_t> window, chordAt(nSeg + 1, 0);
    for (size_t k = 0; k < nChord; ++k) {
      const Vec3 a = track.nodes[k].p, b = track.nodes[(k + 1) % nN].p;
      window.clear();
      segWindow(k, [&](size_t s) {
        window.push_back(uint32_t(s));
        ++chordAt[s + 1];
      });
      size_t hint = 0;
      if (!window.empty())
        for (int i = 0; i <= 8; ++i) worst = raiseToNearest(worst, a + (i / 8.0) * (b - a), window, traced, &hint);
    }
    // The chords whose window holds each segment (chordAt: offsets into chords), for the other direction.
    for (size_t s = 0; s < nSeg; ++s) chordAt[s + 1] += chordAt[s];
    std::vector<uint32_t> chords(chordAt[nSeg]), fill(chordAt.begin(), chordAt.end() - 1);
    for (size_t k = 0; k < nChord; ++k) segWindow(k, [&](size_t s) { chords[fill[s]++] = uint32_t(k); });
    for (size_t s = 0; s < nSeg; ++s) {
      const Vec3 a = track.points[s], b = track.points[(s + 1) % nT];
      const std::span<const uint32_t> near(chords.data() + chordAt[s], chordAt[s + 1] - chordAt[s]);
      size_t hint = 0;
      if (!near.empty())
        for (int i = 0; i <= 4; ++i) worst = raiseToNearest(worst, a + (i / 4.0) * (b - a), near, chord, &hint);
    }
    return worst;
  }

  // The surface triangles (working, both sides of the cut) whose box meets box [lo, hi].
  void trianglesNear(const Vec3& lo, const Vec3& hi, std::vector<uint32_t>& out) const {
    out.clear();
    auto meets = [&](const Vec3& a, const Vec3& b) {
      return glm::all(glm::lessThanEqual(a, hi)) && glm::all(glm::lessThanEqual(lo, b));
    };
    auto add = [&](uint32_t t) {
      Vec3 a = work.corner(t, 0), b = a;
      for (int i = 1; i < 3; ++i) a = glm::min(a, work.corner(t, i)), b = glm::max(b, work.corner(t, i));
      if (meets(a, b)) out.push_back(t);
    };
    tree.visit([&](const Vec3& a, const Vec3& b) { return meets(a, b); },
               [&](uint32_t t) {
                 add(t);
                 if (auto it = work.children.find(t); it != work.children.end())
                   for (uint32_t c : it->second) add(c);
               });
  }

  // === The gap (4.3): the minimum-area strip between the loops that crosses neither the surface nor
  // itself. A strip triangle found crossing (exact test, contour_gap.h) is forbidden and the strip is
  // found again, a few times; a strip that still crosses is refused (the part would intersect itself).
  std::vector<Tri> closingStrip(const std::vector<uint32_t>& outerLoop, const std::vector<uint32_t>& inner) {
    std::set<std::array<uint32_t, 3>> forbidden;
    constexpr int kAttempts = 6;
    constexpr int kStarts = 4;
    std::vector<uint32_t> near, outer = outerLoop;
    int start = 0;
    for (int attempt = 0;; ++attempt) {
      std::vector<Tri> strip = minimumAreaStrip(work.pos, outer, inner, forbidden);
      if (strip.empty() || attempt >= kAttempts) {
        if (++start < kStarts) {  // another start pair (p0 and its closest q) gives another strip
          outer = outerLoop;
          std::rotate(outer.begin(), outer.begin() + long(start * outer.size() / size_t(kStarts)), outer.end());
          forbidden.clear();
          attempt = -1;
          continue;
        }
        if (strip.empty())
          throw CutError("the solid cut's gap cannot be closed without crossing the bone surface near " +
                         at(work.pos[outer[0]]) + "; refused (try another place or direction)");
      }
      // The surface near each strip triangle (1e-6 of its size around it).
      std::vector<Tri> surface;
      std::vector<std::vector<uint32_t>> candidates(strip.size());
      std::unordered_map<uint32_t, uint32_t> index;
      constexpr size_t kChunk = 8;  // consecutive strip triangles, queried together (they lie side by side)
      for (size_t k0 = 0; k0 < strip.size(); k0 += kChunk) {
        const size_t k1 = std::min(strip.size(), k0 + kChunk);
        Vec3 lo = work.pos[strip[k0][0]], hi = lo;
        for (size_t k = k0; k < k1; ++k)
          for (uint32_t v : strip[k]) lo = glm::min(lo, work.pos[v]), hi = glm::max(hi, work.pos[v]);
        const Vec3 pad(1e-6 * (1.0 + glm::length(hi - lo)));
        trianglesNear(lo - pad, hi + pad, near);
        for (uint32_t t : near) {
          auto [it, added] = index.emplace(t, uint32_t(surface.size()));
          if (added) surface.push_back(work.tri[t]);
          for (size_t k = k0; k < k1; ++k) candidates[k].push_back(it->second);
        }
      }
      const std::vector<uint32_t> crossing = crossingStripTriangles(work.pos, strip, surface, candidates);
      if (crossing.empty()) return strip;
      if (attempt >= kAttempts) {
        const Tri& t = strip[crossing[0]];
        throw CutError("the solid cut's gap strip would cross the bone surface near " +
                       at((work.pos[t[0]] + work.pos[t[1]] + work.pos[t[2]]) / 3.0) + " (" +
                       std::to_string(crossing.size()) + " strip triangles); refused (try another place or direction)");
      }
      ++report.stripReroutes;
      for (uint32_t k : crossing) {
        std::array<uint32_t, 3> key{strip[k][0], strip[k][1], strip[k][2]};
        std::sort(key.begin(), key.end());
        forbidden.insert(key);
      }
    }
  }

  ContourCutResult finish() {
    if (finished) throw CutError("the contour cut is already finished");
    finished = true;
    const double t0 = nowMs();
    Track& outer = tracks[0];
    if (outer.points.size() < 2) throw CutError("a contour needs two points at least");
    const bool closed =
        outer.points.size() >= 3 && glm::length(outer.points.back() - outer.points.front()) <= params.closeDistance;
    if (params.solid && !closed)
      throw CutError("a solid cut needs a closed contour: its ends are " +
                     std::to_string(glm::length(outer.points.back() - outer.points.front())) + " mm apart (more than " +
                     std::to_string(params.closeDistance) + ")");
    report.closed = closed;
    for (int k = 0; k < nTracks; ++k) {
      Track& track = tracks[k];
      track.closed = closed;
      rewalkDirty(track);
      if (closed) storeWalk(track, uint32_t(track.points.size() - 1), walk(track, uint32_t(track.points.size() - 1)));
    }
    // Re-routed nodes that make the contour cross or touch itself (found by the triangulation, before
    // anything changes) give way to the contour as sampled.
    std::vector<Node> sampledNodes[2];
    std::vector<Gap> sampledGaps[2];
    const size_t nPositions = work.pos.size();
    const ContourCutReport unsampled = report;
    ContourCutReport sampledReport;
    double tReroute0 = 0;
    auto sampleAndReroute = [&] {
      const size_t rewalks = report.rewalks;
      report = unsampled;
      for (int k = 0; k < nTracks; ++k) rewalkDirty(tracks[k]);
      report.rewalks += rewalks - unsampled.rewalks;
      for (int k = 0; k < nTracks; ++k) sample(tracks[k]);
      for (int k = 0; k < nTracks; ++k) sampledNodes[k] = tracks[k].nodes, sampledGaps[k] = tracks[k].gaps;
      sampledReport = report;
      if (tReroute0 == 0) tReroute0 = nowMs();
      rerouted = 0;
      rerouteShortSegments();
    };
    sampleAndReroute();
    relocateRefinementVertices(sampleAndReroute);
    const double t1 = nowMs();
    // A re-routed contour that crosses or touches itself (found by the insertion, before the mesh
    // changes) is re-routed again from the contour as sampled, with the stretches at the place it failed
    // left as they are; after three tries, the contour as sampled is inserted.
    for (int attempt = 0;; ++attempt) {
      try {
        insert();
        break;
      } catch (const CutError&) {
        if (rerouted == 0 || insertApplied) throw;
        for (int k = 0; k < nTracks; ++k) tracks[k].nodes = sampledNodes[k], tracks[k].gaps = sampledGaps[k];
        work.pos.resize(nPositions);
        report = sampledReport;
        rerouted = 0;
        if (failedTriangle != kNone) frozenTriangles.insert(failedTriangle);
        if (failedVertex != kNone) frozenVertices.insert(failedVertex);
        failedTriangle = failedVertex = kNone;
        if (attempt < 3) rerouteShortSegments();
      }
    }
    const double t2 = nowMs();
    bool separated = true;
    for (int k = 0; k < nTracks; ++k) separated = separate(tracks[k]) && separated;
    if (params.solid && !separated)
      throw CutError(
          "the solid cut does not separate the bone: the outer or the inner contour does not cut a region "
          "off its surface");
    report.separated = separated;
    const double t3 = nowMs();

    // === The gap (4.3): the strip between the outer and the inner loop, facing out of the fragment.
    std::vector<Tri> strip;
    if (params.solid) {
      std::vector<uint32_t> loops[2];
      for (int k = 0; k < 2; ++k) {
        Track& track = tracks[k];
        for (const Node& n : track.nodes) loops[k].push_back(n.id);
        // Does the fragment's disk run the loop forwards (its half-edge nodes[0] -> nodes[1])?
        const uint32_t h = findHalfEdge(loops[k][0], loops[k][1], track.gaps[0].triangle);
        const bool fragmentSide =
            std::find(track.region.begin(), track.region.end(), engine::triangleOf(h)) != track.region.end();
        const bool forward = (work.tri[engine::triangleOf(h)][h % 3] == loops[k][0]) == fragmentSide;
        // p must run against the outer disk, q along the inner disk.
        if ((k == 0) == forward) std::reverse(loops[k].begin(), loops[k].end());
      }
      strip = closingStrip(loops[0], loops[1]);
      report.stripTriangles = strip.size();
      // The remainder is closed when the input was and the reversed strip covers, in the opposite
      // direction, each contour half-edge the fragment's removal leaves open.
      std::unordered_set<uint32_t> regionSet;
      for (int k = 0; k < 2; ++k) regionSet.insert(tracks[k].region.begin(), tracks[k].region.end());
      std::unordered_map<uint64_t, int> open;
      for (const Tri& t : strip)
        for (int i = 0; i < 3; ++i) ++open[directedKey(t[(i + 1) % 3], t[i])];  // reversed: t[0] t[2] t[1]
      bool closedRemainder = true;
      for (int k = 0; k < 2; ++k) {
        const Track& track = tracks[k];
        for (size_t i = 0; i < track.gaps.size(); ++i) {
          const uint32_t a = track.nodes[i].id, b = track.nodes[(i + 1) % track.nodes.size()].id;
          uint32_t h = findHalfEdge(a, b, track.gaps[i].triangle);
          if (regionSet.count(engine::triangleOf(h))) h = work.opp[h];
          if (h >= engine::kNonManifold || regionSet.count(engine::triangleOf(h))) {
            closedRemainder = false;
            continue;
          }
          const uint32_t x = work.tri[engine::triangleOf(h)][h % 3], y = work.tri[engine::triangleOf(h)][(h + 1) % 3];
          auto it = open.find(directedKey(y, x));
          if (it == open.end() || it->second != 1) closedRemainder = false;
        }
      }
      report.remainderClosed = closedRemainder && target.adjacency().isClosed();
    }
    const double t4 = nowMs();

    // === Measures of what the cut created (before the arrays move into the result).
    std::vector<uint32_t> changed = newTriangles;
    for (uint32_t t = work.nT0; t < work.tri.size(); ++t) changed.push_back(t);
    for (uint32_t t : work.modified) changed.push_back(t);
    std::sort(changed.begin(), changed.end());
    changed.erase(std::unique(changed.begin(), changed.end()), changed.end());
    {
      double shortest = 1e300, smallest = M_PI;
      std::unordered_set<uint64_t> counted;
      auto edge = [&](uint32_t u, uint32_t w) {
        if (!counted.insert(edgeKey(u, w)).second) return;
        const double l = glm::length(work.pos[u] - work.pos[w]);
        shortest = std::min(shortest, l);
        report.newEdgesShorterThanTau += l < tau;
      };
      for (uint32_t t : changed) {
        const Tri& tri = work.tri[t];
        smallest = std::min(smallest, engine::triangleMinAngle(work.pos[tri[0]], work.pos[tri[1]], work.pos[tri[2]]));
        for (int i = 0; i < 3; ++i)
          if (tri[i] >= work.nV0 || tri[(i + 1) % 3] >= work.nV0) edge(tri[i], tri[(i + 1) % 3]);
      }
      for (const Tri& tri : strip) {  // the strip's edges across the wall are new even between old vertices
        smallest = std::min(smallest, engine::triangleMinAngle(work.pos[tri[0]], work.pos[tri[1]], work.pos[tri[2]]));
        for (int i = 0; i < 3; ++i)
          if (!barrier.count(edgeKey(tri[i], tri[(i + 1) % 3])) || tri[i] >= work.nV0 || tri[(i + 1) % 3] >= work.nV0)
            edge(tri[i], tri[(i + 1) % 3]);
      }
      report.shortestNewEdge = shortest < 1e300 ? shortest : 0.0;
      report.smallestNewAngleDeg = smallest * 180.0 / M_PI;
      double dev = 0;
      for (int k = 0; k < nTracks; ++k) dev = std::max(dev, deviation(tracks[k]));
      report.hausdorff = dev;
    }
    const double t5 = nowMs();

    // === Assembly: the fragment (small) gets its own vertices; the remainder takes the working arrays.
    ContourCutResult result;
    for (int k = 0; k < nTracks; ++k) {
      std::vector<Vec3>& traced = k == 0 ? result.tracedContour : result.innerTracedContour;
      std::vector<Vec3>& vertex = k == 0 ? result.vertexContour : result.innerVertexContour;
      traced = tracks[k].points;
      for (const Node& n : tracks[k].nodes) vertex.push_back(work.pos[n.id]);
    }
    std::vector<uint32_t> region;
    if (separated)
      for (int k = 0; k < nTracks; ++k) region.insert(region.end(), tracks[k].region.begin(), tracks[k].region.end());
    {
      std::unordered_map<uint32_t, uint32_t> local;
      auto add = [&](Tri t, uint32_t parent) {
        for (uint32_t& v : t) {
          auto [it, inserted] = local.emplace(v, uint32_t(result.fragment.positions.size()));
          if (inserted) result.fragment.positions.push_back(work.pos[v]);
          v = it->second;
        }
        result.fragment.triangles.push_back(t);
        result.fragmentParent.push_back(parent);
      };
      for (uint32_t t : region) add(work.tri[t], work.origin(t));
      for (const Tri& t : strip) add(t, kStripTriangle);
    }
    // Remainder volume from the input's by local differences: the triangles that changed or left.
    {
      const TriMesh& mesh = target.mesh();
      std::unordered_set<uint32_t> regionSet(region.begin(), region.end());
      double v = report.inputVolume;
      for (uint32_t t : work.modified)
        v -= tetVolume(mesh.positions[mesh.triangles[t][0]], mesh.positions[mesh.triangles[t][1]],
                       mesh.positions[mesh.triangles[t][2]]);
      for (uint32_t t : region)
        if (t < work.nT0 && !work.modified.count(t))
          v -= tetVolume(mesh.positions[mesh.triangles[t][0]], mesh.positions[mesh.triangles[t][1]],
                         mesh.positions[mesh.triangles[t][2]]);
      for (uint32_t t : changed)
        if (!regionSet.count(t)) v += tetVolume(work.corner(t, 0), work.corner(t, 1), work.corner(t, 2));
      for (const Tri& t : strip) v -= tetVolume(work.pos[t[0]], work.pos[t[1]], work.pos[t[2]]);
      report.remainderVolume = v;
    }
    result.remainderParent = std::move(work.parent);
    result.remainder.positions = std::move(work.pos);
    result.remainder.triangles = std::move(work.tri);
    std::sort(region.begin(), region.end(), std::greater<>());
    for (uint32_t t : region) {
      result.remainder.triangles[t] = result.remainder.triangles.back();
      result.remainder.triangles.pop_back();
      result.remainderParent[t] = result.remainderParent.back();
      result.remainderParent.pop_back();
    }
    for (const Tri& t : strip) {
      result.remainder.triangles.push_back({t[0], t[2], t[1]});
      result.remainderParent.push_back(kStripTriangle);
    }
    report.fragmentVolume = engine::signedVolume(result.fragment);
    report.fragmentTriangles = result.fragment.nTriangles();
    report.remainderTriangles = result.remainder.nTriangles();
    {
      const engine::MeshAdjacency fragmentAdjacency(result.fragment);
      report.fragmentClosed = separated && fragmentAdjacency.isClosed() && fragmentAdjacency.isManifold();
    }
    // A solid cut gives two closed solids or none: no open part is ever returned (issue 8, no silent failure).
    if (params.solid && (!report.fragmentClosed || !report.remainderClosed))
      throw CutError(std::string("the solid cut would leave the ") +
                     (report.fragmentClosed ? "remainder" : "fragment") +
                     " open (the outer and inner contours do not bound one plug of bone here); refused");
    const double t6 = nowMs();
    report.timingsMs = {{"project", tProject},       {"refine", tRefine},
                        {"intersect", tIntersect},   {"sample", t1 - t0},
                        {"reroute", t1 - tReroute0}, {"insert", t2 - t1},
                        {"separate", t3 - t2},       {"gap", t4 - t3},
                        {"measure", t5 - t4},        {"assemble", t6 - t5},
                        {"finish", t6 - t0},         {"cut", tProject + tRefine + tIntersect + (t6 - t0)}};
    result.report = report;
    return result;
  }
};

ContourCutSession::ContourCutSession(const CutTarget& target, const engine::AabbTree& tree,
                                     const ContourCutParams& params)
    : impl_(std::make_unique<Impl>(target, tree, params)) {}
ContourCutSession::~ContourCutSession() = default;

void ContourCutSession::addPoint(const Vec3& p) { impl_->addPoint(p); }
size_t ContourCutSession::nPoints() const { return impl_->tracks[0].points.size(); }
ContourCutResult ContourCutSession::finish() { return impl_->finish(); }

ContourCutResult cutByContour(const CutTarget& target, const engine::AabbTree& tree, const std::vector<Vec3>& polyline,
                              const ContourCutParams& params) {
  ContourCutSession session(target, tree, params);
  for (const Vec3& p : polyline) session.addPoint(p);
  return session.finish();
}

ContourCutResult cutByContour(const TriMesh& mesh, const std::vector<Vec3>& polyline, const ContourCutParams& params) {
  const double t0 = nowMs();
  const CutTarget target(mesh);
  const engine::AabbTree tree(mesh);
  const double prepare = nowMs() - t0;
  ContourCutResult result = cutByContour(target, tree, polyline, params);
  result.report.timingsMs["prepare"] = prepare;
  result.report.timingsMs["cut"] += prepare;
  return result;
}

void compactMesh(TriMesh& mesh) {
  std::vector<uint32_t> id(mesh.nVertices(), kNone);
  for (const Tri& t : mesh.triangles)
    for (uint32_t v : t) id[v] = 0;
  uint32_t next = 0;
  for (uint32_t v = 0; v < id.size(); ++v) {
    if (id[v] == kNone) continue;
    id[v] = next;
    mesh.positions[next++] = mesh.positions[v];  // next <= v
  }
  mesh.positions.resize(next);
  for (Tri& t : mesh.triangles)
    for (uint32_t& v : t) v = id[v];
}

}  // namespace cut
