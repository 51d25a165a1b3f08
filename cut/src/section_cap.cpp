// The cap of a planar section: our Delaunay where it has every border edge, else common/cdt2.h's.
#include "cut/section_cap.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <string>

#include "common/cdt2.h"
#include "common/flood_nesting.h"
#include "engine/error.h"
#include "flat_map.h"

namespace cut {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using common::floodNesting;

struct PointKey {
  uint64_t x = 0, y = 0;  // the projected point's coordinates, bit for bit
  bool operator==(const PointKey&) const = default;
};
PointKey keyOf(const Kernel::Point_2& p) { return {std::bit_cast<uint64_t>(p.x()), std::bit_cast<uint64_t>(p.y())}; }
uint64_t hashOf(const PointKey& k) { return (k.x * 0x9e3779b97f4a7c15ull ^ k.y) * 0xbf58476d1ce4e5b9ull; }
using detail::FlatMap;

const char* const kCrossing = "the section's border crosses itself once projected on the plane";
const char* const kSamePoint = "two border vertices of the section project to the same point";

// The cap by CGAL's constrained Delaunay triangulation, where ours lacks a border edge. Triangles over indices
// into points, counter-clockwise; throws as capSection does.
std::vector<std::array<uint32_t, 3>> constrainedCap(const std::vector<Kernel::Point_2>& points,
                                                    const std::vector<std::pair<uint32_t, uint32_t>>& edges) {
  common::Cdt2 cdt;
  std::vector<std::array<double, 2>> xy;
  xy.reserve(points.size());
  for (const Kernel::Point_2& p : points) xy.push_back({p.x(), p.y()});
  if (!cdt.insertAll(xy)) throw engine::GeometryError(kSamePoint);
  for (const auto& [a, b] : edges)
    if (!cdt.insertConstraint(a, b)) throw engine::GeometryError(kCrossing);
  std::vector<std::array<uint32_t, 3>> cap;
  for (const auto& [t, nesting] : cdt.trianglesWithNesting())
    if (nesting % 2 == 1) cap.push_back(t);
  return cap;
}

// Orientation and in-circle tests in doubles with Shewchuk's error bounds (Adaptive Precision
// Floating-Point Arithmetic, 1997: ccwerrboundA, iccerrboundA; round to nearest, no underflow), CGAL's
// exact ones where the sign is not certain that way.
constexpr double kEpsilon = 0x1p-53;
CGAL::Orientation orientation(const Kernel::Point_2& a, const Kernel::Point_2& b, const Kernel::Point_2& c) {
  const double left = (a.x() - c.x()) * (b.y() - c.y()), right = (a.y() - c.y()) * (b.x() - c.x());
  const double sum = std::abs(left) + std::abs(right), det = left - right;
  const double bound = (3.0 + 16.0 * kEpsilon) * kEpsilon * sum;
  if (sum > 1e-280) {
    if (det > bound) return CGAL::LEFT_TURN;
    if (-det > bound) return CGAL::RIGHT_TURN;
  }
  return CGAL::orientation(a, b, c);
}
// Whether d is inside the circle through a, b, c (counter-clockwise), outside, or on it.
CGAL::Oriented_side inCircle(const Kernel::Point_2& a, const Kernel::Point_2& b, const Kernel::Point_2& c,
                             const Kernel::Point_2& d) {
  const double adx = a.x() - d.x(), bdx = b.x() - d.x(), cdx = c.x() - d.x();
  const double ady = a.y() - d.y(), bdy = b.y() - d.y(), cdy = c.y() - d.y();
  const double bc = bdx * cdy, cb = cdx * bdy, ca = cdx * ady, ac = adx * cdy, ab = adx * bdy, ba = bdx * ady;
  const double aLift = adx * adx + ady * ady, bLift = bdx * bdx + bdy * bdy, cLift = cdx * cdx + cdy * cdy;
  const double det = aLift * (bc - cb) + bLift * (ca - ac) + cLift * (ab - ba);
  const double permanent = (std::abs(bc) + std::abs(cb)) * aLift + (std::abs(ca) + std::abs(ac)) * bLift +
                           (std::abs(ab) + std::abs(ba)) * cLift;
  const double bound = (10.0 + 96.0 * kEpsilon) * kEpsilon * permanent;
  if (permanent > 1e-280) {
    if (det > bound) return CGAL::ON_POSITIVE_SIDE;
    if (-det > bound) return CGAL::ON_NEGATIVE_SIDE;
  }
  return CGAL::side_of_oriented_circle(a, b, c, d);
}

// The distance along a Hilbert curve over a 1024 by 1024 grid of cell (x, y).
uint32_t hilbertIndex(uint32_t x, uint32_t y) {
  uint32_t d = 0;
  for (uint32_t s = 1u << 9; s > 0; s >>= 1) {
    const uint32_t rx = (x & s) ? 1 : 0, ry = (y & s) ? 1 : 0;
    d += s * s * ((3 * rx) ^ ry);
    if (ry == 0) {  // rotate the quadrant
      if (rx == 1) x = s - 1 - (x & (s - 1)), y = s - 1 - (y & (s - 1));
      std::swap(x, y);
    }
    x &= s - 1, y &= s - 1;
  }
  return d;
}

constexpr uint32_t kNone = 0xffffffffu;

// A Delaunay triangulation in flat arrays, inside a triangle far around its points (vertices 0, 1, 2)
// so that every point falls inside some triangle. Halfedge e of triangle e / 3 runs from corner e to
// the next corner of that triangle; opposite[e] is the same edge in the neighbouring triangle, kNone
// on the far triangle's sides. Points go in by a walk and Lawson flips, and out by triangulating their
// star again with Delaunay ears. Exact predicates throughout.
class Delaunay {
 public:
  std::vector<Kernel::Point_2> p;           // per vertex
  std::vector<uint32_t> corners, opposite;  // per halfedge; kNone corners: a triangle no longer used
  std::vector<uint32_t> vertexEdge;         // per vertex, a halfedge from it; kNone once removed

  // Empties it and places the far triangle around the box [lo, hi] (10^4 times its extent, so that
  // no hull edge of the points goes missing in practice).
  void start(double lox, double loy, double hix, double hiy) {
    p.clear(), corners.clear(), opposite.clear(), vertexEdge.clear(), freeTriangles.clear();
    const double cx = 0.5 * (lox + hix), cy = 0.5 * (loy + hiy), far = 1e4 * std::max(hix - lox, hiy - loy);
    p = {{cx - far, cy - far}, {cx + far, cy - far}, {cx, cy + far}};
    vertexEdge.assign(3, kNone);
    set(newTriangle(), 0, 1, 2);
    last = 0;
  }
  // The new vertex, or kNone (nothing changed) where the point is a vertex already or not strictly
  // inside the far triangle.
  uint32_t insert(const Kernel::Point_2& q) {
    for (uint32_t j = 0; j < 3; ++j)
      if (orientation(p[j], p[(j + 1) % 3], q) != CGAL::LEFT_TURN) return kNone;
    p.push_back(q);
    vertexEdge.push_back(kNone);
    const uint32_t k = uint32_t(p.size() - 1);
    if (!place(k)) {
      p.pop_back(), vertexEdge.pop_back();
      return kNone;
    }
    return k;
  }
  // Takes vertex v out. False where its star has no Delaunay ear left (points along a line): the
  // triangulation is then unusable and must be built again.
  bool remove(uint32_t v) {
    ring.clear(), outer.clear();
    const uint32_t first = vertexEdge[v];
    uint32_t h = first;
    do {  // counter-clockwise around v: triangles (v, x_i, x_i+1)
      const uint32_t t = h / 3, across = 3 * t + (h + 1) % 3;
      ring.push_back(corners[across]);
      outer.push_back(opposite[across]);
      h = opposite[3 * t + (h + 2) % 3];
      corners[3 * t] = corners[3 * t + 1] = corners[3 * t + 2] = kNone;
      freeTriangles.push_back(t);
      if (h == kNone) return false;
    } while (h != first);
    vertexEdge[v] = kNone;
    // Clip ears: three consecutive ring vertices turning left whose circle holds no other one.
    while (ring.size() > 3) {
      const size_t m = ring.size();
      size_t j = 0;
      for (; j < m; ++j) {
        const uint32_t a = ring[j], b = ring[(j + 1) % m], c = ring[(j + 2) % m];
        if (orientation(p[a], p[b], p[c]) != CGAL::LEFT_TURN) continue;
        bool empty = true;
        for (size_t i = 3; i < m && empty; ++i)
          empty = inCircle(p[a], p[b], p[c], p[ring[(j + i) % m]]) != CGAL::ON_POSITIVE_SIDE;
        if (empty) break;
      }
      if (j == m) return false;
      const uint32_t t = newTriangle(), b = (j + 1) % m;
      set(t, ring[j], ring[b], ring[(j + 2) % m]);
      link(3 * t, outer[j]), link(3 * t + 1, outer[b]);
      outer[j] = 3 * t + 2;  // the new ring edge a -> c has this triangle across it
      ring.erase(ring.begin() + b), outer.erase(outer.begin() + b);
    }
    const uint32_t t = newTriangle();
    set(t, ring[0], ring[1], ring[2]);
    link(3 * t, outer[0]), link(3 * t + 1, outer[1]), link(3 * t + 2, outer[2]);
    last = t;
    return true;
  }
  // Puts vertex k (in p already) in; false, changing nothing, where it is a vertex already.
  bool place(uint32_t k) {
    uint32_t t = last;
    // Walk towards the point: cross any edge it is strictly right of (a Delaunay triangulation lets
    // this straight walk end), not back across the one just crossed.
    for (uint32_t from = kNone, moved = 1; moved;) {
      moved = 0;
      for (uint32_t j = 0; j < 3 && !moved; ++j) {
        const uint32_t e = 3 * t + j;
        if (e == from || orientation(p[corners[e]], p[corners[3 * t + (j + 1) % 3]], p[k]) != CGAL::RIGHT_TURN)
          continue;
        from = opposite[e], t = from / 3, moved = 1;
      }
    }
    // Inside triangle t, or on one of its edges (on two: a vertex already).
    uint32_t onEdge = kNone;
    for (uint32_t j = 0; j < 3; ++j) {
      if (orientation(p[corners[3 * t + j]], p[corners[3 * t + (j + 1) % 3]], p[k]) == CGAL::LEFT_TURN) continue;
      if (onEdge != kNone) return false;
      onEdge = 3 * t + j;
    }
    if (onEdge == kNone) {
      // (a, b, c) becomes (a, b, k), (b, c, k), (c, a, k); each keeps its outer edge at halfedge 0.
      const uint32_t a = corners[3 * t], b = corners[3 * t + 1], c = corners[3 * t + 2];
      const uint32_t outerBc = opposite[3 * t + 1], outerCa = opposite[3 * t + 2];
      const uint32_t t1 = newTriangle(), t2 = newTriangle();
      set(t, a, b, k), set(t1, b, c, k), set(t2, c, a, k);
      link(3 * t1, outerBc), link(3 * t2, outerCa);
      link(3 * t + 1, 3 * t1 + 2), link(3 * t1 + 1, 3 * t2 + 2), link(3 * t2 + 1, 3 * t + 2);
      legalize(3 * t), legalize(3 * t1), legalize(3 * t2);
    } else {
      // On the edge a -> b of t = (a, b, c), whose other side is u = (b, a, d): the two become
      // (b, c, k), (c, a, k), (a, d, k), (d, b, k). The far triangle's sides hold no point.
      const uint32_t e = onEdge, o = opposite[e], u = o / 3;
      const uint32_t a = corners[e], b = corners[3 * t + (e + 1) % 3], c = corners[3 * t + (e + 2) % 3];
      const uint32_t d = corners[3 * u + (o + 2) % 3];
      const uint32_t outerBc = opposite[3 * t + (e + 1) % 3], outerCa = opposite[3 * t + (e + 2) % 3];
      const uint32_t outerAd = opposite[3 * u + (o + 1) % 3], outerDb = opposite[3 * u + (o + 2) % 3];
      const uint32_t t1 = newTriangle(), u1 = newTriangle();
      set(t, b, c, k), set(t1, c, a, k), set(u, a, d, k), set(u1, d, b, k);
      link(3 * t, outerBc), link(3 * t1, outerCa), link(3 * u, outerAd), link(3 * u1, outerDb);
      link(3 * t + 1, 3 * t1 + 2), link(3 * t1 + 1, 3 * u + 2), link(3 * u + 1, 3 * u1 + 2),
          link(3 * u1 + 1, 3 * t + 2);
      legalize(3 * t), legalize(3 * t1), legalize(3 * u), legalize(3 * u1);
    }
    last = t;
    return true;
  }

 private:
  uint32_t last = 0;  // a triangle in use, where the next walk starts
  std::vector<uint32_t> stack, freeTriangles, ring, outer;

  uint32_t newTriangle() {
    if (!freeTriangles.empty()) {
      const uint32_t t = freeTriangles.back();
      freeTriangles.pop_back();
      return t;
    }
    corners.insert(corners.end(), 3, kNone);
    opposite.insert(opposite.end(), 3, kNone);
    return uint32_t(corners.size() / 3 - 1);
  }
  void set(uint32_t t, uint32_t a, uint32_t b, uint32_t c) {
    corners[3 * t] = a, corners[3 * t + 1] = b, corners[3 * t + 2] = c;
    vertexEdge[a] = 3 * t, vertexEdge[b] = 3 * t + 1, vertexEdge[c] = 3 * t + 2;
  }
  void link(uint32_t a, uint32_t b) {
    opposite[a] = b;
    if (b != kNone) opposite[b] = a;
  }
  // Restores the empty circle across halfedge a, whose triangle's third corner is the new point, and
  // across the edges that flips bring opposite it.
  void legalize(uint32_t a) {
    stack.assign(1, a);
    while (!stack.empty()) {
      a = stack.back();
      stack.pop_back();
      const uint32_t b = opposite[a];
      if (b == kNone) continue;
      const uint32_t a0 = a - a % 3, b0 = b - b % 3;
      const uint32_t al = a0 + (a + 1) % 3, ar = a0 + (a + 2) % 3, br = b0 + (b + 1) % 3, bl = b0 + (b + 2) % 3;
      const uint32_t pr = corners[a], pl = corners[al], p0 = corners[ar], p1 = corners[bl];
      if (inCircle(p[p0], p[pr], p[pl], p[p1]) != CGAL::ON_POSITIVE_SIDE) continue;
      // Flip: (pr, pl, p0) and (pl, pr, p1) become (p1, pl, p0) and (p0, pr, p1).
      corners[a] = p1, corners[b] = p0;
      vertexEdge[p1] = a, vertexEdge[p0] = b, vertexEdge[pr] = br, vertexEdge[pl] = al;
      const uint32_t outerBl = opposite[bl], outerAr = opposite[ar];
      link(a, outerBl), link(b, outerAr), link(ar, bl);
      stack.push_back(a), stack.push_back(br);
    }
  }
};

// Builds dt from nothing over points (vertex 3 + i is points[i]), in a biased randomised order:
// shuffled with a fixed seed (the same cut gives the same cap), then the last three quarters of each
// prefix along a Hilbert curve, the first quarter again the same way (as CGAL's spatial sort), so that
// each walk is short. False where two points are the same.
bool buildDelaunay(Delaunay& dt, const std::vector<Kernel::Point_2>& points) {
  const uint32_t n = uint32_t(points.size());
  if (n < 3) return false;
  double lo[2] = {points[0].x(), points[0].y()}, hi[2] = {lo[0], lo[1]};
  for (const Kernel::Point_2& q : points)
    for (int k = 0; k < 2; ++k) lo[k] = std::min(lo[k], q[k]), hi[k] = std::max(hi[k], q[k]);
  const double extent = std::max(hi[0] - lo[0], hi[1] - lo[1]);
  if (!(extent > 0.0) || !std::isfinite(extent)) return false;
  dt.start(lo[0], lo[1], hi[0], hi[1]);
  dt.p.insert(dt.p.end(), points.begin(), points.end());
  dt.vertexEdge.resize(dt.p.size(), kNone);
  std::vector<uint32_t> order(n), curve(n);
  const double scale = 1023.0 / extent;
  for (uint32_t i = 0; i < n; ++i) {
    order[i] = i;
    curve[i] = hilbertIndex(uint32_t((points[i].x() - lo[0]) * scale), uint32_t((points[i].y() - lo[1]) * scale));
  }
  uint64_t random = 0x9e3779b97f4a7c15ull;
  for (uint32_t i = n; i > 1; --i) {
    random = random * 6364136223846793005ull + 1442695040888963407ull;
    std::swap(order[i - 1], order[uint32_t(((random >> 32) * i) >> 32)]);
  }
  for (uint32_t end = n; end > 0;) {
    const uint32_t begin = end > 64 ? end / 4 : 0;
    std::sort(order.begin() + begin, order.begin() + end, [&](uint32_t a, uint32_t b) { return curve[a] < curve[b]; });
    end = begin;
  }
  dt.corners.reserve(6 * size_t(n) + 6), dt.opposite.reserve(6 * size_t(n) + 6);
  for (uint32_t i : order)
    if (!dt.place(3 + i)) return false;
  return true;
}

// The triangles of dt between its points (none at the far triangle's corners), renumbered from 0:
// corners as vertex ids less 3; opposite kNone across an edge to a triangle left out.
void pointTriangles(const Delaunay& dt, std::vector<uint32_t>& corners, std::vector<uint32_t>& opposite) {
  const uint32_t all = uint32_t(dt.corners.size() / 3);
  std::vector<uint32_t> renumbered(all, kNone);
  uint32_t kept = 0;
  for (uint32_t f = 0; f < all; ++f) {
    const uint32_t a = dt.corners[3 * f], b = dt.corners[3 * f + 1], c = dt.corners[3 * f + 2];
    if (a != kNone && a >= 3 && b >= 3 && c >= 3) renumbered[f] = kept++;
  }
  corners.assign(3 * size_t(kept), kNone), opposite.assign(3 * size_t(kept), kNone);
  for (uint32_t f = 0; f < all; ++f) {
    if (renumbered[f] == kNone) continue;
    for (uint32_t j = 0; j < 3; ++j) {
      const uint32_t o = dt.opposite[3 * f + j], g = o == kNone ? kNone : renumbered[o / 3];
      corners[3 * renumbered[f] + j] = dt.corners[3 * f + j] - 3;
      if (g != kNone) opposite[3 * renumbered[f] + j] = 3 * g + o % 3;
    }
  }
}

}  // namespace

// An orthonormal basis (u, v) of the plane with the given unit normal, u x v = normal.
void planeBasis(const engine::Vec3& normal, engine::Vec3& u, engine::Vec3& v) {
  const engine::Vec3 helper = std::abs(normal.x) < 0.9 ? engine::Vec3(1, 0, 0) : engine::Vec3(0, 1, 0);
  u = glm::normalize(glm::cross(helper, normal));
  v = glm::cross(normal, u);
}

namespace detail {

bool delaunayTriangles(const std::vector<std::array<double, 2>>& xy, std::vector<uint32_t>& corners,
                       std::vector<uint32_t>& opposite) {
  corners.clear(), opposite.clear();
  std::vector<Kernel::Point_2> points;
  points.reserve(xy.size());
  for (const auto& [x, y] : xy) points.emplace_back(x, y);
  Delaunay dt;
  if (!buildDelaunay(dt, points)) return false;
  pointTriangles(dt, corners, opposite);
  return true;
}

}  // namespace detail

struct SectionCapper::State {
  engine::Vec3 u, v;  // orthonormal basis of the plane, u x v = normal
  // The last call's Delaunay triangulation of the border vertices, kept for the next: its vertex ids
  // name the vertices (and, three at a time, the cap's triangles) between calls.
  Delaunay dt;
  bool haveDt = false;
  FlatMap<PointKey, uint32_t> vertexAt;  // the last call's vertices by projected point
  FlatMap<uint64_t, char> lastFaces;     // the last cap's triangles by vertex ids (21 bits each)
  std::vector<uint64_t> forgotten;       // of those, the ones the caller changed since (forget)
  bool forgetAll = false;                // a changed one whose vertices were not found

  void reset() {
    haveDt = false;
    vertexAt.reset(0);
    lastFaces.reset(0);
    forgotten.clear();
    forgetAll = false;
  }
  static uint64_t faceKeyOf(uint64_t a, uint64_t b, uint64_t c) {
    uint64_t key[3] = {a, b, c};
    std::sort(key, key + 3);
    return key[0] << 42 | key[1] << 21 | key[2];
  }
  Kernel::Point_2 project(const engine::Vec3& p) const { return {glm::dot(p, u), glm::dot(p, v)}; }

  // This call's points in dt (vertex of each): the last triangulation less the vertices gone, plus
  // the new ones, when that is a small change; else built anew. False where two points are the same.
  bool triangulate(const std::vector<Kernel::Point_2>& points, std::vector<uint32_t>& vertexOf) {
    const uint32_t n = uint32_t(points.size());
    vertexOf.assign(n, kNone);
    if (haveDt) {
      std::vector<uint8_t> kept(dt.p.size(), 0);
      std::vector<uint32_t> fresh;
      for (uint32_t i = 0; i < n; ++i) {
        const uint32_t* old = vertexAt.find(keyOf(points[i]));
        if (old && !kept[*old])
          vertexOf[i] = *old, kept[*old] = 1;
        else
          fresh.push_back(i);
      }
      std::vector<uint32_t> gone;
      for (uint32_t w = 3; w < dt.p.size(); ++w)
        if (dt.vertexEdge[w] != kNone && !kept[w]) gone.push_back(w);
      bool ok = gone.size() + fresh.size() <= n / 4 && dt.p.size() + fresh.size() < (1u << 21);
      for (size_t k = 0; ok && k < gone.size(); ++k) ok = dt.remove(gone[k]);
      for (size_t k = 0; ok && k < fresh.size(); ++k) ok = (vertexOf[fresh[k]] = dt.insert(points[fresh[k]])) != kNone;
      if (ok) return true;
      std::fill(vertexOf.begin(), vertexOf.end(), kNone);
    }
    // Built anew, the vertex ids start over: the last cap's triangles no longer name the same points.
    lastFaces.reset(0);
    forgotten.clear();
    haveDt = buildDelaunay(dt, points);
    if (!haveDt) return false;
    for (uint32_t i = 0; i < n; ++i) vertexOf[i] = 3 + i;
    return true;
  }
};

SectionCapper::SectionCapper(const engine::Vec3& normal) : state_(std::make_unique<State>()) {
  planeBasis(normal, state_->u, state_->v);
}

SectionCapper::~SectionCapper() = default;

std::vector<engine::Tri> SectionCapper::cap(const std::vector<engine::Vec3>& positions,
                                            const std::vector<std::pair<uint32_t, uint32_t>>& border,
                                            std::vector<uint8_t>* isNew) {
  State& s = *state_;
  if (isNew) isNew->clear();
  if (border.empty()) {  // e.g. a plane between two components, touching neither
    s.reset();
    return {};
  }
  // The border's vertices in order of first use, and its edges over them.
  std::vector<uint32_t> ids, slot(positions.size(), kNone);  // slot: caller's id -> index into ids
  std::vector<std::pair<uint32_t, uint32_t>> edges;
  edges.reserve(border.size());
  auto index = [&](uint32_t id) {
    if (slot[id] == kNone) slot[id] = uint32_t(ids.size()), ids.push_back(id);
    return slot[id];
  };
  for (const auto& [a, b] : border) edges.emplace_back(index(a), index(b));
  const uint32_t n = uint32_t(ids.size());
  std::vector<Kernel::Point_2> points;
  points.reserve(n);
  for (uint32_t id : ids) points.push_back(s.project(positions[id]));

  // The Delaunay triangulation; where every border edge is one of its edges it is the constrained
  // one too. Otherwise CGAL's constrained triangulation, which refuses what cannot be capped.
  std::vector<uint32_t> vertexOf;  // per point, its vertex in s.dt
  const bool triangulated = s.triangulate(points, vertexOf);
  std::vector<std::array<uint32_t, 3>> triangles;  // over indices into points
  bool constrained = triangulated;
  if (triangulated) {
    const Delaunay& dt = s.dt;
    std::vector<uint32_t> pointOf(dt.p.size(), kNone);
    for (uint32_t i = 0; i < n; ++i) pointOf[vertexOf[i]] = i;
    const uint32_t nh = uint32_t(dt.corners.size());
    auto halfedge = [&](uint32_t a, uint32_t b) {  // a -> b, or kNone: around a, counter-clockwise
      const uint32_t first = dt.vertexEdge[a];
      uint32_t h = first;
      do {
        if (dt.corners[h - h % 3 + (h + 1) % 3] == b) return h;
        h = dt.opposite[h - h % 3 + (h + 2) % 3];
      } while (h != kNone && h != first);
      return kNone;
    };
    std::vector<uint8_t> isBorder(nh, 0);
    for (const auto& [a, b] : edges) {
      uint32_t e = halfedge(vertexOf[a], vertexOf[b]);
      if (e == kNone) e = halfedge(vertexOf[b], vertexOf[a]);
      if (e == kNone) {
        constrained = false;
        break;
      }
      isBorder[e] = isBorder[dt.opposite[e]] = 1;  // no border edge is a side of the far triangle
    }
    if (constrained) {
      // Nesting levels from the triangles at the far triangle's corners.
      const uint32_t nt = nh / 3;
      std::vector<int> level(nt, -1);
      std::vector<uint32_t> seeds;
      for (uint32_t t = 0; t < nt; ++t)
        if (dt.corners[3 * t] != kNone &&
            (dt.corners[3 * t] < 3 || dt.corners[3 * t + 1] < 3 || dt.corners[3 * t + 2] < 3))
          seeds.push_back(t);
      floodNesting(
          std::move(seeds), [&](uint32_t t) -> int& { return level[t]; },
          [&](uint32_t t, const auto& visit) {
            for (uint32_t e = 3 * t; e < 3 * t + 3; ++e)
              if (dt.opposite[e] != kNone) visit(dt.opposite[e] / 3, bool(isBorder[e]));
          });
      for (uint32_t t = 0; t < nt; ++t)
        if (level[t] % 2 == 1)
          triangles.push_back(
              {pointOf[dt.corners[3 * t]], pointOf[dt.corners[3 * t + 1]], pointOf[dt.corners[3 * t + 2]]});
    }
  }
  if (!constrained) {
    try {
      triangles = constrainedCap(points, edges);
    } catch (const engine::GeometryError&) {
      s.reset();
      throw;
    }
  }
  if (!triangulated) s.reset();  // nothing names the vertices: every triangle is new

  std::vector<engine::Tri> cap;
  cap.reserve(triangles.size());
  FlatMap<uint64_t, char> faces;
  faces.reset(triangles.size());
  for (const auto& t : triangles) {
    cap.push_back({ids[t[0]], ids[t[1]], ids[t[2]]});  // counter-clockwise
    if (!triangulated) continue;
    const uint64_t faceKey = State::faceKeyOf(vertexOf[t[0]], vertexOf[t[1]], vertexOf[t[2]]);
    faces.insert(faceKey, 1);
    if (isNew)
      isNew->push_back(s.forgetAll || !s.lastFaces.find(faceKey) ||
                       std::find(s.forgotten.begin(), s.forgotten.end(), faceKey) != s.forgotten.end());
  }
  s.forgotten.clear();
  s.forgetAll = false;
  if (!triangulated && isNew) isNew->assign(cap.size(), 1);
  if (triangulated) {
    s.lastFaces = std::move(faces);
    s.vertexAt.reset(n);
    for (uint32_t i = 0; i < n; ++i) s.vertexAt.insert(keyOf(points[i]), vertexOf[i]);
  }
  return cap;
}

void SectionCapper::forget(const std::vector<engine::Vec3>& positions, const engine::Tri& t) {
  State& s = *state_;
  if (!s.haveDt) return;  // the next call makes every triangle new
  uint32_t vertex[3];
  for (int i = 0; i < 3; ++i) {
    const uint32_t* found = s.vertexAt.find(keyOf(s.project(positions[t[i]])));
    if (!found) {
      s.forgetAll = true;
      return;
    }
    vertex[i] = *found;
  }
  s.forgotten.push_back(State::faceKeyOf(vertex[0], vertex[1], vertex[2]));
}

std::vector<std::pair<uint32_t, uint32_t>> crossingBorderEdges(const std::vector<engine::Vec3>& positions,
                                                               const std::vector<std::pair<uint32_t, uint32_t>>& border,
                                                               const engine::Vec3& normal) {
  engine::Vec3 u, v;
  planeBasis(normal, u, v);
  auto project = [&](uint32_t id) { return Kernel::Point_2(glm::dot(positions[id], u), glm::dot(positions[id], v)); };
  std::vector<Kernel::Segment_2> segments;
  segments.reserve(border.size());
  CGAL::Bbox_2 all;
  for (const auto& [a, b] : border) {
    segments.emplace_back(project(a), project(b));
    all += segments.back().bbox();
  }
  // A grid of about one edge per cell; each edge listed in the cells its bounds meet.
  const int n = std::max(1, int(std::sqrt(double(border.size()))));
  const double w = std::max(all.xmax() - all.xmin(), 1e-300) / n, h = std::max(all.ymax() - all.ymin(), 1e-300) / n;
  auto cellX = [&](double x) { return std::clamp(int((x - all.xmin()) / w), 0, n - 1); };
  auto cellY = [&](double y) { return std::clamp(int((y - all.ymin()) / h), 0, n - 1); };
  std::vector<std::vector<uint32_t>> cells(size_t(n) * n);
  for (uint32_t e = 0; e < segments.size(); ++e) {
    const CGAL::Bbox_2 box = segments[e].bbox();
    for (int i = cellX(box.xmin()); i <= cellX(box.xmax()); ++i)
      for (int j = cellY(box.ymin()); j <= cellY(box.ymax()); ++j) cells[size_t(i) * n + j].push_back(e);
  }
  std::vector<std::pair<uint32_t, uint32_t>> crossing;
  for (const std::vector<uint32_t>& cell : cells)
    for (size_t i = 0; i < cell.size(); ++i)
      for (size_t j = i + 1; j < cell.size(); ++j) {
        const uint32_t e = std::min(cell[i], cell[j]), f = std::max(cell[i], cell[j]);
        const auto& [a, b] = border[e];
        const auto& [c, d] = border[f];
        const Kernel::Segment_2 &s = segments[e], &t = segments[f];
        bool meet;
        if (a == c || a == d || b == c || b == d) {
          // One shared end: they meet elsewhere only when they lie along one line, on the same side of it.
          const Kernel::Point_2& shared = (a == c || a == d) ? s.source() : s.target();
          const Kernel::Point_2& p = shared == s.source() ? s.target() : s.source();
          const Kernel::Point_2& q = (c == a || c == b) ? t.target() : t.source();
          meet = CGAL::orientation(shared, p, q) == CGAL::COLLINEAR && CGAL::angle(p, shared, q) == CGAL::ACUTE;
        } else {
          meet = CGAL::do_intersect(s, t);
        }
        if (meet) crossing.emplace_back(e, f);
      }
  std::sort(crossing.begin(), crossing.end());  // a pair in several cells is listed once
  crossing.erase(std::unique(crossing.begin(), crossing.end()), crossing.end());
  return crossing;
}

std::vector<engine::Tri> capSection(const std::vector<engine::Vec3>& positions,
                                    const std::vector<std::pair<uint32_t, uint32_t>>& border,
                                    const engine::Vec3& normal) {
  return SectionCapper(normal).cap(positions, border);
}

}  // namespace cut
