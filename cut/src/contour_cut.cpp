#include "cut/contour_cut.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <set>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include <glm/geometric.hpp>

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
  std::vector<uint32_t> originNew;                                // input triangle of working triangle nT0 + i
  std::unordered_map<uint32_t, std::vector<uint32_t>> children;   // input triangle -> working triangles added
  std::unordered_set<uint32_t> modified;                          // working triangles < nT0 that changed
  uint32_t nT0 = 0, nV0 = 0;

  uint32_t origin(uint32_t t) const { return t < nT0 ? t : originNew[t - nT0]; }
  bool isNewOrModified(uint32_t t) const { return t >= nT0 || modified.count(t) > 0; }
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
    originNew.push_back(from);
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
  uint32_t seg = 0;       // traced segment it came from (for the deviation measure)
  uint32_t id = kNone;    // vertex id once inserted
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
  std::unordered_map<uint32_t, std::vector<uint32_t>> pointsIn;  // working triangle -> point indices
  std::unordered_map<uint32_t, std::vector<uint32_t>> touched;   // working triangle -> walks crossing it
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
    work.pos = mesh.positions;
    work.tri = mesh.triangles;
    work.nT0 = uint32_t(mesh.nTriangles());
    work.nV0 = uint32_t(mesh.nVertices());
    work.opp.resize(adjacency.nHalfEdges());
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
      int best = 0;
      double shortest = 1e300;
      for (int i = 0; i < 3; ++i) {
        const double l = glm::length(work.corner(t, (i + 2) % 3) - 0.5 * (work.corner(t, i) + work.corner(t, (i + 1) % 3)));
        if (l < shortest) shortest = l, best = i;
      }
      split(t, best);
    }
  }

  // === Intersection points (3.3.3): walk over the surface from point i to the next one.
  SegmentWalk walk(const Track& track, uint32_t i) {
    const uint32_t j = (i + 1) % uint32_t(track.points.size());
    const Vec3 s0 = track.points[i], s1 = track.points[j];
    const uint32_t target = track.triangle[j];
    SegmentWalk out;
    Vec3 p = s0;
    uint32_t t = track.triangle[i], atVertex = kNone;
    int excluded = -1;
    auto snap = [&](const Vec3& e, std::initializer_list<uint32_t> candidates) {
      uint32_t best = kNone;
      double bestDistance = tau;
      for (uint32_t w : candidates) {
        const double d = glm::length(work.pos[w] - e);
        if (d < bestDistance && pointSegmentDistance(work.pos[w], s0, s1) < tau) bestDistance = d, best = w;
      }
      return best;
    };
    for (int step = 0; step < 100000; ++step) {
      if (atVertex == kNone) {
        if (t == target) {
          out.gaps.push_back({t, false});
          return out;
        }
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
        if (exitEdge < 0) {  // q lies straight above p: leave through the edge nearest to q
          double nearest = 1e300;
          for (int k = 0; k < 3; ++k) {
            if (k == excluded) continue;
            const double dist = pointSegmentDistance(s1, work.corner(t, k), work.corner(t, (k + 1) % 3));
            if (dist < nearest) nearest = dist, exitEdge = k;
          }
        }
        const uint32_t x = work.tri[t][exitEdge], y = work.tri[t][(exitEdge + 1) % 3], c = work.tri[t][(exitEdge + 2) % 3];
        const double s = closestOnSegmentToSegment(work.pos[x], work.pos[y], s0, s1);
        const Vec3 e = work.pos[x] + s * (work.pos[y] - work.pos[x]);
        out.gaps.push_back({t, false});
        const uint32_t w = snap(e, {x, y, c});
        if (w != kNone) {
          out.crossings.push_back({NodeKind::Vertex, w, 0, work.pos[w], i, kNone});
          atVertex = w;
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
        if (std::find(fanScratch.begin(), fanScratch.end(), target) != fanScratch.end()) {
          out.gaps.push_back({target, false});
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
          const bool inWedge = glm::dot(glm::cross(x - work.pos[v], qp), n) >= 0 &&
                               glm::dot(glm::cross(qp, y - work.pos[v]), n) >= 0;
          const double sx = closestOnSegmentToSegment(x, y, work.pos[v], s1);
          const double score = pointSegmentDistance(x + sx * (y - x), work.pos[v], s1);
          if ((inWedge && !bestInWedge) || (inWedge == bestInWedge && score < bestScore))
            best = g, bestScore = score, bestInWedge = inWedge;
        }
        if (best == kNone) throw CutError("the contour cannot be followed over the surface near " + at(work.pos[v]));
        const uint32_t g = best;
        const int k = work.cornerOf(g, v);
        const uint32_t x = work.tri[g][(k + 1) % 3], y = work.tri[g][(k + 2) % 3];
        const double s = closestOnSegmentToSegment(work.pos[x], work.pos[y], s0, s1);
        const Vec3 e = work.pos[x] + s * (work.pos[y] - work.pos[x]);
        const uint32_t w = snap(e, {x, y});
        if (w != kNone) {
          out.gaps.push_back({g, true});
          out.crossings.push_back({NodeKind::Vertex, w, 0, work.pos[w], i, kNone});
          atVertex = w;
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
    for (const Node& n : w.crossings)
      if (n.kind == NodeKind::Edge) {  // both sides of the edge: a split of either moves the point's edge
        for (uint32_t t : {w.gaps.front().triangle}) (void)t;
      }
    if (track.walks.size() <= i) track.walks.resize(i + 1);
    track.walks[i] = std::move(w);
  }

  void rewalkDirty(Track& track) {
    while (!track.dirty.empty()) {
      const uint32_t i = *track.dirty.begin();
      track.dirty.erase(track.dirty.begin());
      if (i >= track.walks.size()) continue;
      ++report.rewalks;
      storeWalk(track, i, walk(track, i));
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
      if (track.walks.size() > pi - (pi > 0)) track.walks.resize(pi > 0 ? pi - 1 : 0);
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
        if (best < tau) {
          node = moved;
          onBorder[end] = true;
        }
      }
      track.endsOnBorder = onBorder[0] && onBorder[1];
    }
    // Merge nodes that coincide (a traced point on an edge it crosses): keep the vertex or edge point.
    {
      const double eps = 1e-4 * tau;
      auto rank = [](const Node& x) { return x.kind == NodeKind::Vertex ? 2 : (x.kind == NodeKind::Edge ? 1 : 0); };
      std::vector<Node> f2;
      std::vector<Gap> g2;
      for (size_t k = 0; k < fine.size(); ++k) {
        if (!f2.empty() && glm::length(fine[k].p - f2.back().p) < eps &&
            !(fine[k].kind == NodeKind::Vertex && f2.back().kind == NodeKind::Vertex && fine[k].a != f2.back().a)) {
          // drop the gap between them; the later gap replaces it when the earlier node goes
          if (rank(fine[k]) > rank(f2.back())) {
            f2.back() = fine[k];
            if (!g2.empty()) {
              // the gap before the dropped earlier node stays
            }
          }
          continue;  // the gap k-1 (between them) is dropped by not pushing it
        }
        if (k > 0) g2.push_back(gaps[k - 1]);
        f2.push_back(fine[k]);
      }
      if (track.closed) {
        g2.push_back(gaps.back());
        if (f2.size() > 1 && glm::length(f2.back().p - f2.front().p) < eps) {
          if (rank(f2.back()) > rank(f2.front())) f2.front() = f2.back();
          f2.pop_back();
          g2.erase(g2.end() - 2);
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
};

ContourCutSession::ContourCutSession(const CutTarget& target, const engine::AabbTree& tree,
                                     const ContourCutParams& params)
    : impl_(std::make_unique<Impl>(target, tree, params)) {}
ContourCutSession::~ContourCutSession() = default;

void ContourCutSession::addPoint(const Vec3& p) { impl_->addPoint(p); }
size_t ContourCutSession::nPoints() const { return impl_->tracks[0].points.size(); }

}  // namespace cut
