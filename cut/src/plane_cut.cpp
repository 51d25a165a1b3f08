#include "cut/plane_cut.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <numeric>
#include <map>
#include <optional>
#include <unordered_set>
#include <unordered_map>

#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>

#include "cap_check.h"
#include "cut/section_cap.h"
#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"

namespace cut {

using engine::Tri;
using engine::TriMesh;
using engine::Vec3;
using engine::Aabb;

namespace {

double nowMs() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

using engine::triangleMinAngle;

// Area of the part of triangle (p, with signed distances s) where s > 0: the paper's side rule for
// elements that lie within rho of the plane.
double areaAbove(const Vec3 p[3], const double s[3]) {
  Vec3 poly[4];
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    if (s[i] > 0) poly[n++] = p[i];
    if ((s[i] > 0) != (s[j] > 0)) poly[n++] = p[i] + (s[i] / (s[i] - s[j])) * (p[j] - p[i]);
  }
  double area = 0;
  for (int i = 1; i + 1 < n; ++i) area += 0.5 * glm::length(glm::cross(poly[i] - poly[0], poly[i + 1] - poly[0]));
  return area;
}

uint64_t edgeKey(uint32_t a, uint32_t b) { return uint64_t(std::min(a, b)) << 32 | std::max(a, b); }

// The solid each component belongs to: a component facing outward (positive volume) is a solid of its
// own; a cavity (negative volume) belongs to the smallest solid whose bounding box holds it.
std::vector<uint32_t> solidOfComponent(const TriMesh& mesh, const engine::Components& components) {
  std::vector<double> volume(components.count, 0.0);
  std::vector<engine::Aabb> box(components.count);
  for (uint32_t t = 0; t < mesh.nTriangles(); ++t) {
    const Tri& tri = mesh.triangles[t];
    const uint32_t c = components.ofTriangle[t];
    volume[c] += glm::dot(mesh.positions[tri[0]], glm::cross(mesh.positions[tri[1]], mesh.positions[tri[2]])) / 6.0;
    for (uint32_t v : tri) box[c].extend(mesh.positions[v]);
  }
  std::vector<uint32_t> solid(components.count);
  for (uint32_t c = 0; c < components.count; ++c) {
    solid[c] = c;
    if (volume[c] >= 0) continue;
    double best = 1e300;
    for (uint32_t o = 0; o < components.count; ++o) {
      const bool holds = volume[o] > 0 && glm::all(glm::lessThanEqual(box[o].lo, box[c].lo)) &&
                         glm::all(glm::greaterThanEqual(box[o].hi, box[c].hi));
      if (holds && volume[o] < best) best = volume[o], solid[c] = o;
    }
  }
  return solid;
}

// Whether p lies inside the closed mesh, by the parity of crossings of a skew ray through every
// triangle (O(#T); only used for the rare cavity pieces). Rays that pass within 1e-9 of an edge
// are discarded and another direction is tried.
bool insideByParity(const TriMesh& mesh, const Vec3& p) {
  const Vec3 directions[] = {{0.5773502691896258, 0.5774502691896258, 0.5772502691896258},
                             {-0.6123724356957945, 0.3535533905932738, 0.7071067811865476},
                             {0.2672612419124244, -0.8017837257372732, 0.5345224838248488}};
  for (const Vec3& dir : directions) {
    size_t crossings = 0;
    bool grazed = false;
    for (const Tri& t : mesh.triangles) {
      const Vec3 a = mesh.positions[t[0]], e1 = mesh.positions[t[1]] - a, e2 = mesh.positions[t[2]] - a;
      const Vec3 pv = glm::cross(dir, e2);
      const double det = glm::dot(e1, pv);
      if (det == 0.0) continue;
      const Vec3 tv = p - a, qv = glm::cross(tv, e1);
      const double u = glm::dot(tv, pv) / det, v = glm::dot(dir, qv) / det, d = glm::dot(e2, qv) / det;
      if (d <= 0.0) continue;
      const double eps = 1e-9;
      if (u < -eps || v < -eps || u + v > 1.0 + eps) continue;
      if (u < eps || v < eps || u + v > 1.0 - eps) {
        grazed = true;
        break;
      }
      ++crossings;
    }
    if (!grazed) return crossings % 2 == 1;
  }
  return false;
}

// A piece of negative volume is a cavity (the inside of a bone's inner table, an air cell) that no
// longer touches its solid after the cut: it belongs to the smallest positive piece on its side that
// encloses it, so every piece is a solid. Merged in place; parent maps follow.
void mergeCavitiesIntoTheirSolids(std::vector<PlaneCutPiece>& pieces) {
  std::vector<Aabb> boxes(pieces.size());
  for (size_t i = 0; i < pieces.size(); ++i) boxes[i] = pieces[i].mesh.bounds();
  std::vector<int> into(pieces.size(), -1);
  for (size_t c = 0; c < pieces.size(); ++c) {
    if (!(pieces[c].volume < 0.0) || pieces[c].mesh.positions.empty()) continue;
    const Vec3 p = pieces[c].mesh.positions[pieces[c].mesh.triangles.front()[0]];
    int best = -1;
    for (size_t s = 0; s < pieces.size(); ++s) {
      if (s == c || !(pieces[s].volume > 0.0) || pieces[s].side != pieces[c].side) continue;
      const Aabb& b = boxes[s];
      if (p.x < b.lo.x || p.y < b.lo.y || p.z < b.lo.z || p.x > b.hi.x || p.y > b.hi.y || p.z > b.hi.z) continue;
      if (best >= 0 && pieces[s].volume >= pieces[size_t(best)].volume) continue;
      if (insideByParity(pieces[s].mesh, p)) best = int(s);
    }
    into[c] = best;
  }
  for (size_t c = 0; c < pieces.size(); ++c) {
    if (into[c] < 0) continue;
    PlaneCutPiece& solid = pieces[size_t(into[c])];
    const PlaneCutPiece& cavity = pieces[c];
    const uint32_t base = uint32_t(solid.mesh.positions.size());
    solid.mesh.positions.insert(solid.mesh.positions.end(), cavity.mesh.positions.begin(), cavity.mesh.positions.end());
    for (const Tri& t : cavity.mesh.triangles) solid.mesh.triangles.push_back({base + t[0], base + t[1], base + t[2]});
    solid.parentTriangle.insert(solid.parentTriangle.end(), cavity.parentTriangle.begin(), cavity.parentTriangle.end());
    solid.volume += cavity.volume;
  }
  std::vector<PlaneCutPiece> kept;
  for (size_t i = 0; i < pieces.size(); ++i)
    if (into[i] < 0) kept.push_back(std::move(pieces[i]));
  pieces = std::move(kept);
}

}  // namespace

namespace {

// One attempt at the cut. Vertices in released are not snapped to the plane even within rho. When the
// cap would cross the surface next to it, returns nothing and fills retry with the vertices to release.
std::optional<PlaneCutResult> attempt(const CutTarget& target, const Vec3& n, double rho, bool capped,
                                      const std::vector<double>& dist, const std::vector<uint8_t>& isNear,
                                      const std::vector<uint32_t>& nearTriangles, std::vector<Vec3>& positions,
                                      const std::unordered_set<uint32_t>& released, bool releaseAll,
                                      std::vector<uint32_t>& retry, double t0, size_t attemptNumber) {
  const double tAttempt = nowMs();
  const TriMesh& mesh = target.mesh();
  const engine::MeshAdjacency& adjacency = target.adjacency();
  const engine::Components& inputComponents = target.components();
  PlaneCutResult result;
  PlaneCutReport& report = result.report;
  report.rho = rho;
  report.capped = capped;
  report.releasedVertices = released.size();

  // === Find: label every vertex above (+1), below (-1) or on the plane (0).
  const uint32_t nv = uint32_t(mesh.nVertices());
  std::vector<int8_t> label(nv);
  size_t nAbove = 0, nBelow = 0;
  for (uint32_t v = 0; v < nv; ++v) {
    label[v] = dist[v] > rho ? 1 : (dist[v] < -rho ? -1 : 0);
    if (label[v] == 0 && dist[v] != 0.0 && (releaseAll || released.count(v))) {
      label[v] = dist[v] > 0 ? 1 : -1;
      report.releasedVertices += releaseAll;
    }
    if (!target.isReferenced(v)) continue;  // vertices no triangle uses do not make a side
    nAbove += dist[v] > rho;                // beyond rho, whatever was released
    nBelow += dist[v] < -rho;
  }
  if (nAbove == 0 || nBelow == 0)
    throw CutError(std::string("the plane misses the mesh: every vertex is ") + (nAbove ? "above" : "below") +
                   " it or within rho of it");
  const double t1 = nowMs();

  // === Split: each edge from above to below once, each straddling triangle into two or three.
  positions.resize(nv);  // the input's positions; an earlier attempt may have appended to them
  std::unordered_map<uint64_t, uint32_t> splitVertex;
  auto splitPoint = [&](uint32_t a, uint32_t b) {
    auto [it, inserted] = splitVertex.emplace(edgeKey(a, b), uint32_t(positions.size()));
    if (inserted) {
      const uint32_t lo = std::min(a, b), hi = std::max(a, b);  // the same point from both triangles
      const double t = std::clamp(dist[lo] / (dist[lo] - dist[hi]), 0.0, 1.0);
      positions.push_back(positions[lo] + t * (positions[hi] - positions[lo]));
    }
    return it->second;
  };
  const size_t nt = mesh.nTriangles();
  std::vector<Tri> tris;
  std::vector<int8_t> side;       // +1 above, -1 below
  std::vector<uint32_t> parent;
  std::vector<char> isNew;        // split sub-triangle
  auto emit = [&](const Tri& t, int8_t s, uint32_t from, bool created) {
    tris.push_back(t);
    side.push_back(s);
    parent.push_back(from);
    isNew.push_back(created);
  };
  // Far triangles (all three corners beyond rho on one side) stay in the input's arrays; only the
  // near ones (a corner within rho, or corners on both sides) become local elements.
  for (uint32_t t : nearTriangles) {
    const Tri& tri = mesh.triangles[t];
    const int8_t l[3] = {label[tri[0]], label[tri[1]], label[tri[2]]};
    const bool hasAbove = l[0] > 0 || l[1] > 0 || l[2] > 0, hasBelow = l[0] < 0 || l[1] < 0 || l[2] < 0;
    if (!(hasAbove && hasBelow)) {
      int8_t s = hasAbove ? 1 : -1;
      if (!hasAbove && !hasBelow) {  // within rho of the plane: the side with more of its area
        const Vec3 p[3] = {mesh.positions[tri[0]], mesh.positions[tri[1]], mesh.positions[tri[2]]};
        const double sd[3] = {dist[tri[0]], dist[tri[1]], dist[tri[2]]};
        s = areaAbove(p, sd) >= 0.5 * engine::triangleArea(mesh, t) ? 1 : -1;
      }
      emit(tri, s, t, false);
      continue;
    }
    ++report.straddlingTriangles;
    // Rotate so that corner 0 is the one on the plane (one zero) or the lone side (no zero).
    int r = 0;
    const int zeros = (l[0] == 0) + (l[1] == 0) + (l[2] == 0);
    for (int i = 0; i < 3; ++i)
      if (zeros == 1 ? l[i] == 0 : (l[i] != l[(i + 1) % 3] && l[i] != l[(i + 2) % 3])) r = i;
    const uint32_t v0 = tri[r], v1 = tri[(r + 1) % 3], v2 = tri[(r + 2) % 3];
    if (zeros == 1) {
      const uint32_t p = splitPoint(v1, v2);
      emit({v0, v1, p}, label[v1], t, true);
      emit({v0, p, v2}, label[v2], t, true);
    } else {
      const uint32_t p = splitPoint(v0, v1), q = splitPoint(v0, v2);
      emit({v0, p, q}, label[v0], t, true);
      // The quad p v1 v2 q: the Delaunay diagonal is the one with the larger smallest angle.
      const Vec3 &P = positions[p], &A = positions[v1], &B = positions[v2], &Q = positions[q];
      const double viaPB = std::min(triangleMinAngle(P, A, B), triangleMinAngle(P, B, Q));
      const double viaQA = std::min(triangleMinAngle(P, A, Q), triangleMinAngle(Q, A, B));
      if (viaPB >= viaQA) {
        emit({p, v1, v2}, label[v1], t, true);
        emit({p, v2, q}, label[v1], t, true);
      } else {
        emit({p, v1, q}, label[v1], t, true);
        emit({q, v1, v2}, label[v1], t, true);
      }
    }
  }
  report.splitEdges = positions.size() - nv;
  const double t2 = nowMs();

  // === Separate: the border edges between the sides, chained into loops.
  auto onPlane = [&](uint32_t v) { return v >= nv || label[v] == 0; };
  struct EdgeUse {
    int above = 0, below = 0;
    uint32_t from = 0, to = 0;  // as the above triangle runs it
    uint32_t parent = 0;        // the input triangle of the above triangle
  };
  std::unordered_map<uint64_t, EdgeUse> bandEdges;
  for (size_t t = 0; t < tris.size(); ++t) {
    const Tri& tri = tris[t];
    if (int(onPlane(tri[0])) + onPlane(tri[1]) + onPlane(tri[2]) < 2) continue;
    for (int i = 0; i < 3; ++i) {
      const uint32_t a = tri[i], b = tri[(i + 1) % 3];
      if (!onPlane(a) || !onPlane(b)) continue;
      EdgeUse& e = bandEdges[edgeKey(a, b)];
      if (side[t] > 0) {
        ++e.above;
        e.from = a;
        e.to = b;
        e.parent = parent[t];
      } else {
        ++e.below;
      }
    }
  }
  // The border: edges between an above and a below triangle, as the above side runs them. Where the
  // plane touches a saddle, a vertex carries two passages of the border; that is allowed (each part
  // gets one copy of the vertex per fan below), but every border vertex must be entered as often as
  // it is left.
  std::vector<std::pair<uint32_t, uint32_t>> border;
  std::vector<uint32_t> borderComponent;  // the input component each border edge belongs to
  std::unordered_map<uint32_t, int> balance;  // out - in
  for (const auto& [key, e] : bandEdges) {
    if (e.above != 1 || e.below != 1) continue;
    border.emplace_back(e.from, e.to);
    borderComponent.push_back(inputComponents.ofTriangle[e.parent]);
    ++balance[e.from];
    --balance[e.to];
  }
  for (const auto& [v, b] : balance)
    if (b != 0 && capped)
      throw CutError("a border of the section does not close near (" + std::to_string(positions[v].x) + ", " +
                     std::to_string(positions[v].y) + ", " + std::to_string(positions[v].z) + ")");
  auto onBorder = [&](uint32_t v) { return balance.count(v) > 0; };

  // Chords: an edge inside one side whose two ends are both on the border. The cap may take the same
  // two vertices as one of its edges, which would give that edge three triangles; split each chord at
  // its midpoint (it stays within rho of the plane, the surface is unchanged).
  if (capped) {
    std::unordered_map<uint64_t, uint32_t> chordMidpoint;
    for (const auto& [key, e] : bandEdges) {
      const uint32_t a = uint32_t(key >> 32), b = uint32_t(key & 0xffffffffu);
      if (!(e.above == 1 && e.below == 1) && onBorder(a) && onBorder(b)) {
        chordMidpoint.emplace(key, uint32_t(positions.size()));
        positions.push_back(0.5 * (positions[a] + positions[b]));
      }
    }
    report.splitEdges += chordMidpoint.size();
    if (!chordMidpoint.empty()) {
      const size_t count = tris.size();
      for (size_t t = 0; t < count; ++t) {
        std::vector<Tri> pending{tris[t]}, done;
        while (!pending.empty()) {
          const Tri tri = pending.back();
          pending.pop_back();
          int i = 0;
          while (i < 3 && !chordMidpoint.count(edgeKey(tri[i], tri[(i + 1) % 3]))) ++i;
          if (i == 3) {
            done.push_back(tri);
            continue;
          }
          const uint32_t a = tri[i], b = tri[(i + 1) % 3], c = tri[(i + 2) % 3], m = chordMidpoint[edgeKey(a, b)];
          pending.push_back({a, m, c});
          pending.push_back({m, b, c});
        }
        if (done.size() == 1) continue;
        tris[t] = done[0];
        isNew[t] = 1;
        for (size_t k = 1; k < done.size(); ++k) emit(done[k], side[t], parent[t], true);
      }
    }
  }

  // Loops, for the report: connected groups of border edges (a pinch joins two loops into one).
  {
    std::unordered_map<uint32_t, uint32_t> root;
    std::function<uint32_t(uint32_t)> find = [&](uint32_t v) {
      auto it = root.find(v);
      if (it == root.end() || it->second == v) return v;
      return it->second = find(it->second);
    };
    for (const auto& [a, b] : border) {
      root.emplace(a, a);
      root.emplace(b, b);
      const uint32_t ra = find(a), rb = find(b);
      if (ra != rb) root[ra] = rb;
    }
    for (const auto& [v, r] : root) {
      report.borderLoops += find(v) == v;
      report.maxBorderDistance = std::max(report.maxBorderDistance, v < nv ? std::abs(dist[v]) : 0.0);
    }
  }
  const double t3 = nowMs();

  // === Cap the section: one triangulation, used by both sides with opposite orientations.
  std::vector<Tri> cap;
  if (capped) {
    // One triangulation of the whole section first: nested loops (outer and inner table) are holes and
    // islands of each other. If the loops cross, the input holds several solids that overlap (separate
    // bones of one segmentation): cap each solid on its own, a cavity going with the solid around it.
    try {
      cap = capSection(positions, border, n);
    } catch (const engine::GeometryError&) {
      const std::vector<uint32_t> solid = solidOfComponent(mesh, inputComponents);
      std::map<uint32_t, std::vector<std::pair<uint32_t, uint32_t>>> bySolid;
      for (size_t i = 0; i < border.size(); ++i) bySolid[solid[borderComponent[i]]].push_back(border[i]);
      for (const auto& [id, edges] : bySolid) {
        try {
          const std::vector<Tri> part = capSection(positions, edges, n);
          cap.insert(cap.end(), part.begin(), part.end());
        } catch (const engine::GeometryError& e) {
          throw CutError(std::string(e.what()) + "; move the plane by more than rho");
        }
      }
    }
  }
  if (!cap.empty()) {
    // A vertex left up to rho off the plane tilts the cap's triangles at it, or dips a surface triangle
    // through the cap; where the surface next to the border is shallow, cap and surface can cross.
    // Release the vertices within rho of both triangles from the band and cut again.
    std::vector<Tri> nearBorder;
    for (const Tri& t : tris)
      if (onBorder(t[0]) || onBorder(t[1]) || onBorder(t[2])) nearBorder.push_back(t);
    const auto crossing = detail::crossingCapTriangles(positions, nearBorder, cap);
    for (const auto& [c, t] : crossing)
      for (const Tri* tri : {&cap[c], &nearBorder[t]})
        for (uint32_t v : *tri)
          if (v < nv && dist[v] != 0.0 && std::abs(dist[v]) <= rho && !released.count(v)) retry.push_back(v);
    if (!crossing.empty()) {
      if (retry.empty()) {
        const Vec3& p = positions[cap[crossing[0].first][0]];
        throw CutError("the cap would cross the surface near (" + std::to_string(p.x) + ", " + std::to_string(p.y) +
                       ", " + std::to_string(p.z) + "); move the plane by more than rho");
      }
      return std::nullopt;
    }
  }
  report.capTriangles = cap.size();
  const double t4 = nowMs();

  // === Pieces: elements are the far triangles (by input index), the local elements and the cap
  // triangles once per side; a union-find joins those that share an edge on the same side.
  const uint32_t nLocal = uint32_t(tris.size()), nCap = uint32_t(cap.size());
  const uint32_t localBase = uint32_t(nt), capBase = localBase + nLocal;  // cap above, then cap below
  std::vector<uint32_t> root(capBase + 2 * nCap);
  std::iota(root.begin(), root.end(), 0u);
  auto find = [&](uint32_t x) {
    while (root[x] != x) x = root[x] = root[root[x]];
    return x;
  };
  auto unite = [&](uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) root[std::max(a, b)] = std::min(a, b);
  };
  auto sideOfFar = [&](uint32_t t) { return label[mesh.triangles[t][0]]; };
  for (uint32_t t = 0; t < nt; ++t) {
    if (isNear[t]) continue;
    for (uint32_t i = 0; i < 3; ++i) {
      const uint32_t o = adjacency.opposite(3 * t + i);
      if (o < engine::kNonManifold && !isNear[engine::triangleOf(o)] && engine::triangleOf(o) > t)
        unite(t, engine::triangleOf(o));
    }
  }
  // Edge uses of the local elements, the cap copies and the far triangles next to them: they join
  // elements, and checking that each such edge has two uses of opposite direction per side shows the
  // pieces are closed and oriented (the far region inherits that from the closed input).
  struct Use {
    uint32_t element;
    int8_t side;
    bool forward;  // runs the edge from its smaller vertex to its larger
  };
  std::vector<std::pair<uint64_t, Use>> uses;  // sorted by edge below: no allocation per edge
  uses.reserve(3 * (nLocal + 2 * nCap) + 64);
  auto addUses = [&](const Tri& t, uint32_t element, int8_t s) {
    for (int i = 0; i < 3; ++i) uses.push_back({edgeKey(t[i], t[(i + 1) % 3]), {element, s, t[i] < t[(i + 1) % 3]}});
  };
  for (uint32_t e = 0; e < nLocal; ++e) addUses(tris[e], localBase + e, side[e]);
  // The cap faces out of each part: the above part's cap faces -n, the below part's +n (capSection gives
  // +n), or the other way round when the whole input is inside out (negative volume).
  const bool insideOut = target.volume() < 0;
  auto capFor = [&](uint32_t c, int8_t s) {
    return (s > 0) != insideOut ? Tri{cap[c][0], cap[c][2], cap[c][1]} : cap[c];
  };
  for (uint32_t c = 0; c < nCap; ++c) {
    addUses(capFor(c, 1), capBase + c, 1);
    addUses(capFor(c, -1), capBase + nCap + c, -1);
  }
  for (uint32_t t = 0; t < nt; ++t) {
    if (!isNear[t]) continue;
    for (uint32_t i = 0; i < 3; ++i) {
      const uint32_t o = adjacency.opposite(3 * t + i);
      if (o >= engine::kNonManifold || isNear[engine::triangleOf(o)]) continue;
      const uint32_t f = engine::triangleOf(o), a = mesh.triangles[t][i], b = mesh.triangles[t][(i + 1) % 3];
      uses.push_back({edgeKey(a, b), {f, sideOfFar(f), b < a}});  // f runs the shared edge b -> a
    }
  }
  // A saddle touched by the plane: the border passes a vertex twice, and that vertex gets one copy
  // per fan in its pieces (below).
  bool saddle = false;
  {
    std::unordered_map<uint32_t, int> outDegree;
    for (const auto& [a, b] : border) saddle |= ++outDegree[a] > 1;
  }
  std::sort(uses.begin(), uses.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (size_t begin = 0; begin < uses.size();) {
    const uint64_t key = uses[begin].first;
    size_t end = begin;
    while (end < uses.size() && uses[end].first == key) ++end;
    for (size_t i = begin; i < end; ++i)
      for (size_t j = i + 1; j < end; ++j)
        if (uses[i].second.side == uses[j].second.side) unite(uses[i].second.element, uses[j].second.element);
    const size_t first = begin;
    begin = end;
    if (!capped) continue;
    for (int8_t s : {int8_t(1), int8_t(-1)}) {
      int count = 0, forward = 0;
      for (size_t i = first; i < end; ++i)
        if (uses[i].second.side == s) ++count, forward += uses[i].second.forward;
      if (count != 0 && (count != 2 || forward != 1)) {
        throw CutError("the cut would leave a piece that is not a closed, oriented solid near (" +
                       std::to_string(positions[key >> 32].x) + ", " + std::to_string(positions[key >> 32].y) + ", " +
                       std::to_string(positions[key >> 32].z) + "); move the plane by more than rho");
      }
    }
  }
  // Gather the pieces: one output mesh per root, vertices renumbered per piece.
  std::vector<uint32_t> pieceOfRoot(root.size(), 0xffffffffu);
  std::vector<PlaneCutPiece> pieces;
  auto pieceFor = [&](uint32_t element, int8_t s) -> uint32_t {
    uint32_t& piece = pieceOfRoot[find(element)];
    if (piece == 0xffffffffu) {
      piece = uint32_t(pieces.size());
      pieces.emplace_back();
      pieces.back().side = s > 0 ? Side::Above : Side::Below;
    }
    return piece;
  };
  std::vector<uint32_t> stamp(positions.size(), 0xffffffffu), localId(positions.size());
  auto add = [&](PlaneCutPiece& piece, uint32_t pieceIndex, Tri t, uint32_t from) {
    for (uint32_t& v : t) {
      if (stamp[v] != pieceIndex) {
        stamp[v] = pieceIndex;
        localId[v] = uint32_t(piece.mesh.positions.size());
        piece.mesh.positions.push_back(positions[v]);
      }
      v = localId[v];
    }
    piece.mesh.triangles.push_back(t);
    piece.parentTriangle.push_back(from);
  };
  // Pieces are filled one after the other, so a vertex stamp per piece is enough: bucket first.
  std::vector<std::vector<std::pair<Tri, uint32_t>>> content;
  auto put = [&](uint32_t element, int8_t s, const Tri& t, uint32_t from) {
    const uint32_t index = pieceFor(element, s);
    if (content.size() <= index) content.resize(index + 1);
    content[index].emplace_back(t, from);
  };
  for (uint32_t t = 0; t < nt; ++t)
    if (!isNear[t]) put(t, sideOfFar(t), mesh.triangles[t], t);
  for (uint32_t e = 0; e < nLocal; ++e) put(localBase + e, side[e], tris[e], parent[e]);
  for (uint32_t c = 0; c < nCap; ++c) {
    put(capBase + c, 1, capFor(c, 1), kCapTriangle);
    put(capBase + nCap + c, -1, capFor(c, -1), kCapTriangle);
  }
  for (uint32_t i = 0; i < pieces.size(); ++i) {
    pieces[i].mesh.triangles.reserve(content[i].size());
    pieces[i].parentTriangle.reserve(content[i].size());
    for (const auto& [t, from] : content[i]) add(pieces[i], i, t, from);
    content[i] = {};
    if (saddle) engine::splitNonManifoldVertices(pieces[i].mesh);  // one copy of a saddle vertex per fan
    pieces[i].volume = engine::signedVolume(pieces[i].mesh);
  }
  if (capped) mergeCavitiesIntoTheirSolids(pieces);
  std::stable_sort(pieces.begin(), pieces.end(), [](const PlaneCutPiece& a, const PlaneCutPiece& b) {
    if (a.side != b.side) return a.side == Side::Above;
    return a.mesh.nTriangles() > b.mesh.nTriangles();
  });
  for (PlaneCutPiece& p : pieces) {
    const bool above = p.side == Side::Above;
    ++(above ? report.piecesAbove : report.piecesBelow);
    (above ? report.volumeAbove : report.volumeBelow) += p.volume;
    result.pieces.push_back(std::move(p));
  }
  const double t5 = nowMs();

  // === Measures of what the cut created. A new vertex within rho of an input vertex can only be near
  // an input vertex that is itself within rho of the plane: look among those, on a grid of cell rho.
  {
    std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
    auto cell = [&](const Vec3& p) {
      return glm::i64vec3(std::floor(p.x / rho), std::floor(p.y / rho), std::floor(p.z / rho));
    };
    auto pack = [](const glm::i64vec3& c) {
      return uint64_t(c.x & 0x1fffff) | uint64_t(c.y & 0x1fffff) << 21 | uint64_t(c.z & 0x1fffff) << 42;
    };
    for (uint32_t v = 0; v < nv; ++v)
      if (std::abs(dist[v]) <= rho) grid[pack(cell(positions[v]))].push_back(v);
    for (uint32_t v = nv; v < positions.size(); ++v) {
      const glm::i64vec3 c = cell(positions[v]);
      bool near = false;
      for (int dx = -1; dx <= 1 && !near; ++dx)
        for (int dy = -1; dy <= 1 && !near; ++dy)
          for (int dz = -1; dz <= 1 && !near; ++dz) {
            auto it = grid.find(pack(c + glm::i64vec3(dx, dy, dz)));
            if (it == grid.end()) continue;
            for (uint32_t u : it->second) near |= glm::length(positions[u] - positions[v]) < rho;
          }
      report.newVerticesNearInput += near;
    }
  }
  report.newTriangles = size_t(std::count(isNew.begin(), isNew.end(), char(1)));
  double shortest = 1e300, smallest = M_PI;
  auto measure = [&](const Tri& t, bool capTriangle) {
    const Vec3 &a = positions[t[0]], &b = positions[t[1]], &c = positions[t[2]];
    smallest = std::min(smallest, triangleMinAngle(a, b, c));
    for (int i = 0; i < 3; ++i) {
      const uint32_t u = t[i], w = t[(i + 1) % 3];
      if (capTriangle || u >= nv || w >= nv) shortest = std::min(shortest, glm::length(positions[u] - positions[w]));
    }
  };
  for (size_t t = 0; t < tris.size(); ++t)
    if (isNew[t]) measure(tris[t], false);
  for (const Tri& c : cap) {
    measure(c, true);
    report.capArea += 0.5 * glm::length(glm::cross(positions[c[1]] - positions[c[0]], positions[c[2]] - positions[c[0]]));
  }
  report.shortestNewEdge = shortest < 1e300 ? shortest : 0.0;
  report.smallestNewAngleDeg = smallest * 180.0 / M_PI;
  report.inputVolume = target.volume();
  report.inputArea = target.area();
  report.attempts = attemptNumber;
  report.timingsMs = {{"find", t1 - tAttempt}, {"split", t2 - t1}, {"separate", (t3 - t2) + (t5 - t4)},
                      {"cap", t4 - t3}, {"retries", tAttempt - t0}, {"cut", t5 - t0}};
  return result;
}

}  // namespace

CutTarget::CutTarget(const TriMesh& mesh)
    : mesh_(&mesh),
      adjacency_(mesh),
      components_(engine::connectedComponents(mesh, adjacency_)),
      volume_(engine::signedVolume(mesh)),
      area_(engine::surfaceArea(mesh)),
      referenced_(mesh.nVertices(), 0) {
  for (const Tri& t : mesh.triangles)
    for (uint32_t v : t) referenced_[v] = 1;
}

PlaneCutResult cutByPlane(const TriMesh& mesh, const Plane& plane, const PlaneCutParams& params) {
  const double t0 = nowMs();
  const CutTarget target(mesh);
  const double prepare = nowMs() - t0;
  PlaneCutResult result = cutByPlane(target, plane, params);
  result.report.timingsMs["prepare"] = prepare;  // part of this call's "cut"
  result.report.timingsMs["cut"] += prepare;
  return result;
}

PlaneCutResult cutByPlane(const CutTarget& target, const Plane& plane, const PlaneCutParams& params) {
  const double t0 = nowMs();
  const TriMesh& mesh = target.mesh();
  const engine::MeshAdjacency& adjacency = target.adjacency();
  if (!(params.rho > 0.0) || !std::isfinite(params.rho)) throw CutError("rho must be a positive number of mm");
  const double normalLength = glm::length(plane.normal);
  if (!(normalLength > 0.0) || !std::isfinite(normalLength) || !std::isfinite(glm::dot(plane.point, plane.point)))
    throw CutError("the plane needs a finite point and a non-zero normal");
  if (mesh.empty()) throw CutError("the mesh is empty");
  const Vec3 n = plane.normal / normalLength;
  const double offset = glm::dot(n, plane.point), rho = params.rho;
  if (adjacency.nNonManifoldEdges() > 0)
    throw CutError("the mesh has " + std::to_string(adjacency.nNonManifoldEdges()) +
                   " non-manifold edges; repair it first (skullcut repair)");
  if (!adjacency.isConsistentlyOriented())
    throw CutError("the mesh is not consistently oriented; repair it first (skullcut repair)");
  const bool capped = adjacency.isClosed() && !params.open;

  // Distances and the near triangles (a corner within rho, or corners on both sides), once for every
  // attempt; far triangles stay in the input's arrays.
  std::vector<double> dist(mesh.nVertices());
  for (size_t v = 0; v < dist.size(); ++v) dist[v] = glm::dot(n, mesh.positions[v]) - offset;
  std::vector<uint8_t> isNear(mesh.nTriangles(), 0);
  std::vector<uint32_t> nearTriangles;
  for (uint32_t t = 0; t < mesh.nTriangles(); ++t) {
    const Tri& tri = mesh.triangles[t];
    const double a = dist[tri[0]], b = dist[tri[1]], c = dist[tri[2]];
    if ((a > rho && b > rho && c > rho) || (a < -rho && b < -rho && c < -rho)) continue;
    isNear[t] = 1;
    nearTriangles.push_back(t);
  }
  size_t attempts = 0;
  std::vector<Vec3> positions = mesh.positions;  // copied once; each attempt appends its new vertices
  auto run = [&](const std::unordered_set<uint32_t>& released, bool releaseAll, std::vector<uint32_t>& retry) {
    return attempt(target, n, rho, capped, dist, isNear, nearTriangles, positions, released, releaseAll, retry, t0,
                   ++attempts);
  };

  // A few attempts at most: each releases the vertices whose tilt made the cap cross the surface.
  // Should the section still fold within rho (its border crossing itself once projected, or the cap
  // still crossing the surface), the last attempt releases every vertex off the plane: the border then
  // runs through points on the plane only and cannot fold, at the price of new vertices near input
  // ones, which the report counts.
  std::unordered_set<uint32_t> released;
  try {
    for (int round = 0; round < 4; ++round) {
      std::vector<uint32_t> retry;
      if (std::optional<PlaneCutResult> r = run(released, false, retry))
        return std::move(*r);
      released.insert(retry.begin(), retry.end());
    }
  } catch (const CutError&) {
    // fall through to the last attempt; a plane that misses fails the same way there
  }
  std::vector<uint32_t> retry;
  try {
    if (std::optional<PlaneCutResult> r = run(released, true, retry))
      return std::move(*r);
  } catch (const CutError& e) {
    // With every vertex off the plane released, the border is the exact section: if it still crosses
    // itself, the surface does.
    if (std::string(e.what()).find("crosses itself") != std::string::npos)
      throw CutError("the section crosses itself: the surface intersects itself at the plane; repair the mesh "
                     "first (skullcut repair) or move the plane");
    throw;
  }
  throw CutError("the cap keeps crossing the surface next to it (the plane grazes it); move the plane by more than rho");
}

TriMesh mergePieces(const PlaneCutResult& result, Side side) {
  TriMesh merged;
  for (const PlaneCutPiece& p : result.pieces) {
    if (p.side != side) continue;
    const uint32_t base = uint32_t(merged.positions.size());
    merged.positions.insert(merged.positions.end(), p.mesh.positions.begin(), p.mesh.positions.end());
    for (const Tri& t : p.mesh.triangles) merged.triangles.push_back({base + t[0], base + t[1], base + t[2]});
  }
  return merged;
}

}  // namespace cut
