// Insertion (paper, section 3.3.5): every affected triangle re-triangulated with its edge points and
// samples, by constrained Delaunay with the contour segments as constraints, so each segment is an edge.
#include "../common/cdt2.h"
#include "contour_state.h"
#include "engine/error.h"

namespace cut::contour {

std::vector<Tri> triangulateWithContour(const std::vector<Vec3>& positions, const TriangleInsertion& in) {
  const Vec3 &a = positions[in.corners[0]], &b = positions[in.corners[1]], &c = positions[in.corners[2]];
  const Vec3 n = glm::normalize(glm::cross(b - a, c - a));
  const Vec3 u = glm::normalize(b - a), v = glm::cross(n, u);  // u x v = n: ccw stays ccw
  common::Cdt2 cdt;
  auto point = [&](uint32_t id) {
    const Vec3 d = positions[id] - a;
    if (!cdt.insert(id, glm::dot(d, u), glm::dot(d, v))) throw engine::GeometryError("two contour points coincide");
    return id;
  };
  auto constrain = [&](uint32_t p, uint32_t q) {
    if (!cdt.insertConstraint(p, q)) throw engine::GeometryError("contour segments cross each other");
  };
  auto border = [&](uint32_t p, uint32_t q) {  // a piece of the triangle's border: q goes in before p
    point(q);
    point(p);
    constrain(p, q);
  };
  for (int i = 0; i < 3; ++i) {
    uint32_t from = in.corners[i];
    for (uint32_t p : in.onEdge[i]) {
      border(from, p);
      from = p;
    }
    border(from, in.corners[(i + 1) % 3]);
  }
  for (uint32_t p : in.inside) point(p);
  for (const auto& [p, q] : in.constraints) {
    if (p == q) continue;
    point(p);
    point(q);
    if (cdt.isConstrainedEdge(p, q)) continue;  // along the border, or twice
    constrain(p, q);
  }
  // Inside: the faces not reached from the outside without crossing a constraint.
  std::vector<Tri> out;
  for (const auto& [t, nesting] : cdt.trianglesWithNesting())
    if (nesting != 0) out.push_back(t);
  return out;
}

uint64_t State::directedKey(uint32_t a, uint32_t b) { return uint64_t(a) << 32 | b; }

// The half-edge a -> b or b -> a, looked up among the new triangles and then in hint.
uint32_t State::findHalfEdge(uint32_t a, uint32_t b, uint32_t hint) const {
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
std::optional<std::vector<Tri>> State::triangulateSimply(const TriangleInsertion& in) const {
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
void State::flipShortEdges(std::vector<Tri>& tris, const TriangleInsertion& in, const Vec3& n) const {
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

void State::insert() {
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
        if (h == kNone) throw CutError("internal: an edge point is not on an edge of its triangles near " + at(node.p));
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
    TriangleInsertion in;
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
      replaced.emplace_back(t, triangulateWithContour(work.pos, in));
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

}  // namespace cut::contour
