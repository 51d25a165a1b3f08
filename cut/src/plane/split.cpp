// Section 3.2, second step: "subdivide the triangles that have at least one point above the plane and one
// point below the plane". Each such edge is split once where it meets the plane, for both its triangles,
// so that the parts meet without a crack; the point set of each straddling triangle is triangulated with
// the Delaunay choice of diagonal. An element within rho of the plane takes the side where more of its
// area is (the paper's rule for separating).

#include <algorithm>
#include <glm/geometric.hpp>
#include <initializer_list>

#include "engine/mesh_measures.h"
#include "flat_map.h"
#include "plane/attempt.h"

namespace cut::plane {

namespace {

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

// Whether p-b is the Delaunay diagonal of the convex quad p a b q (counter-clockwise, in one plane), so
// that its triangles are p a b and p b q; ties give true. It is when the angles at a and q across it
// add up to at most 180 degrees: sin(angle a + angle q) >= 0, from unnormalised sines (along the quad's
// normal) and cosines, without roots (exact enough, and cheaper than comparing smallest angles).
bool diagonalFromFirstIsDelaunay(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& q) {
  const Vec3 normal = glm::cross(a - p, b - p) + glm::cross(b - p, q - p);
  const Vec3 ab = b - a, ap = p - a, qp = p - q, qb = b - q;
  const double sineA = glm::dot(glm::cross(ab, ap), normal), cosineA = glm::dot(ab, ap);
  const double sineQ = glm::dot(glm::cross(qp, qb), normal), cosineQ = glm::dot(qp, qb);
  return sineA * cosineQ + cosineA * sineQ >= 0.0;
}

// Emits the polygon of corners (split points collapsed on a corner repeat it) as elements on side sd:
// none where fewer than three corners are left, the input triangle itself where it is all that is.
void emitPart(SectionCut& out, uint32_t nv, std::initializer_list<uint32_t> corners, int8_t sd, uint32_t from) {
  uint32_t c[4];
  int m = 0;
  for (uint32_t x : corners)
    if (m == 0 || c[m - 1] != x) c[m++] = x;
  if (m > 1 && c[m - 1] == c[0]) --m;
  if (m == 3) emitElement(out, {c[0], c[1], c[2]}, sd, from, c[0] >= nv || c[1] >= nv || c[2] >= nv);
  if (m != 4) return;
  // p v1 v2 q with p or q collapsed on the lone corner v0: the other split point lies on the side
  // between its neighbours, and the diagonal starts at it.
  const int k = c[0] < nv ? 3 : 0;
  emitElement(out, {c[k], c[(k + 1) % 4], c[(k + 2) % 4]}, sd, from, true);
  emitElement(out, {c[k], c[(k + 2) % 4], c[(k + 3) % 4]}, sd, from, true);
}

// The straddling triangle tri (section triangle t), split into two or three elements.
template <class SplitPoint>
void splitTriangle(SectionCut& out, const std::vector<Vec3>& positions, uint32_t nv, const Tri& tri, uint32_t t,
                   const int8_t l[3], const SplitPoint& splitPoint) {
  // Rotate so that corner 0 is the one on the plane (one zero) or the lone side (no zero).
  int r = 0;
  const int zeros = (l[0] == 0) + (l[1] == 0) + (l[2] == 0);
  for (int i = 0; i < 3; ++i)
    if (zeros == 1 ? l[i] == 0 : (l[i] != l[(i + 1) % 3] && l[i] != l[(i + 2) % 3])) r = i;
  const uint32_t v0 = tri[r], v1 = tri[(r + 1) % 3], v2 = tri[(r + 2) % 3];
  const int8_t l1 = l[(r + 1) % 3], l2 = l[(r + 2) % 3], l0 = l[r];
  if (zeros == 1) {
    const uint32_t p = splitPoint(v1, v2);
    if (p < nv) {
      emitPart(out, nv, {v0, v1, p}, l1, t), emitPart(out, nv, {v0, p, v2}, l2, t);
      return;
    }
    emitElement(out, {v0, v1, p}, l1, t, true);
    emitElement(out, {v0, p, v2}, l2, t, true);
    return;
  }
  const uint32_t p = splitPoint(v0, v1), q = splitPoint(v0, v2);
  if (p < nv || q < nv) {
    emitPart(out, nv, {v0, p, q}, l0, t), emitPart(out, nv, {p, v1, v2, q}, l1, t);
    return;
  }
  emitElement(out, {v0, p, q}, l0, t, true);
  // The quad p v1 v2 q: its Delaunay diagonal (the one with the larger smallest angle).
  if (diagonalFromFirstIsDelaunay(positions[p], positions[v1], positions[v2], positions[q])) {
    emitElement(out, {p, v1, v2}, l1, t, true);
    emitElement(out, {p, v2, q}, l1, t, true);
  } else {
    emitElement(out, {p, v1, q}, l1, t, true);
    emitElement(out, {q, v1, v2}, l1, t, true);
  }
}

}  // namespace

SplitSection splitSection(Section& s, const TriMesh& mesh, double rho, const Releases& releases, Labels& labels,
                          SectionCut& out) {
  const uint32_t nv = s.nInput;
  std::vector<Vec3>& positions = s.positions;
  const std::vector<double>& dist = s.dist;
  SplitSection split;
  positions.resize(nv);                             // an earlier attempt may have appended to them
  detail::FlatMap<uint64_t, uint32_t> splitVertex;  // at most two split edges per section triangle
  splitVertex.reset(2 * s.triangles.size());
  labels.collapsed.assign(nv, 0);
  auto splitPoint = [&](uint32_t a, uint32_t b) {
    const auto [vertex, inserted] = splitVertex.emplace(edgeKey(a, b), uint32_t(positions.size()));
    if (inserted) {
      // The same point from both triangles: interpolate from the vertex of smaller input index.
      const bool aFirst = s.globalOf[a] < s.globalOf[b];
      const uint32_t lo = aFirst ? a : b, hi = aFirst ? b : a;
      const double t = std::clamp(dist[lo] / (dist[lo] - dist[hi]), 0.0, 1.0);
      const Vec3 point = positions[lo] + t * (positions[hi] - positions[lo]);
      if (const uint32_t end = collapseEnd(s, rho, releases, a, b, point); end != kNoVertex) {
        labels.collapsed[end] = 1, ++split.collapsedEdges;
        return *vertex = end;
      }
      split.newFrom.emplace_back(a, b);
      positions.push_back(point);
    }
    return *vertex;
  };
  const size_t expected = 2 * s.triangles.size();  // a straddling triangle gives two or three
  out.tris.reserve(expected), out.side.reserve(expected), out.parent.reserve(expected), out.isNew.reserve(expected);
  const std::vector<int8_t>& label = labels.side;
  for (size_t k = 0; k < s.triangles.size(); ++k) {
    const Tri& tri = s.local[k];
    const uint32_t t = s.triangles[k];
    const int8_t l[3] = {label[tri[0]], label[tri[1]], label[tri[2]]};
    const bool hasAbove = l[0] > 0 || l[1] > 0 || l[2] > 0, hasBelow = l[0] < 0 || l[1] < 0 || l[2] < 0;
    if (hasAbove && hasBelow) {
      ++split.straddling;
      splitTriangle(out, positions, nv, tri, t, l, splitPoint);
      continue;
    }
    int8_t sd = hasAbove ? 1 : -1;
    if (!hasAbove && !hasBelow) {  // within rho of the plane: the side with more of its area
      int8_t& byArea = s.sideByArea[k];
      if (byArea == 0) {
        const Vec3 p[3] = {positions[tri[0]], positions[tri[1]], positions[tri[2]]};
        const double d[3] = {dist[tri[0]], dist[tri[1]], dist[tri[2]]};
        byArea = areaAbove(p, d) >= 0.5 * engine::triangleArea(mesh, t) ? 1 : -1;
      }
      sd = byArea;
      split.flatElements.emplace_back(uint32_t(out.tris.size()), uint32_t(k));
    }
    emitElement(out, tri, sd, t, false);
  }
  split.nSplit = uint32_t(positions.size());
  return split;
}

}  // namespace cut::plane
