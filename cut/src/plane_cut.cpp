#include "cut/plane_cut.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <tuple>
#include <unordered_map>

#include "cap_check.h"
#include "cut/section_cap.h"
#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"
#include "flat_map.h"
#include "run_both.h"

namespace cut {

// A piece's mesh, or (made false) what makes it: the largest piece's marks on the input.
struct PlaneCutPiece::Storage {
  std::atomic<bool> made{true};
  std::once_flag once;
  std::function<void(Storage&)> make;
  engine::TriMesh mesh;
  std::vector<uint32_t> parent;
};

const PlaneCutPiece::Storage& PlaneCutPiece::compacted() const {
  static const Storage kEmpty;
  if (!storage) return kEmpty;
  if (!storage->made.load(std::memory_order_acquire))
    std::call_once(storage->once, [&] {
      storage->make(*storage);
      storage->make = nullptr;  // frees the marks
      storage->made.store(true, std::memory_order_release);
    });
  return *storage;
}
const engine::TriMesh& PlaneCutPiece::mesh() const { return compacted().mesh; }
const std::vector<uint32_t>& PlaneCutPiece::parentTriangle() const { return compacted().parent; }
bool PlaneCutPiece::sharesInput() const { return storage && !storage->made.load(std::memory_order_acquire); }

using engine::Aabb;
using engine::Tri;
using engine::TriMesh;
using engine::Vec3;

namespace {

double nowMs() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

using engine::triangleMinAngleTan;

// A map from ids below a bound to values that needs no clearing between uses: each entry carries the
// number of the use that wrote it. One per thread (thread_local), so a cut allocates and fills nothing
// of the input's size for it; it keeps 8 bytes per vertex of the largest mesh cut on that thread.
class IdMap {
 public:
  void begin(size_t bound) {
    if (slot_.size() < bound) slot_.resize(bound, Slot{});
    if (++current_ == 0) std::fill(slot_.begin(), slot_.end(), Slot{}), current_ = 1;
  }
  bool has(uint32_t id) const { return slot_[id].use == current_; }
  void prefetch(uint32_t id) const { __builtin_prefetch(&slot_[id]); }
  uint32_t get(uint32_t id) const { return slot_[id].value; }
  void set(uint32_t id, uint32_t value) { slot_[id] = {current_, value}; }

 private:
  struct Slot {
    uint32_t use = 0, value = 0;
  };
  std::vector<Slot> slot_;  // per id: the generation it was set in, and its value (one cache line, not two)
  uint32_t current_ = 0;
};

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

// Entries (edgeKey, value) put in the order of their keys (both vertices below nVertices), so that
// entries of one edge end up together: two counting passes, by the larger vertex and then by the
// smaller. Entries of one edge keep their order. (Buckets by the smaller vertex, each sorted, took
// 1.7 times as long for the 14k uses of the 1M skull's small piece: a sort call per bucket.)
template <class T>
void sortByEdge(std::vector<std::pair<uint64_t, T>>& entries, size_t nVertices) {
  std::vector<uint32_t> count(nVertices + 1);
  std::vector<std::pair<uint64_t, T>> other(entries.size());
  // One stable counting pass by the key's vertex at shift.
  auto pass = [&](const std::vector<std::pair<uint64_t, T>>& from, std::vector<std::pair<uint64_t, T>>& to, int shift) {
    std::fill(count.begin(), count.end(), 0u);
    for (const auto& e : from) ++count[((e.first >> shift) & 0xffffffffu) + 1];
    std::partial_sum(count.begin(), count.end(), count.begin());
    for (const auto& e : from) to[count[(e.first >> shift) & 0xffffffffu]++] = e;
  };
  pass(entries, other, 0);   // by the larger vertex
  pass(other, entries, 32);  // then by the smaller, keeping that order among equals
}

// The solid component c belongs to: a component facing outward (positive volume) is a solid of its
// own; a cavity (negative volume) belongs to the smallest solid whose bounding box holds it. O(#components).
uint32_t solidOfComponent(const CutTarget& target, uint32_t c) {
  if (target.componentVolume(c) >= 0) return c;
  uint32_t solid = c;
  double best = 1e300;
  for (uint32_t o = 0; o < target.components().count; ++o) {
    const Aabb &bo = target.componentBounds(o), &bc = target.componentBounds(c);
    const bool holds = target.componentVolume(o) > 0 && glm::all(glm::lessThanEqual(bo.lo, bc.lo)) &&
                       glm::all(glm::greaterThanEqual(bo.hi, bc.hi));
    if (holds && target.componentVolume(o) < best) best = target.componentVolume(o), solid = o;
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

}  // namespace

namespace {

// The triangles within rho of the plane and their vertices, in a local numbering: every attempt at
// the cut works on this section only. Local vertices [0, nInput) are input vertices (globalOf), the
// ones an attempt appends are new.
struct Section {
  std::vector<uint32_t> triangles;  // input triangles with a corner within rho, or corners on both sides
  std::vector<Tri> local;           // the same, in local vertex ids
  std::vector<uint32_t> globalOf;   // local input vertex -> input vertex
  std::vector<double> dist;         // signed distance of each local input vertex from the plane (mm)
  std::vector<Vec3> positions;      // local input vertices, then the attempt's new vertices
  uint32_t nInput = 0;
  std::vector<int8_t> sideByArea;  // per triangle, once an attempt needed it: the side with more of its area
  // Per local input vertex, the section triangles at it (trianglesAtVertices), once an attempt needed them.
  std::vector<uint32_t> trianglesBegin, trianglesAt;
  size_t flatEarsMoved = 0;  // by the attempts so far (sideByArea keeps them moved)
};

// What an attempt made of the section: the local elements (the section's triangles, split), the cap,
// the border; all in local vertex ids.
struct SectionCut {
  std::vector<Tri> tris;
  std::vector<int8_t> side;      // +1 above, -1 below
  std::vector<uint32_t> parent;  // input triangle
  std::vector<char> isNew;       // split sub-triangle
  std::vector<Tri> cap;          // counter-clockwise seen from +n
  bool saddle = false;           // the border passes a vertex twice
  // New vertices that may lie off the plane (up to rho): split points moved, chord midpoints.
  std::vector<uint32_t> offPlane;
  // What settleSplitPoints takes, from the attempt: [nInput, nSplit) the split points, newFrom the edge
  // of each new vertex, the border edges, the surface triangles at the border and the tilted vertices
  // its cap check took (none without a cap).
  uint32_t nSplit = 0;
  std::vector<std::pair<uint32_t, uint32_t>> newFrom, border;
  std::vector<Tri> nearBorder;
  std::vector<uint8_t> tilted;
  std::vector<uint64_t> chords;  // edges inside one side between border vertices, kept whole (edgeKey)
  // Per border edge, the solid it was capped with, where the solids overlap and are capped each on its
  // own (else empty: one cap).
  std::vector<uint32_t> borderSolid;
};

// The grid cell of coordinate x (in cells), held in range where a tiny rho makes x huge or infinite.
int64_t cellIndex(double x) { return int64_t(std::clamp(std::floor(x), -4.0e18, 4.0e18)); }

// Whether an input vertex lies within rho of a point that is itself within rho of the plane: through the
// target's tree, or else among the input vertices within 2 rho of the plane (no other can be), kept on a
// grid of cubes 2 rho wide, of which a ball of radius rho meets at most eight.
class InputVerticesNear {
 public:
  InputVerticesNear(const CutTarget& target, double rho) : target_(target), rho_(rho) {}
  // Without a tree: keeps the input vertices within 2 rho of the plane, given each one's signed distance
  // from it (mm).
  void keepNearPlane(const std::vector<double>& distances) {
    const std::vector<Vec3>& positions = target_.mesh().positions;
    for (uint32_t v = 0; v < distances.size(); ++v)
      if (std::abs(distances[v]) <= 2.0 * rho_ && target_.isReferenced(v))
        kept_.emplace_back(keyOf(cellOf(positions[v])), v);
    std::sort(kept_.begin(), kept_.end());
  }
  bool any(const Vec3& p) const {
    auto far = [&](const Vec3& x) { return !(glm::length(x - p) < rho_); };  // goes on while true
    if (target_.tree()) return !forEachInBox(p - Vec3(rho_), p + Vec3(rho_), far);
    const Vec3 c = cellOf(p - Vec3(rho_));
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        for (int k = 0; k < 2; ++k)
          if (!forEachKeptIn(c + Vec3(i, j, k), far)) return true;
    return false;
  }
  // Calls f(position) for every input vertex within rho of the segment p q (of points within rho of the
  // plane), and maybe some others: through the tree, or the kept vertices in the cells around points of
  // the segment rho apart (a vertex within rho of the segment lies within 1.5 rho of one).
  template <class F>
  void forEachNearSegment(const Vec3& p, const Vec3& q, F&& f) const {
    auto every = [&](const Vec3& x) { return f(x), true; };
    if (target_.tree()) {
      forEachInBox(glm::min(p, q) - Vec3(rho_), glm::max(p, q) + Vec3(rho_), every);
      return;
    }
    const int steps = int(std::min(1e6, std::ceil(glm::length(q - p) / rho_)));
    for (int s = 0; s <= steps; ++s) {
      const Vec3 c = glm::floor(cellOf(p + (q - p) * (double(s) / std::max(steps, 1))));
      for (int i = -1; i <= 1; ++i)
        for (int j = -1; j <= 1; ++j)
          for (int k = -1; k <= 1; ++k) forEachKeptIn(c + Vec3(i, j, k), every);
    }
  }

 private:
  // Calls f(position) for the corners of the tree's triangles whose boxes meet [lo, hi], while f returns
  // true: false where f stopped it.
  template <class F>
  bool forEachInBox(const Vec3& lo, const Vec3& hi, F&& f) const {
    const std::vector<Vec3>& positions = target_.mesh().positions;
    bool going = true;
    target_.tree()->visit(
        [&](const Vec3& a, const Vec3& b) {
          return going && glm::all(glm::lessThanEqual(a, hi)) && glm::all(glm::lessThanEqual(lo, b));
        },
        [&](uint32_t t) {
          for (uint32_t v : target_.mesh().triangles[t])
            if (going) going = f(positions[v]);
        });
    return going;
  }
  // Calls f(position) for the kept vertices in the cell at c (in cells), while f returns true: false where
  // f stopped it.
  template <class F>
  bool forEachKeptIn(const Vec3& c, F&& f) const {
    const uint64_t key = keyOf(c);
    for (auto it = std::lower_bound(kept_.begin(), kept_.end(), std::make_pair(key, uint32_t(0)));
         it != kept_.end() && it->first == key; ++it)
      if (!f(target_.mesh().positions[it->second])) return false;
    return true;
  }
  Vec3 cellOf(const Vec3& p) const { return p / (2.0 * rho_); }  // in cells
  // The key of the cell at c (in cells); cells whose keys collide share a list, the distance test sorts
  // them out.
  static uint64_t keyOf(const Vec3& c) {
    uint64_t h = 0;
    for (int i = 0; i < 3; ++i) h = (h ^ uint64_t(cellIndex(c[i]))) * 0x9E3779B97F4A7C15ull;
    return h;
  }
  const CutTarget& target_;
  double rho_;
  std::vector<std::pair<uint64_t, uint32_t>> kept_;  // (key of the cell, input vertex), sorted
};

// The section's input vertices within rho of the plane, on a grid in the plane of cells 2 rho wide: a
// point on the plane within rho of an input vertex can only be near one of these, and a disc of radius
// rho meets at most four cells.
class BandVertices {
 public:
  BandVertices(const std::vector<Vec3>& positions, const std::vector<double>& dist, uint32_t nInput, const Vec3& n,
               double rho)
      : rho_(rho) {
    planeBasis(n, u_, w_);
    for (uint32_t v = 0; v < nInput; ++v)
      if (std::abs(dist[v]) <= rho) {
        const auto [x, y] = inCells(positions[v]);
        cells_.push_back({key(cellIndex(x), cellIndex(y)), positions[v]});
      }
    std::sort(cells_.begin(), cells_.end(), [](const Entry& a, const Entry& b) { return a.cell < b.cell; });
    firstIn_.reset(cells_.size());
    for (size_t k = cells_.size(); k-- > 0;) firstIn_.insert(cells_[k].cell, uint32_t(k));
  }
  // Calls f(position) for each of them within r <= 2 rho of p, while f returns true.
  template <class F>
  void forEachWithin(const Vec3& p, double r, F&& f) const {
    if (cells_.empty()) return;
    const auto [x, y] = inCells(p);
    const double reach = r / (2.0 * rho_);
    for (int64_t i = cellIndex(x - reach); i <= cellIndex(x + reach); ++i)
      for (int64_t j = cellIndex(y - reach); j <= cellIndex(y + reach); ++j) {
        const uint32_t* first = firstIn_.find(key(i, j));
        for (size_t k = first ? *first : cells_.size(); k < cells_.size() && cells_[k].cell == key(i, j); ++k)
          if (glm::length(cells_[k].position - p) < r && !f(cells_[k].position)) return;
      }
  }
  // Whether one of them lies within rho of p.
  bool any(const Vec3& p) const {
    bool found = false;
    forEachWithin(p, rho_, [&](const Vec3&) { return !(found = true); });
    return found;
  }

 private:
  struct Entry {
    uint64_t cell;
    Vec3 position;
  };
  std::pair<double, double> inCells(const Vec3& p) const {
    return {glm::dot(p, u_) / (2 * rho_), glm::dot(p, w_) / (2 * rho_)};
  }
  static uint64_t key(int64_t i, int64_t j) { return uint64_t(i & 0xffffffff) << 32 | uint64_t(j & 0xffffffff); }
  double rho_;
  Vec3 u_, w_;
  std::vector<Entry> cells_;                     // sorted by cell
  detail::FlatMap<uint64_t, uint32_t> firstIn_;  // cell -> its first entry in cells_
};

// The section's vertices within rho of the plane (and off it) that every attempt cuts as what they are,
// above or below, instead of as on the plane: each edge of theirs that crosses the plane meets it at
// least rho from the corners of both its triangles, so that splitting it there puts no new vertex within
// rho of an input one (which is why the paper takes the vertices within rho as on the plane, section
// 3.2). The border then runs through points exactly on the plane, and tilts no cap triangle, wherever
// the surface allows. Per local input vertex.
std::vector<uint8_t> cleanVertices(const Section& s, double rho) {
  std::vector<uint8_t> unclean(s.nInput, 0);
  for (const Tri& t : s.local)
    for (int i = 0; i < 3; ++i) {
      const uint32_t a = t[i], b = t[(i + 1) % 3], c = t[(i + 2) % 3];
      const double da = s.dist[a], db = s.dist[b];
      if (!(da * db < 0.0)) continue;  // the edge does not cross the plane
      const Vec3 &A = s.positions[a], &B = s.positions[b];
      const Vec3 split = A + (da / (da - db)) * (B - A);
      const bool nearThird = glm::length(split - s.positions[c]) < rho;
      if (nearThird || glm::length(split - A) < rho) unclean[a] = 1;
      if (nearThird || glm::length(split - B) < rho) unclean[b] = 1;
    }
  std::vector<uint8_t> clean(s.nInput, 0);
  for (uint32_t v = 0; v < s.nInput; ++v) clean[v] = s.dist[v] != 0.0 && std::abs(s.dist[v]) <= rho && !unclean[v];
  return clean;
}

// Turn of a b c seen from +n, zero below the margin where it is not trusted: > 0 counter-clockwise.
double turnSeenFrom(const Vec3& n, const Vec3& a, const Vec3& b, const Vec3& c) {
  const double value = glm::dot(glm::cross(b - a, c - a), n);
  return std::abs(value) > 1e-9 * glm::length(b - a) * glm::length(c - a) ? value : 0.0;
}

// Whether p-b is the Delaunay diagonal of the convex quad p a b q (counter-clockwise, in one plane), so
// that its triangles are p a b and p b q; ties give true. It is when the angles at a and q across it
// add up to at most 180 degrees: sin(angle a + angle q) >= 0, from unnormalised sines (along the quad's
// normal) and cosines, without roots. (Comparing both choices' smallest angles gave the same diagonals
// on the 1M skull's bench planes and took 3.5 times as long: a third of the split.)
bool diagonalFromFirstIsDelaunay(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& q) {
  const Vec3 normal = glm::cross(a - p, b - p) + glm::cross(b - p, q - p);
  const Vec3 ab = b - a, ap = p - a, qp = p - q, qb = b - q;
  const double sineA = glm::dot(glm::cross(ab, ap), normal), cosineA = glm::dot(ab, ap);
  const double sineQ = glm::dot(glm::cross(qp, qb), normal), cosineQ = glm::dot(qp, qb);
  return sineA * cosineQ + cosineA * sineQ >= 0.0;
}

// Triangulates the simple polygon with corners at (counter-clockwise seen along n) so that its smallest
// angle is largest: dynamic programming over its diagonals, O(m^3) for m corners (a point's cap fan: m
// is small). Only triangles at the first corner may meet the inside of the segments in keepAtFirst.
// fan: m - 2 triangles of corner indices, counter-clockwise. allowed, if given, says which triangles
// (corner indices) may be used. False where there is none that the float turns trust (a corner turned
// over, a diagonal through a corner) or that allowed leaves.
bool triangulatePolygon(const std::vector<Vec3>& at, const Vec3& n,
                        const std::vector<std::pair<Vec3, Vec3>>& keepAtFirst, std::vector<Tri>& fan,
                        const std::function<bool(const Tri&)>& allowed = {}) {
  const uint32_t m = uint32_t(at.size());
  auto turn = [&](uint32_t a, uint32_t b, uint32_t c) {
    const double value = glm::dot(glm::cross(at[b] - at[a], at[c] - at[a]), n);
    return std::abs(value) > 1e-9 * glm::length(at[b] - at[a]) * glm::length(at[c] - at[a]) ? value : 0.0;
  };
  // Whether segment s e meets the inside of triangle a b c: no side of either separates them.
  auto meetsInside = [&](const Vec3& s, const Vec3& e, uint32_t a, uint32_t b, uint32_t c) {
    auto side = [&](const Vec3& x, const Vec3& y, const Vec3& z) { return glm::dot(glm::cross(y - x, z - x), n); };
    const uint32_t t[3] = {a, b, c};
    for (int k = 0; k < 3; ++k)
      if (side(at[t[k]], at[t[(k + 1) % 3]], s) <= 0.0 && side(at[t[k]], at[t[(k + 1) % 3]], e) <= 0.0) return false;
    const double x = side(s, e, at[a]), y = side(s, e, at[b]), z = side(s, e, at[c]);
    return !((x >= 0.0 && y >= 0.0 && z >= 0.0) || (x <= 0.0 && y <= 0.0 && z <= 0.0));
  };
  auto crosses = [&](uint32_t a, uint32_t b, uint32_t c, uint32_t d) {  // touching counts
    return !(turn(a, b, c) * turn(a, b, d) > 0.0) && !(turn(c, d, a) * turn(c, d, b) > 0.0);
  };
  // Whether a b leaves a into a's inner angle.
  auto inCone = [&](uint32_t a, uint32_t b) {
    const uint32_t before = (a + m - 1) % m, after = (a + 1) % m;
    return turn(before, a, after) > 0.0 ? turn(a, b, before) > 0.0 && turn(b, a, after) > 0.0
                                        : !(turn(a, b, after) >= 0.0 && turn(b, a, before) >= 0.0);
  };
  // Whether a b is a side or a diagonal inside the polygon: in the inner angles at both ends, meeting no
  // side that does not end at a or b.
  std::vector<uint8_t> usable(size_t(m) * m, 0);
  for (uint32_t a = 0; a < m; ++a)
    for (uint32_t b = a + 1; b < m; ++b) {
      bool ok = b == a + 1 || (a == 0 && b == m - 1);
      if (!ok) {
        ok = inCone(a, b) && inCone(b, a);
        for (uint32_t s = 0; s < m && ok; ++s) {
          const uint32_t e = (s + 1) % m;
          if (s != a && s != b && e != a && e != b) ok = !crosses(a, b, s, e);
        }
      }
      usable[size_t(a) * m + b] = usable[size_t(b) * m + a] = ok;
    }
  // best[a][b], a < b: the largest smallest-angle tangent of the polygon a..b cut off by a b, and its apex.
  std::vector<double> best(size_t(m) * m, -1.0);
  std::vector<uint32_t> apex(size_t(m) * m, 0);
  for (uint32_t a = 0; a + 1 < m; ++a) best[size_t(a) * m + a + 1] = std::numeric_limits<double>::infinity();
  for (uint32_t span = 2; span < m; ++span)
    for (uint32_t a = 0; a + span < m; ++a) {
      const uint32_t b = a + span;
      if (!usable[size_t(a) * m + b]) continue;
      for (uint32_t c = a + 1; c < b; ++c) {
        const double left = best[size_t(a) * m + c], right = best[size_t(c) * m + b];
        if (left < 0.0 || right < 0.0 || !(turn(a, c, b) > 0.0)) continue;
        if (a != 0 && std::any_of(keepAtFirst.begin(), keepAtFirst.end(),
                                  [&](const auto& s) { return meetsInside(s.first, s.second, a, c, b); }))
          continue;
        if (allowed && !allowed({a, c, b})) continue;
        const double score = std::min({left, right, triangleMinAngleTan(at[a], at[c], at[b])});
        if (score > best[size_t(a) * m + b]) best[size_t(a) * m + b] = score, apex[size_t(a) * m + b] = c;
      }
    }
  if (!(best[m - 1] >= 0.0)) return false;
  fan.clear();
  std::vector<std::pair<uint32_t, uint32_t>> open{{0, m - 1}};
  while (!open.empty()) {
    const auto [a, b] = open.back();
    open.pop_back();
    if (b == a + 1) continue;
    const uint32_t c = apex[size_t(a) * m + b];
    fan.push_back({a, c, b});
    open.push_back({a, c}), open.push_back({c, b});
  }
  return true;
}

// Per vertex (of nVertices), the triangles of tris at it: those of v are at[begin[v] .. begin[v + 1]).
void trianglesAtVertices(const std::vector<Tri>& tris, size_t nVertices, std::vector<uint32_t>& begin,
                         std::vector<uint32_t>& at) {
  begin.assign(nVertices + 1, 0);
  for (const Tri& t : tris)
    for (uint32_t v : t) ++begin[v + 1];
  for (size_t v = 0; v < nVertices; ++v) begin[v + 1] += begin[v];
  at.resize(begin.back());
  std::vector<uint32_t> next(begin.begin(), begin.end() - 1);
  for (uint32_t t = 0; t < tris.size(); ++t)
    for (uint32_t v : tris[t]) at[next[v]++] = t;
}

// The polygon that the cap triangles region (indices into cap, counter-clockwise) make: its sides (the
// triangles' edges whose other direction none of them has) and its corners in order from start (a corner
// of it; kAnyCorner: the first side's). False unless the region is one simple polygon with every corner of
// its triangles on its boundary once (no vertex inside).
constexpr uint32_t kAnyCorner = 0xffffffffu;
bool regionPolygon(const std::vector<Tri>& cap, const std::vector<uint32_t>& region, uint32_t start,
                   std::vector<std::pair<uint32_t, uint32_t>>& sides, std::vector<uint32_t>& corners) {
  auto has = [](const Tri& t, uint32_t a, uint32_t b) {
    return (t[0] == a && t[1] == b) || (t[1] == a && t[2] == b) || (t[2] == a && t[0] == b);
  };
  sides.clear();
  for (const uint32_t c : region)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = cap[c][k], b = cap[c][(k + 1) % 3];
      bool inner = false;
      for (const uint32_t d : region) inner |= has(cap[d], b, a);
      if (!inner) sides.emplace_back(a, b);
    }
  if (sides.empty() || sides.size() != region.size() + 2) return false;  // a vertex inside, or not one polygon
  corners.assign(1, start == kAnyCorner ? sides[0].first : start);
  while (corners.size() <= sides.size()) {
    uint32_t next = 0, count = 0;
    for (const auto& [x, y] : sides)
      if (x == corners.back()) next = y, ++count;
    if (count != 1) return false;  // two sides from one corner (or none): not a simple polygon
    if (next == corners[0]) break;
    if (std::count(corners.begin(), corners.end(), next)) return false;
    corners.push_back(next);
  }
  return corners.size() == sides.size();
}

// The parameters t in [0, 1] of the points A + t (B - A) nearest t = now on either side of it (at or
// below now, and above) that lie within rho of the plane (the ends' signed distances da and db, on
// either side of it) and at least rho from every point forEachCorner(f) gives f: the nearer first, -1
// where there is none. The candidates are now itself, the ends of the band and the points a hair over rho
// from a corner.
template <class ForEachCorner>
std::array<double, 2> placesOnEdge(const Vec3& A, const Vec3& B, double da, double db, double rho, double now,
                                   ForEachCorner&& forEachCorner) {
  const double keep = rho * (1.0 + 1e-6);
  const Vec3 E = B - A;
  const double lengthSquared = glm::dot(E, E);
  if (!(lengthSquared > 0.0)) return {-1.0, -1.0};
  // The plane's band: |da + t (db - da)| <= rho.
  const double slope = db - da;
  double lo = (-rho - da) / slope, hi = (rho - da) / slope;
  if (lo > hi) std::swap(lo, hi);
  lo = std::max(lo, 0.0), hi = std::min(hi, 1.0);
  std::vector<double> stops{now, lo, hi};
  forEachCorner([&](const Vec3& c) {
    // |A + t E - c| = keep at the roots of |E|^2 t^2 + 2 t E.(A - c) + |A - c|^2 - keep^2.
    const Vec3 ac = A - c;
    const double half = glm::dot(E, ac), disc = half * half - lengthSquared * (glm::dot(ac, ac) - keep * keep);
    if (disc <= 0.0) return;
    const double root = std::sqrt(disc);
    stops.push_back((-half - root) / lengthSquared);
    stops.push_back((-half + root) / lengthSquared);
  });
  double below = -1.0, above = -1.0;  // the nearest clear stops at or below now, and above it
  for (const double t : stops) {
    if (t < lo || t > hi || (t <= now ? below >= 0.0 && t <= below : above >= 0.0 && t >= above)) continue;
    const Vec3 q = A + t * E;
    bool clear = std::abs(da + t * slope) <= rho;
    forEachCorner([&](const Vec3& c) { clear &= glm::length(c - q) >= rho; });
    if (clear) (t <= now ? below : above) = t;
  }
  if (below < 0.0 || (above >= 0.0 && above - now < now - below)) std::swap(below, above);
  return {below, above};
}

// Moves the split points that came within rho of an input corner of their triangles (most often the end
// of their edge: an input vertex within rho of the plane that an attempt released, its edge split where
// it meets the plane), or of another input vertex within rho of the plane (another part of the surface
// close by: band), along their edge to the nearest point further than rho from every such vertex and
// within rho of the plane (on either side of them: the nearer first, then the other), so that they are
// no new vertices near input ones: the promise of section 3.2,
// which drops such points. The surface does not change (a point stays on its edge, its triangles in their
// input triangle's plane), nor do the parts' volumes; the border moves along the surface by less than
// rho. A point moves only where the cap at it holds, seen along n: its new border edges cross no other
// border edge and no far edge of its fan, and where it moves out of its fan, no border vertex of its
// solid lies in what the cap gains. Where its fan would turn over, or it goes beyond its fan into the cap, the fan's
// polygon (or that of the fan and up to six rings of cap triangles around it) is triangulated anew
// (triangulatePolygon), if the new triangles cross no surface triangle at their corners. Then no cap
// triangle at a moved point may cross the surface next to it (the exact test of the attempts); a
// crossing bans points and the moves start over. Points move one after
// another, each checked against the points moved before. [nv, nSplit): the split points, splitting
// newFrom's edges; later new vertices (chord midpoints) pin the ends of their chords. surface: the
// section's elements; nearBorder, tilted: as the attempt's cap check took them (tilted is set for the
// points moved); cap, border, borderSolid: the attempt's; chords: the chords it kept whole (edgeKey, sorted), which
// no new fan or region may take as an edge; inputNear: the input vertices (a point moves only where
// none is within rho of it). Appends the points moved to settled and sets settledCap to the cap with
// its new fans (same size, left empty where no fan changed).
struct Settling {
  double largestDistance = 0.0;  // of a moved point from the plane (mm)
  size_t newFans = 0;            // moved points whose fan was triangulated anew
  // The input corners within rho of the plane and of a point that had a place to go but that no place
  // held: where such a corner is on the plane, releasing it may free the point (a second cut tries that).
  std::vector<uint32_t> stuckAt;
};
Settling settleSplitPoints(std::vector<Vec3>& positions, uint32_t nv, uint32_t nSplit,
                           const std::vector<std::pair<uint32_t, uint32_t>>& newFrom, const std::vector<double>& dist,
                           double rho, const Vec3& n, const std::vector<Tri>& surface,
                           const std::vector<Tri>& nearBorder, const std::vector<Tri>& cap,
                           const std::vector<std::pair<uint32_t, uint32_t>>& border,
                           const std::vector<uint32_t>& borderSolid, const std::vector<uint64_t>& chords,
                           const InputVerticesNear& inputNear, const BandVertices& band, std::vector<uint8_t>& tilted,
                           std::vector<uint32_t>& settled, std::vector<Tri>& settledCap) {
  constexpr uint32_t kNone = 0xffffffffu;
  // The split points near an input corner of a triangle of theirs (one within rho of the plane: the
  // points are on it), but not at a chord.
  std::vector<uint32_t> slot(positions.size(), kNone);  // per such point: its index among them
  std::vector<uint32_t> points;
  for (const Tri& t : surface)
    for (uint32_t c : t)
      if (c < nv && std::abs(dist[c]) < rho)
        for (uint32_t v : t)
          if (v >= nv && v < nSplit && slot[v] == kNone && glm::length(positions[c] - positions[v]) < rho)
            slot[v] = uint32_t(points.size()), points.push_back(v);
  // And those near an input vertex that is no corner of theirs (another sheet of the surface close by).
  for (uint32_t v = nv; v < nSplit; ++v)
    if (slot[v] == kNone && band.any(positions[v])) slot[v] = uint32_t(points.size()), points.push_back(v);
  if (points.empty()) return {};
  for (size_t k = nSplit - nv; k < newFrom.size(); ++k)
    for (uint32_t end : {newFrom[k].first, newFrom[k].second})
      if (end < nSplit) slot[end] = kNone;
  const uint32_t nPoints = uint32_t(points.size());
  // Per split point, its surface and cap triangles (counted, then placed).
  auto incidence = [&](const std::vector<Tri>& tris, std::vector<uint32_t>& begin, std::vector<uint32_t>& at) {
    begin.assign(nPoints + 1, 0);
    for (const Tri& t : tris)
      for (uint32_t v : t)
        if (v < slot.size() && slot[v] != kNone) ++begin[slot[v] + 1];
    for (uint32_t i = 0; i < nPoints; ++i) begin[i + 1] += begin[i];
    at.resize(begin.back());
    std::vector<uint32_t> next(begin.begin(), begin.end() - 1);
    for (uint32_t t = 0; t < tris.size(); ++t)
      for (uint32_t v : tris[t])
        if (v < slot.size() && slot[v] != kNone) at[next[slot[v]]++] = t;
  };
  std::vector<uint32_t> surfaceBegin, surfaceAt;
  incidence(surface, surfaceBegin, surfaceAt);
  auto forEachInputCorner = [&](uint32_t i, auto&& f) {
    for (uint32_t k = surfaceBegin[i]; k < surfaceBegin[i + 1]; ++k)
      for (uint32_t c : surface[surfaceAt[k]])
        if (c < nv) f(c);
  };
  // Where each point may go: the points of its edge nearest it on either side (nearer first) that are at
  // least rho from every input corner of its surface triangles and from the band's input vertices within
  // 2 rho of it, and within rho of the plane, where there are such. The second is tried where the cap
  // does not hold the first (handle.off's plane 33 in the property test).
  std::vector<uint32_t> candidates;
  std::vector<std::array<Vec3, 2>> to(nPoints);
  std::vector<std::array<double, 2>> toDist(nPoints);
  std::vector<uint8_t> nPlaces(nPoints, 0), placeTaken(nPoints, 0);
  for (const uint32_t v : points) {
    const uint32_t i = slot[v];
    if (i == kNone) continue;  // at a chord
    const auto [a, b] = newFrom[v - nv];
    const Vec3 A = positions[a], E = positions[b] - A;
    const double now = glm::dot(positions[v] - A, E) / glm::dot(E, E);
    const std::array<double, 2> best = placesOnEdge(A, positions[b], dist[a], dist[b], rho, now, [&](auto&& f) {
      forEachInputCorner(i, [&](uint32_t c) { f(positions[c]); });
      band.forEachWithin(positions[v], 2.0 * rho, [&](const Vec3& p) { return f(p), true; });
    });
    for (const double t : best)
      if (t >= 0.0) {
        to[i][nPlaces[i]] = A + t * E;
        toDist[i][nPlaces[i]++] = dist[a] + t * (dist[b] - dist[a]);
      }
    if (nPlaces[i] > 0) candidates.push_back(v);
  }
  if (candidates.empty()) return {};
  auto turn = [&](const Vec3& a, const Vec3& b, const Vec3& c) { return turnSeenFrom(n, a, b, c); };
  // Whether segments pq and rs meet, seen along n (touching counts).
  auto meet = [&](const Vec3& p, const Vec3& q, const Vec3& r, const Vec3& s) {
    return !(turn(p, q, r) * turn(p, q, s) > 0.0) && !(turn(r, s, p) * turn(r, s, q) > 0.0);
  };
  auto strictlyIn = [&](const Vec3& z, const Vec3& a, const Vec3& b, const Vec3& c) {
    const double x = turn(a, b, z), y = turn(b, c, z), w = turn(c, a, z);
    return (x > 0.0 && y > 0.0 && w > 0.0) || (x < 0.0 && y < 0.0 && w < 0.0);
  };
  // For moves out of a fan, the border seen along n: each border vertex's coordinates in the plane,
  // kept as points move.
  Vec3 axisU, axisW;
  planeBasis(n, axisU, axisW);
  struct InPlane {
    double u, w;
  };
  std::vector<InPlane> inPlane;
  std::vector<uint32_t> solidAt;  // per border vertex, where the solids are capped each on its own: its solid
  auto project = [&](const Vec3& p) { return InPlane{glm::dot(p, axisU), glm::dot(p, axisW)}; };
  // The cap as the moves leave it (settledCap) and, per point, its triangles there. A fan that a move
  // would turn over is triangulated anew in its own triangles' places: its far corners stay.
  settledCap = cap;
  std::vector<std::vector<uint32_t>> capOf(nPoints);
  std::vector<uint32_t> rewrittenBy(cap.size(), kNone);  // per cap triangle: the point whose move rewrote it
  auto listCapTriangles = [&] {
    for (auto& list : capOf) list.clear();
    for (uint32_t c = 0; c < cap.size(); ++c)
      for (uint32_t v : cap[c])
        if (v < slot.size() && slot[v] != kNone) capOf[slot[v]].push_back(c);
  };
  listCapTriangles();
  auto at = [](const Tri& t, uint32_t v) { return t[0] == v ? 0 : (t[1] == v ? 1 : 2); };
  // What a crossing left of a point's move: free, only where its fan holds, or none.
  enum Ban : uint8_t { kFree, kKeepFan, kStay };
  std::vector<uint8_t> isMoved(positions.size(), 0), banned(nPoints, kFree);
  std::vector<uint32_t> moved;
  std::vector<Vec3> from(nPoints);  // where a moved point was
  std::vector<uint32_t> chain, corners;
  std::vector<Vec3> cornerAt;
  std::vector<std::pair<Vec3, Vec3>> mustBeAtQ;
  std::vector<Tri> fan;
  // Per vertex, its triangles in the attempt's cap (built when first needed); with the places rewritten
  // since (newPlaces), where the cap triangle at a directed edge is found.
  std::vector<uint32_t> capBegin, capAt, newPlaces;
  auto has = [](const Tri& t, uint32_t a, uint32_t b) {
    return (t[0] == a && t[1] == b) || (t[1] == a && t[2] == b) || (t[2] == a && t[0] == b);
  };
  auto capTriangleAt = [&](uint32_t a, uint32_t b) {  // the cap triangle with edge a b, or kNone
    if (capBegin.empty()) trianglesAtVertices(cap, positions.size(), capBegin, capAt);
    for (uint32_t k = capBegin[a]; k < capBegin[a + 1]; ++k)
      if (has(settledCap[capAt[k]], a, b)) return capAt[k];
    for (uint32_t c : newPlaces)
      if (has(settledCap[c], a, b)) return c;
    return kNone;
  };
  // Puts the triangles of fan (indices into corners, one per place) into the cap triangles places, for
  // v's move: the corners' lists of triangles follow, and the places join newPlaces.
  auto rewrite = [&](uint32_t v, const std::vector<uint32_t>& places) {
    for (uint32_t c : corners)
      if (c < slot.size() && slot[c] != kNone) {
        std::vector<uint32_t>& list = capOf[slot[c]];
        list.erase(std::remove_if(list.begin(), list.end(),
                                  [&](uint32_t x) { return std::count(places.begin(), places.end(), x); }),
                   list.end());
      }
    for (size_t k = 0; k < places.size(); ++k) {
      const Tri t{corners[fan[k][0]], corners[fan[k][1]], corners[fan[k][2]]};
      settledCap[places[k]] = t;
      rewrittenBy[places[k]] = v;
      for (uint32_t c : t)
        if (c < slot.size() && slot[c] != kNone) capOf[slot[c]].push_back(places[k]);
      newPlaces.push_back(places[k]);
    }
  };
  // Whether an input vertex lies within rho of point i's place k: asked once, through the tree.
  std::vector<std::array<int8_t, 2>> inputNearTo(nPoints, {-1, -1});
  auto nearInputAt = [&](uint32_t i, int k) {
    if (inputNearTo[i][k] < 0) inputNearTo[i][k] = inputNear.any(to[i][k]);
    return inputNearTo[i][k] == 1;
  };
  // Whether the new triangles (fan, of corners) with v at q cross a surface triangle at one of their
  // corners: the exact test of the rounds below, on them alone, so that a crossing costs this rewrite
  // only and not another round.
  std::vector<uint32_t> surfaceAtBegin, surfaceAtVertex;  // per vertex, its triangles in nearBorder
  std::vector<Tri> newTriangles, surfaceNearNew;
  std::vector<uint32_t> picked;
  auto newTrianglesCross = [&](uint32_t v, const Vec3& q, const std::vector<Tri>& tris) {
    if (surfaceAtBegin.empty()) trianglesAtVertices(nearBorder, positions.size(), surfaceAtBegin, surfaceAtVertex);
    newTriangles.clear(), surfaceNearNew.clear(), picked.clear();
    for (const Tri& t : tris) newTriangles.push_back({corners[t[0]], corners[t[1]], corners[t[2]]});
    for (uint32_t c : corners)
      for (uint32_t k = surfaceAtBegin[c]; k < surfaceAtBegin[c + 1]; ++k)
        if (std::count(picked.begin(), picked.end(), surfaceAtVertex[k]) == 0) picked.push_back(surfaceAtVertex[k]);
    for (uint32_t t : picked) surfaceNearNew.push_back(nearBorder[t]);
    const Vec3 p = positions[v];
    const uint8_t wasTilted = tilted[v];
    positions[v] = q, tilted[v] = 1;
    const bool crosses = detail::anyCapTriangleCrosses(positions, tilted, surfaceNearNew, newTriangles);
    positions[v] = p, tilted[v] = wasTilted;
    return crosses;
  };
  // Whether triangle t (of corners) has an edge that is a chord kept whole: it would have four triangles.
  auto takesChord = [&](const Tri& t) {
    for (int k = 0; k < 3; ++k)
      if (std::binary_search(chords.begin(), chords.end(), edgeKey(corners[t[k]], corners[t[(k + 1) % 3]])))
        return true;
    return false;
  };
  // Triangulates the polygon cornerAt (of corners, v at q) into fan: the triangulation with the largest
  // smallest angle, or where that crosses the surface at its corners, the one with the largest smallest
  // angle of those whose triangles each hold off it. No triangle takes a chord kept whole.
  std::vector<Tri> one(1);
  auto triangulateAnew = [&](uint32_t v, const Vec3& q, const std::vector<std::pair<Vec3, Vec3>>& keepAtQ) {
    auto noChord = [&](const Tri& t) { return !takesChord(t); };
    if (!triangulatePolygon(cornerAt, n, keepAtQ, fan, noChord)) return false;
    if (!newTrianglesCross(v, q, fan)) return true;
    return triangulatePolygon(cornerAt, n, keepAtQ, fan,
                              [&](const Tri& t) { return noChord(t) && (one[0] = t, !newTrianglesCross(v, q, one)); });
  };
  // Where q lies beyond v's fan, in the cap (its border edges cross the fan's far edges, or it is out of
  // the fan without crossing v's border edges): the fan grown by up to six rings of cap triangles
  // across its sides, until one holds q strictly inside, is triangulated anew with v at q, if it is a
  // polygon whose corners are all its vertices (no vertex inside) and stays simple so. The cap shrinks
  // at v, so the surface triangles at q cross the plane outside it. Where q lies out of the cap and no
  // new fan holds (keepAtQ: the old border edges at v, which only triangles at q may cover), the fan
  // grown by one ring, then two, up to six, until one such region is triangulated anew so. (The
  // property test: 16 new vertices near input ones with this, 19 without.)
  std::vector<uint32_t> region;
  std::vector<std::pair<uint32_t, uint32_t>> sides;
  int place = 0;  // which of its places the point being moved tries
  auto regrow = [&](uint32_t v, uint32_t i, const Vec3& q, const std::vector<std::pair<Vec3, Vec3>>& keepAtQ = {}) {
    if (banned[i] == kKeepFan) return false;
    // One ring more: the cap triangles across the region's edges (for the fan, across its far edges).
    auto grow = [&] {
      const size_t before = region.size();
      for (size_t k = 0; k < before; ++k)
        for (int e = 0; e < 3; ++e) {
          const uint32_t x = settledCap[region[k]][e], y = settledCap[region[k]][(e + 1) % 3];
          const uint32_t across = capTriangleAt(y, x);
          if (across != kNone && std::count(region.begin(), region.end(), across) == 0) region.push_back(across);
        }
    };
    auto holdsQ = [&] {
      for (const uint32_t c : region) {
        const Tri& t = settledCap[c];
        if (strictlyIn(q, positions[t[0]], positions[t[1]], positions[t[2]])) return true;
      }
      return false;
    };
    // The region's polygon with v at q, triangulated anew where q's sides cross none of the others.
    auto triangulateRegion = [&] {
      if (!regionPolygon(settledCap, region, v, sides, corners)) return false;
      const uint32_t first = corners[1], last = corners.back();
      for (const auto& [x, y] : sides)
        for (const uint32_t e : {first, last})
          if (x != v && y != v && x != e && y != e && meet(q, positions[e], positions[x], positions[y])) return false;
      cornerAt.clear();
      for (uint32_t c : corners) cornerAt.push_back(c == v ? q : positions[c]);
      return !nearInputAt(i, place) && triangulateAnew(v, q, keepAtQ);  // no input vertex near it, and one holds
    };
    region = capOf[i];
    grow();
    if (!keepAtQ.empty()) {
      // q out of the cap (the cap gains what keepAtQ bounds): each ring in turn, up to six.
      for (int layer = 1; !triangulateRegion(); ++layer) {
        if (layer == 6) return false;
        grow();
      }
    } else {
      for (int layer = 1; !holdsQ(); ++layer) {
        if (layer == 6) return false;  // six rings: 228 near vertices in the property test, 231 with three, as with 12
        grow();
      }
      if (!triangulateRegion()) return false;
    }
    rewrite(v, region);
    return true;
  };
  // Moves point v (of slot i) to its place (to[i][place]) where the cap holds it there: true if it moved.
  // A move that fails changes nothing.
  auto moveTo = [&](uint32_t v, uint32_t i) {
    const Vec3 p = positions[v], q = to[i][place];
    const std::vector<uint32_t>& mine = capOf[i];
    // The cap at v: one fan (v x y) counter-clockwise, from the border neighbour a0 to the other, ak.
    uint32_t a0 = kNone, ak = kNone;
    int starts = 0, ends = 0;
    bool inside = false, fits = true, rewritten = false;  // rewritten: a new fan or region at q
    for (const uint32_t c : mine) {
      const Tri& t = settledCap[c];
      const int r = at(t, v);
      const uint32_t x = t[(r + 1) % 3], y = t[(r + 2) % 3];
      fits &= turn(q, positions[x], positions[y]) > 0.0;
      inside |= strictlyIn(q, p, positions[x], positions[y]);
      bool xStarts = true, yEnds = true;
      for (const uint32_t m : mine) {
        const Tri& u = settledCap[m];
        const int ru = at(u, v);
        xStarts &= u[(ru + 2) % 3] != x;
        yEnds &= u[(ru + 1) % 3] != y;
      }
      if (xStarts) a0 = x, ++starts;
      if (yEnds) ak = y, ++ends;
    }
    if (!mine.empty()) {
      if (starts != 1 || ends != 1) return false;  // not one fan: the border passes v twice
      const Vec3 &A0 = positions[a0], &AK = positions[ak];
      // The new border edges q a0 and q ak meet neither the fan's far edges nor, where q is in the fan,
      // the other old border edge (bow: q is past one, and the quad a0 v ak q folds over).
      const bool bow = meet(q, A0, p, AK) || meet(q, AK, p, A0);
      bool clear = !(bow && inside);
      for (uint32_t k = 0; k < mine.size() && clear; ++k) {
        const Tri& t = settledCap[mine[k]];
        const int r = at(t, v);
        const uint32_t x = t[(r + 1) % 3], y = t[(r + 2) % 3];
        for (uint32_t e : {a0, ak})
          if (x != e && y != e) clear &= !meet(q, positions[e], positions[x], positions[y]);
      }
      if (!clear) {
        if (!(rewritten = regrow(v, i, q))) return false;
      } else if (!inside) {
        // Out of the fan, over a border edge at v (the cap lies left of v a0 and right of v ak): the cap
        // gains the quad a0 v ak q, which must hold no border vertex, nor may a border edge cross q a0
        // or q ak.
        const bool convex = turn(p, A0, AK) > 0.0;
        const bool overA0 = turn(p, A0, q) < 0.0;
        const bool overAK = turn(p, AK, q) > 0.0;
        if (!bow && !(convex ? overA0 || overAK : overA0 && overAK)) {
          if (!(rewritten = regrow(v, i, q))) return false;
        } else {
          if (inPlane.empty()) {
            inPlane.resize(positions.size());
            for (const auto& [x, y] : border) inPlane[x] = project(positions[x]), inPlane[y] = project(positions[y]);
            if (!borderSolid.empty()) {
              solidAt.resize(positions.size());
              for (size_t e = 0; e < border.size(); ++e) solidAt[border[e].first] = borderSolid[e];
            }
          }
          const bool splitAtVQ = bow || turn(p, q, A0) * turn(p, q, AK) < 0.0;
          const InPlane quad[4] = {project(p), project(q), inPlane[a0], inPlane[ak]};
          InPlane lo = quad[0], hi = quad[0];
          for (const InPlane& c : quad)
            lo = {std::min(lo.u, c.u), std::min(lo.w, c.w)}, hi = {std::max(hi.u, c.u), std::max(hi.w, c.w)};
          bool empty = true;
          for (size_t e = 0; e < border.size() && empty; ++e) {
            if (!borderSolid.empty() && borderSolid[e] != solidAt[v]) continue;  // another solid's cap
            const auto [x, y] = border[e];
            const InPlane &X = inPlane[x], &Y = inPlane[y];
            if (std::max(X.u, Y.u) < lo.u || std::min(X.u, Y.u) > hi.u || std::max(X.w, Y.w) < lo.w ||
                std::min(X.w, Y.w) > hi.w)
              continue;
            for (uint32_t z : {x, y})
              if (z != v && z != a0 && z != ak)
                empty &= !(splitAtVQ ? strictlyIn(positions[z], A0, p, q) || strictlyIn(positions[z], p, AK, q)
                                     : strictlyIn(positions[z], A0, p, AK) || strictlyIn(positions[z], A0, AK, q));
            for (uint32_t end : {a0, ak})
              if (x != v && y != v && x != end && y != end)
                empty &= !meet(q, positions[end], positions[x], positions[y]);
          }
          if (!empty) return false;
        }
      }
      if (!rewritten && !fits) {
        if (banned[i] == kKeepFan) return false;
        // The fan would turn over at q: triangulate the polygon q a0 ... ak anew (it is simple: q's
        // border edges cross none of its edges).
        chain.assign(1, a0);
        while (chain.back() != ak && chain.size() <= mine.size()) {
          const uint32_t x = chain.back();
          for (const uint32_t c : mine) {
            const Tri& t = settledCap[c];
            const int r = at(t, v);
            if (t[(r + 1) % 3] == x) chain.push_back(t[(r + 2) % 3]);
          }
          if (chain.back() == x) break;
        }
        if (chain.back() != ak || chain.size() != mine.size() + 1) return false;
        corners.assign(1, v);
        corners.insert(corners.end(), chain.begin(), chain.end());
        cornerAt.clear();
        for (uint32_t c : corners) cornerAt.push_back(c == v ? q : positions[c]);
        // Where the cap grows, the surface triangles at q cross the plane along a0 p and ak p, now inside
        // the cap: only triangles at q may cover them (they meet those surface triangles in an edge).
        mustBeAtQ.clear();
        if (!inside) mustBeAtQ = {{A0, p}, {AK, p}};
        if (nearInputAt(i, place)) return false;  // an input vertex near it
        if (triangulateAnew(v, q, mustBeAtQ))
          rewrite(v, std::vector<uint32_t>(mine));  // a copy: rewrite changes mine
        else if (!regrow(v, i, q, mustBeAtQ))
          return false;
        rewritten = true;
      }
    }
    if (!rewritten && nearInputAt(i, place)) return false;  // another input vertex near it
    moved.push_back(v);
    from[i] = p;
    positions[v] = q;
    if (!inPlane.empty()) inPlane[v] = project(q);
    tilted[v] = 1;
    isMoved[v] = 1;
    placeTaken[i] = uint8_t(place);
    return true;
  };
  auto moveAll = [&] {
    for (const uint32_t v : candidates) {
      const uint32_t i = slot[v];
      if (banned[i] == kStay) continue;
      for (place = 0; place < nPlaces[i] && !moveTo(v, i); ++place) {
      }
    }
  };
  auto undoAll = [&] {
    for (uint32_t v : moved) positions[v] = from[slot[v]], tilted[v] = 0, isMoved[v] = 0;
    moved.clear();
    inPlane.clear();
    if (!newPlaces.empty()) {
      for (uint32_t c : newPlaces) settledCap[c] = cap[c], rewrittenBy[c] = kNone;
      listCapTriangles();
      newPlaces.clear();
    }
  };
  // The cap and surface triangles at moved points against each other. A crossing at a new fan or region
  // leaves that point's fan as it was (it moves only where the fan holds), any other crossing keeps its
  // moved points where they were, and the moves start over. After eight rounds with crossings, none
  // moves (each round bans at least one point; the property test's cuts need at most three).
  for (int round = 0;; ++round) {
    moveAll();
    if (moved.empty() || cap.empty()) break;
    // Only the triangles with a corner in a moved point's triangle or in a new fan's can be in a pair.
    std::vector<uint8_t> nearMoved(positions.size(), 0);
    for (uint32_t v : moved) {
      const uint32_t i = slot[v];
      for (uint32_t k = surfaceBegin[i]; k < surfaceBegin[i + 1]; ++k)
        for (uint32_t c : surface[surfaceAt[k]]) nearMoved[c] = 1;
      for (uint32_t c : capOf[i])
        for (uint32_t x : settledCap[c]) nearMoved[x] = 1;
    }
    for (uint32_t c : newPlaces)
      for (uint32_t x : settledCap[c]) nearMoved[x] = 1;
    std::vector<Tri> capNear, surfaceNear;
    std::vector<uint32_t> capNearAt;
    std::vector<uint8_t> capIsNew, surfaceIsNew;
    auto isNew = [&](const Tri& t) { return isMoved[t[0]] || isMoved[t[1]] || isMoved[t[2]]; };
    for (uint32_t c = 0; c < cap.size(); ++c) {
      const Tri& t = settledCap[c];
      if (!nearMoved[t[0]] && !nearMoved[t[1]] && !nearMoved[t[2]]) continue;
      capNear.push_back(t), capNearAt.push_back(c);
      capIsNew.push_back(isNew(t) || rewrittenBy[c] != kNone);
    }
    for (const Tri& t : nearBorder)
      if (nearMoved[t[0]] || nearMoved[t[1]] || nearMoved[t[2]])
        surfaceNear.push_back(t), surfaceIsNew.push_back(isNew(t));
    const auto crossing =
        detail::crossingCapTriangles(positions, tilted, surfaceNear, capNear, &capIsNew, &surfaceIsNew, false);
    if (crossing.empty()) break;
    for (const auto& [c, t] : crossing) {
      if (const uint32_t by = rewrittenBy[capNearAt[c]]; by != kNone) {
        banned[slot[by]] = std::max(banned[slot[by]], uint8_t(kKeepFan));
        continue;
      }
      for (const Tri* tri : {&capNear[c], &surfaceNear[t]})
        for (uint32_t v : *tri)
          if (isMoved[v]) banned[slot[v]] = kStay;
    }
    undoAll();
    if (round == 7) break;
  }
  Settling result;
  for (uint32_t v : moved) {
    result.largestDistance = std::max(result.largestDistance, std::abs(toDist[slot[v]][placeTaken[slot[v]]]));
    settled.push_back(v);
  }
  std::vector<uint8_t> newFan(nPoints, 0);
  for (uint32_t c : newPlaces)
    if (!newFan[slot[rewrittenBy[c]]]) newFan[slot[rewrittenBy[c]]] = 1, ++result.newFans;
  if (result.newFans == 0) settledCap.clear();
  for (const uint32_t v : candidates)
    if (!isMoved[v])
      forEachInputCorner(slot[v], [&](uint32_t c) {
        if (std::abs(dist[c]) <= rho && glm::length(positions[c] - positions[v]) < rho &&
            std::find(result.stuckAt.begin(), result.stuckAt.end(), c) == result.stuckAt.end())
          result.stuckAt.push_back(c);
      });
  return result;
}

// Flips of cap edges, each to the other diagonal of the quad its two triangles make, logged so that they
// can be undone (and the triangles they replaced told to the capper). A flip is made only where the quad
// is convex seen along n and the other diagonal is no surface edge (isSurfaceEdge) nor cap edge.
class CapFlips {
 public:
  CapFlips(std::vector<Tri>& cap, const std::vector<Vec3>& positions, const Vec3& n,
           std::function<bool(uint32_t, uint32_t)> isSurfaceEdge)
      : cap_(cap), positions_(positions), n_(n), isSurfaceEdge_(std::move(isSurfaceEdge)) {
    trianglesAtVertices(cap, positions.size(), begin_, at_);
  }
  // The cap triangles with the edge a b: those at a as the cap was made, and those a flip rewrote (which
  // may have it now).
  std::vector<uint32_t> at(uint32_t a, uint32_t b) const {
    std::vector<uint32_t> found;
    forEachAt(a, b, [&](uint32_t c) {
      if (std::find(found.begin(), found.end(), c) == found.end()) found.push_back(c);
    });
    return found;
  }
  // f(c) for each of them, once or twice (a triangle a flip rewrote may come twice).
  template <class F>
  void forEachAt(uint32_t a, uint32_t b, F&& f) const {
    for (uint32_t k = begin_[a]; k < begin_[a + 1]; ++k)
      if (has(at_[k], a, b)) f(at_[k]);
    for (uint32_t c : touched_)
      if (has(c, a, b)) f(c);
  }
  // Flips the edge a b where it may; false where it may not (then nothing changes).
  bool flip(uint32_t a, uint32_t b) {
    const std::vector<uint32_t> two = at(a, b);
    if (two.size() != 2) return false;  // a border edge (or caps of several solids that overlap)
    uint32_t first = two[0], second = two[1];
    if (third(first, a, b) == kNone) std::swap(first, second);
    const uint32_t c = third(first, a, b), d = third(second, b, a);
    if (c == kNone || d == kNone || !(turn(d, b, c) > 0.0) || !(turn(c, a, d) > 0.0) || isSurfaceEdge_(c, d) ||
        !at(c, d).empty())
      return false;
    log_.emplace_back(first, cap_[first]), log_.emplace_back(second, cap_[second]);
    for (uint32_t k : {first, second})
      if (std::find(touched_.begin(), touched_.end(), k) == touched_.end()) touched_.push_back(k);
    cap_[first] = {a, d, c};
    cap_[second] = {d, b, c};
    return true;
  }
  // Puts tris into the cap triangles' places (logged as flips are).
  void rewrite(const std::vector<uint32_t>& places, const std::vector<Tri>& tris) {
    for (size_t k = 0; k < places.size(); ++k) {
      log_.emplace_back(places[k], cap_[places[k]]);
      if (std::find(touched_.begin(), touched_.end(), places[k]) == touched_.end()) touched_.push_back(places[k]);
      cap_[places[k]] = tris[k];
    }
  }
  // Triangulates anew the cap triangles region, grown by a ring of the cap triangles across its edges, then
  // another, up to rings (stopping where it would have more than maxCorners corners), at the first ring
  // where it makes one simple polygon that allows it: the largest smallest angle among the triangulations
  // whose diagonals are no surface edge nor a cap edge outside the region, and whose triangles holds (if
  // given) accepts. True where one was made (logged as flips are; region: the places rewritten).
  bool triangulateRegion(std::vector<uint32_t>& region, int rings, uint32_t maxCorners,
                         const std::function<bool(const Tri&)>& holds) {
    auto inRegion = [&](uint32_t d) { return std::find(region.begin(), region.end(), d) != region.end(); };
    for (int ring = 0; ring < rings; ++ring) {
      for (size_t k = 0, before = region.size(); k < before; ++k)
        for (int e = 0; e < 3; ++e)
          forEachAt(cap_[region[k]][e], cap_[region[k]][(e + 1) % 3], [&](uint32_t d) {
            if (!inRegion(d)) region.push_back(d);
          });
      if (region.size() + 2 > maxCorners) return false;  // a polygon of m corners has m - 2 triangles
      if (!regionPolygon(cap_, region, kAnyCorner, sides_, corners_)) continue;
      const uint32_t m = uint32_t(corners_.size());
      cornerAt_.clear();
      for (uint32_t x : corners_) cornerAt_.push_back(positions_[x]);
      auto allowed = [&](const Tri& local) {
        for (int k = 0; k < 3; ++k) {
          const uint32_t i = local[k], j = local[(k + 1) % 3];
          if ((i + 1) % m == j || (j + 1) % m == i) continue;
          const uint32_t x = corners_[i], y = corners_[j];
          if (isSurfaceEdge_(x, y)) return false;
          bool outside = false;
          forEachAt(x, y, [&](uint32_t d) { outside |= !inRegion(d); });
          if (outside) return false;
        }
        return !holds || holds({corners_[local[0]], corners_[local[1]], corners_[local[2]]});
      };
      if (!triangulatePolygon(cornerAt_, n_, {}, fan_, allowed)) continue;
      for (Tri& f : fan_) f = {corners_[f[0]], corners_[f[1]], corners_[f[2]]};
      rewrite(region, fan_);
      return true;
    }
    return false;
  }
  // The flips and rewrites so far, as (cap triangle, what it was): two entries per flip.
  const std::vector<std::pair<uint32_t, Tri>>& log() const { return log_; }
  // Undoes the flips after the first mark entries of the log.
  void undoTo(size_t mark) {
    for (; log_.size() > mark; log_.pop_back()) cap_[log_.back().first] = log_.back().second;
  }

 private:
  static constexpr uint32_t kNone = 0xffffffffu;
  bool has(uint32_t c, uint32_t x, uint32_t y) const {
    const Tri& t = cap_[c];
    return (t[0] == x || t[1] == x || t[2] == x) && (t[0] == y || t[1] == y || t[2] == y);
  }
  uint32_t third(uint32_t t, uint32_t x, uint32_t y) const {  // the corner after x y in t, if t runs x y
    for (int i = 0; i < 3; ++i)
      if (cap_[t][i] == x && cap_[t][(i + 1) % 3] == y) return cap_[t][(i + 2) % 3];
    return kNone;
  }
  double turn(uint32_t a, uint32_t b, uint32_t c) const {
    return turnSeenFrom(n_, positions_[a], positions_[b], positions_[c]);
  }
  std::vector<Tri>& cap_;
  const std::vector<Vec3>& positions_;
  Vec3 n_;
  std::function<bool(uint32_t, uint32_t)> isSurfaceEdge_;
  std::vector<uint32_t> begin_, at_;           // the cap triangles at each vertex, as the cap was made
  std::vector<std::pair<uint32_t, Tri>> log_;  // the flips kept so far
  std::vector<uint32_t> touched_;              // the triangles a flip rewrote, kept or undone
  std::vector<uint32_t> corners_;              // triangulateRegion's, kept for the next call
  std::vector<std::pair<uint32_t, uint32_t>> sides_;
  std::vector<Vec3> cornerAt_;
  std::vector<Tri> fan_;
};

// A cap triangle that crosses the surface next to it (at a vertex up to rho off the plane) may hold once an
// edge of it is flipped to the other diagonal of its quad: convex seen along n, the diagonal no surface
// edge (isSurfaceEdge) nor cap edge. The cap then reaches the tilted vertex from other corners. Each
// crossing pair's cap triangle tries its edges in turn, and where the new triangles still cross, their
// edges in turn (up to kFlipDepth flips in a row); the first chain of flips after which no triangle it
// made crosses a surface triangle it touches is kept. Triangles flipped for one pair are not flipped
// for another. Then for each pair no flip held, the cap triangles around its cap triangle (it and one ring,
// then two, up to kRegionRings, while the region has at most kRegionCorners corners) are triangulated
// anew: the largest smallest angle among the triangulations whose triangles each cross no surface
// triangle at their corners and whose diagonals are no surface edge nor a cap edge outside the region.
// Returns the pairs left, whose cap triangles did not change; appends to replaced the triangles the flips
// and regions replaced, sets flipped per cap triangle they changed, and adds the flips kept to flips and
// the regions to regions.
constexpr int kFlipDepth = 2;
// Over the property test's cuts: with 3 rings and 12 corners 21 cuts release (38 vertices), against 46
// without the regions; 17 with 5 rings, but the 1M skull's small piece took 5.5 ms rather than 2.1; 24
// with 10 corners, 30 with 8.
constexpr int kRegionRings = 3;
constexpr uint32_t kRegionCorners = 12;
std::vector<std::pair<uint32_t, uint32_t>> flipCapOffSurface(
    const std::vector<Vec3>& positions, const Vec3& n, const std::vector<uint8_t>& tilted,
    const std::vector<Tri>& surface, const std::function<bool(uint32_t, uint32_t)>& isSurfaceEdge,
    std::vector<Tri>& cap, const std::vector<std::pair<uint32_t, uint32_t>>& crossing, std::vector<Tri>& replaced,
    std::vector<uint8_t>& flipped, size_t& flips, size_t& regions) {
  CapFlips flipper(cap, positions, n, isSurfaceEdge);
  std::vector<uint32_t> surfaceBegin, surfaceAt;
  trianglesAtVertices(surface, positions.size(), surfaceBegin, surfaceAt);
  flipped.assign(cap.size(), 0);
  const auto& log = flipper.log();
  // Flips edge e of cap triangle c where it may, unless that changes a triangle flipped for another pair.
  auto flipEdge = [&](uint32_t c, int e) {
    const uint32_t a = cap[c][e], b = cap[c][(e + 1) % 3];
    for (uint32_t k : flipper.at(a, b))
      if (flipped[k]) return false;
    return flipper.flip(a, b);
  };
  // Whether the cap triangles flipped since mark cross no surface triangle they touch.
  std::vector<uint32_t> ids;
  std::vector<Tri> capPart, surfacePart;
  auto holdsSince = [&](size_t mark) {
    ids.clear(), capPart.clear(), surfacePart.clear();
    for (size_t k = mark; k < log.size(); ++k)
      if (std::find(ids.begin(), ids.end(), log[k].first) == ids.end()) ids.push_back(log[k].first);
    for (uint32_t c : ids) {
      capPart.push_back(cap[c]);
      for (uint32_t v : cap[c])
        for (uint32_t m = surfaceBegin[v]; m < surfaceBegin[v + 1]; ++m)
          if (std::find(surfacePart.begin(), surfacePart.end(), surface[surfaceAt[m]]) == surfacePart.end())
            surfacePart.push_back(surface[surfaceAt[m]]);
    }
    return !detail::anyCapTriangleCrosses(positions, tilted, surfacePart, capPart);
  };
  // Tries the flips of c's edges, and after each the flips of the two triangles it made (depth: the flips
  // made so far in the chain that began at log[chain]).
  std::function<bool(uint32_t, int, size_t)> fix = [&](uint32_t c, int depth, size_t chain) {
    for (int e = 0; e < 3; ++e) {
      const size_t mark = log.size();
      if (!flipEdge(c, e)) continue;
      if (holdsSince(chain)) return true;
      const uint32_t made[2] = {log[mark].first, log[mark + 1].first};
      if (depth + 1 < kFlipDepth)
        for (uint32_t k : made)
          if (fix(k, depth + 1, chain)) return true;
      flipper.undoTo(mark);
    }
    return false;
  };
  std::vector<std::pair<uint32_t, uint32_t>> left;
  for (const auto& [c, t] : crossing) {
    if (flipped[c]) continue;  // flipped for a pair before, and checked then
    const size_t chain = log.size();
    if (!fix(c, 0, chain)) {
      left.emplace_back(c, t);
      continue;
    }
    flips += (log.size() - chain) / 2;
    for (size_t k = chain; k < log.size(); ++k) flipped[log[k].first] = 1, replaced.push_back(log[k].second);
  }
  // The cap around cap triangle c triangulated anew where that holds (see above): a triangle holds where it
  // crosses no surface triangle at its corners, tested once per triangle (by its sorted corners).
  std::map<Tri, bool> holdsOff;
  std::vector<Tri> one(1);
  auto holds = [&](const Tri& t) {
    Tri key = t;
    std::sort(key.begin(), key.end());
    const auto [at, fresh] = holdsOff.emplace(key, false);
    if (fresh) {
      surfacePart.clear();
      for (uint32_t v : t)
        for (uint32_t k = surfaceBegin[v]; k < surfaceBegin[v + 1]; ++k) surfacePart.push_back(surface[surfaceAt[k]]);
      one[0] = t;
      at->second = !detail::anyCapTriangleCrosses(positions, tilted, surfacePart, one);
    }
    return at->second;
  };
  std::vector<uint32_t> region;
  auto triangulateAround = [&](uint32_t c) {
    region.assign(1, c);
    if (!flipper.triangulateRegion(region, kRegionRings, kRegionCorners, holds)) return false;
    for (size_t k = log.size() - region.size(); k < log.size(); ++k)
      replaced.push_back(log[k].second), flipped[log[k].first] = 1;
    ++regions;
    return true;
  };
  std::vector<std::pair<uint32_t, uint32_t>> kept;
  for (const auto& [c, t] : left)
    if (!flipped[c] && !triangulateAround(c)) kept.emplace_back(c, t);
  left.clear();
  for (const auto& pair : kept)
    if (!flipped[pair.first]) left.push_back(pair);
  return left;
}

// One attempt at the cut of the section. Vertices in released (local ids) are not snapped to the
// plane even within rho. When the cap would cross the surface next to it where no flip of cap edges
// holds it off (flipCapOffSurface), or the projected border folds within rho (crossing edges with a
// vertex off the plane), returns nothing and fills
// retry with the vertices to release, and sets leftAsItWas when a crossing pair has none of them (the
// next attempt must then test every pair). capper keeps the last attempt's cap; changed (null: all)
// marks the local input vertices whose triangles may differ from the last attempt's, so that only pairs
// with a cap or surface triangle that changed are tested again. restarts: how often this attempt began again
// with lone flat triangles moved to the other side (once at most).
std::optional<SectionCut> attempt(Section& s, const CutTarget& target, const InputVerticesNear& inputNear,
                                  const Vec3& n, double rho, bool capped, const std::vector<uint8_t>& released,
                                  size_t nReleased, bool releaseAll, SectionCapper& capper,
                                  const std::vector<uint8_t>* changed, std::vector<uint32_t>& retry, bool& leftAsItWas,
                                  PlaneCutReport& report, std::map<std::string, double>& timings, int restarts = 0) {
  const double tAttempt = nowMs();
  const engine::Components& inputComponents = target.components();
  SectionCut out;
  report.releasedVertices = nReleased;
  // Counted anew by each attempt, and by a restart of one.
  report.straddlingTriangles = report.collapsedEdges = report.capFlips = report.capRegions = report.chordsFlipped = 0;
  const uint32_t nv = s.nInput;
  std::vector<Vec3>& positions = s.positions;
  const std::vector<double>& dist = s.dist;

  // === Label every section vertex above (+1), below (-1) or on the plane (0).
  std::vector<int8_t> label(nv);
  for (uint32_t v = 0; v < nv; ++v) {
    label[v] = dist[v] > rho ? 1 : (dist[v] < -rho ? -1 : 0);
    if (label[v] == 0 && dist[v] != 0.0 && (releaseAll || released[v])) {
      label[v] = dist[v] > 0 ? 1 : -1;
      report.releasedVertices += !released[v];  // releaseAll
    }
  }
  const double t1 = nowMs();

  // === Split: each edge from above to below once, each straddling triangle into two or three.
  constexpr uint32_t kNoVertex = 0xffffffffu;
  positions.resize(nv);                             // an earlier attempt may have appended to them
  detail::FlatMap<uint64_t, uint32_t> splitVertex;  // at most two split edges per section triangle
  splitVertex.reset(2 * s.triangles.size());
  std::vector<std::pair<uint32_t, uint32_t>> newFrom;  // per new vertex, the edge it splits
  // Per local input vertex: a released vertex that an edge of it is split at, rather than at a new vertex
  // (collapsed on it): the edge has no point within rho of the plane that is rho from both its ends, the
  // split point came within rho of this end, and it may be a border vertex (within rho of the plane, and
  // no crossing of the cap at it made it go back: released 2).
  std::vector<uint8_t> collapsed(nv, 0);
  auto collapsesOn = [&](uint32_t a, uint32_t b, const Vec3& point) {
    auto may = [&](uint32_t v) {
      return !releaseAll && released[v] == 1 && std::abs(dist[v]) <= rho && glm::length(positions[v] - point) < rho;
    };
    if (!may(a) && !may(b)) return kNoVertex;
    const double now = glm::dot(point - positions[a], positions[b] - positions[a]) /
                       glm::dot(positions[b] - positions[a], positions[b] - positions[a]);
    if (placesOnEdge(positions[a], positions[b], dist[a], dist[b], rho, now,
                     [&](auto&& f) { f(positions[a]), f(positions[b]); })[0] >= 0.0)
      return kNoVertex;
    if (!may(b) || (may(a) && std::abs(dist[a]) <= std::abs(dist[b]))) return a;
    return b;
  };
  auto splitPoint = [&](uint32_t a, uint32_t b) {
    const auto [vertex, inserted] = splitVertex.emplace(edgeKey(a, b), uint32_t(positions.size()));
    if (inserted) {
      // The same point from both triangles: interpolate from the vertex of smaller input index.
      const bool aFirst = s.globalOf[a] < s.globalOf[b];
      const uint32_t lo = aFirst ? a : b, hi = aFirst ? b : a;
      const double t = std::clamp(dist[lo] / (dist[lo] - dist[hi]), 0.0, 1.0);
      const Vec3 point = positions[lo] + t * (positions[hi] - positions[lo]);
      if (const uint32_t end = collapsesOn(a, b, point); end != kNoVertex) {
        collapsed[end] = 1, ++report.collapsedEdges;
        return *vertex = end;
      }
      newFrom.emplace_back(a, b);
      positions.push_back(point);
    }
    return *vertex;
  };
  std::vector<Tri>& tris = out.tris;
  std::vector<int8_t>& side = out.side;
  std::vector<uint32_t>& parent = out.parent;
  std::vector<char>& isNew = out.isNew;
  const size_t expected = 2 * s.triangles.size();  // a straddling triangle gives two or three
  tris.reserve(expected), side.reserve(expected), parent.reserve(expected), isNew.reserve(expected);
  auto emit = [&](const Tri& t, int8_t sd, uint32_t from, bool created) {
    tris.push_back(t);
    side.push_back(sd);
    parent.push_back(from);
    isNew.push_back(created);
  };
  // Emits the polygon of corners (split points collapsed on a corner repeat it) as triangles on side sd:
  // none where fewer than three corners are left, the input triangle itself where it is all that is.
  auto emitPart = [&](std::initializer_list<uint32_t> corners, int8_t sd, uint32_t from) {
    uint32_t c[4];
    int m = 0;
    for (uint32_t x : corners)
      if (m == 0 || c[m - 1] != x) c[m++] = x;
    if (m > 1 && c[m - 1] == c[0]) --m;
    if (m == 3) emit({c[0], c[1], c[2]}, sd, from, c[0] >= nv || c[1] >= nv || c[2] >= nv);
    if (m != 4) return;
    // p v1 v2 q with p or q collapsed on the lone corner v0: the other split point lies on the side
    // between its neighbours, and the diagonal starts at it.
    const int k = c[0] < nv ? 3 : 0;
    emit({c[k], c[(k + 1) % 4], c[(k + 2) % 4]}, sd, from, true);
    emit({c[k], c[(k + 2) % 4], c[(k + 3) % 4]}, sd, from, true);
  };
  std::vector<std::pair<uint32_t, uint32_t>> flatElements;  // (element, section triangle) wholly within rho
  for (size_t k = 0; k < s.triangles.size(); ++k) {
    const Tri& tri = s.local[k];
    const uint32_t t = s.triangles[k];
    const int8_t l[3] = {label[tri[0]], label[tri[1]], label[tri[2]]};
    const bool hasAbove = l[0] > 0 || l[1] > 0 || l[2] > 0, hasBelow = l[0] < 0 || l[1] < 0 || l[2] < 0;
    if (!(hasAbove && hasBelow)) {
      int8_t sd = hasAbove ? 1 : -1;
      if (!hasAbove && !hasBelow) {  // within rho of the plane: the side with more of its area
        int8_t& byArea = s.sideByArea[k];
        if (byArea == 0) {
          const Vec3 p[3] = {positions[tri[0]], positions[tri[1]], positions[tri[2]]};
          const double d[3] = {dist[tri[0]], dist[tri[1]], dist[tri[2]]};
          byArea = areaAbove(p, d) >= 0.5 * engine::triangleArea(target.mesh(), t) ? 1 : -1;
        }
        sd = byArea;
      }
      if (!hasAbove && !hasBelow) flatElements.emplace_back(uint32_t(tris.size()), uint32_t(k));
      emit(tri, sd, t, false);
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
      if (p < nv) {
        emitPart({v0, v1, p}, label[v1], t), emitPart({v0, p, v2}, label[v2], t);
        continue;
      }
      emit({v0, v1, p}, label[v1], t, true);
      emit({v0, p, v2}, label[v2], t, true);
    } else {
      const uint32_t p = splitPoint(v0, v1), q = splitPoint(v0, v2);
      if (p < nv || q < nv) {
        emitPart({v0, p, q}, label[v0], t), emitPart({p, v1, v2, q}, label[v1], t);
        continue;
      }
      emit({v0, p, q}, label[v0], t, true);
      // The quad p v1 v2 q: its Delaunay diagonal (the one with the larger smallest angle).
      if (diagonalFromFirstIsDelaunay(positions[p], positions[v1], positions[v2], positions[q])) {
        emit({p, v1, v2}, label[v1], t, true);
        emit({p, v2, q}, label[v1], t, true);
      } else {
        emit({p, v1, q}, label[v1], t, true);
        emit({q, v1, v2}, label[v1], t, true);
      }
    }
  }
  report.splitEdges = positions.size() - nv;
  const uint32_t nSplit = uint32_t(positions.size());  // [nv, nSplit): the split points
  const double t2 = nowMs();

  // === The border edges between the sides, chained into loops.
  auto onPlane = [&](uint32_t v) { return v >= nv || label[v] == 0 || collapsed[v]; };
  // An input vertex a later attempt can release: on the plane here, and off it.
  auto releasable = [&](uint32_t v) { return v < nv && dist[v] != 0.0 && std::abs(dist[v]) <= rho && !released[v]; };
  // How many new vertices within rho of v releasing it would make: its edges to vertices on the other
  // side that the plane meets within rho of it, by the labels as they stand (with the vertices chosen
  // for release in this attempt on their sides). (All triangles at v are section triangles.)
  auto nearSplitsOf = [&](uint32_t v) {
    if (s.trianglesBegin.empty()) trianglesAtVertices(s.local, nv, s.trianglesBegin, s.trianglesAt);
    int count = 0;
    for (uint32_t k = s.trianglesBegin[v]; k < s.trianglesBegin[v + 1]; ++k) {
      const Tri& t = s.local[s.trianglesAt[k]];
      const uint32_t w = t[0] == v ? t[1] : (t[1] == v ? t[2] : t[0]);  // each edge at v once
      if (label[w] == 0 || (label[w] > 0) == (dist[v] > 0)) continue;
      count += dist[v] / (dist[v] - dist[w]) * glm::length(positions[w] - positions[v]) < rho;
    }
    return count;
  };
  // Of the given vertices, the releasable one to release, or kNoVertex: the one with the fewest
  // nearSplitsOf, then one of the first nFirst, then the one furthest from the plane (its tilt moves the
  // cap or the surface most).
  auto toRelease = [&](std::initializer_list<uint32_t> vertices, size_t nFirst) {
    uint32_t best = kNoVertex;
    std::tuple<int, bool, double> bestKey;
    size_t k = 0;
    for (uint32_t v : vertices) {
      const bool first = k++ < nFirst;
      if (!releasable(v)) continue;
      const std::tuple<int, bool, double> key{nearSplitsOf(v), !first, -std::abs(dist[v])};
      if (best == kNoVertex || key < bestKey) best = v, bestKey = key;
    }
    return best;
  };
  // Names v for the next attempt to release, and labels it on its side now, so that the choices after it
  // in this attempt count the edges its release makes cross.
  auto release = [&](uint32_t v) {
    retry.push_back(v);
    label[v] = dist[v] > 0 ? 1 : -1;
  };
  // Where a vertex an edge collapsed on is one of the given ones, names it for the next attempt to split
  // its edges at new vertices again (the caller marks it released 2), rather than release another.
  auto uncollapse = [&](std::initializer_list<uint32_t> vertices) {
    for (uint32_t v : vertices)
      if (v < nv && collapsed[v]) {
        if (std::find(retry.begin(), retry.end(), v) == retry.end()) retry.push_back(v);
        return true;
      }
    return false;
  };
  // Every use of an edge between two vertices on the plane, then per edge its uses by each side.
  struct BandUse {
    int8_t side;
    uint32_t from, to, element;  // as the triangle runs the edge; the triangle
  };
  struct EdgeUse {
    uint64_t key = 0;
    int above = 0, below = 0;
    uint32_t from = 0, to = 0;  // as the above triangle runs it
    uint32_t parent = 0;        // the input triangle of the above triangle
  };
  std::vector<std::pair<uint64_t, BandUse>> bandUses;
  std::vector<EdgeUse> bandEdges;
  for (size_t t = 0; t < tris.size(); ++t) {
    const Tri& tri = tris[t];
    if (int(onPlane(tri[0])) + onPlane(tri[1]) + onPlane(tri[2]) < 2) continue;
    for (int i = 0; i < 3; ++i) {
      const uint32_t a = tri[i], b = tri[(i + 1) % 3];
      if (onPlane(a) && onPlane(b)) bandUses.push_back({edgeKey(a, b), {side[t], a, b, uint32_t(t)}});
    }
  }
  sortByEdge(bandUses, positions.size());
  for (size_t i = 0; i < bandUses.size(); ++i) {
    if (i == 0 || bandUses[i].first != bandUses[i - 1].first) bandEdges.push_back({bandUses[i].first});
    EdgeUse& e = bandEdges.back();
    const BandUse& u = bandUses[i].second;
    if (u.side > 0) {
      ++e.above;
      e.from = u.from;
      e.to = u.to;
      e.parent = parent[u.element];
    } else {
      ++e.below;
    }
  }
  // Groups of triangles wholly within rho of the plane that only border edges join to their side
  // (lone groups): where the cap covers such a group, the two make a piece of next to no volume.
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> loneGroups;  // as flatElements
  if (!flatElements.empty()) {
    constexpr uint32_t kNotFlat = 0xffffffffu;
    std::vector<uint32_t> group(tris.size(), kNotFlat);
    for (const auto& [e, k] : flatElements) group[e] = e;
    auto root = [&](uint32_t x) {
      while (group[x] != x) x = group[x] = group[group[x]];
      return x;
    };
    // Anchored: joined on its side to a triangle with a corner off the plane. A flat triangle's edges
    // all have both ends on the plane, so every join of one is through a band edge.
    std::vector<uint8_t> anchored(tris.size(), 0);
    for (size_t i = 0, j = 0; i < bandUses.size(); i = j) {
      while (j < bandUses.size() && bandUses[j].first == bandUses[i].first) ++j;
      for (size_t a = i; a < j; ++a)
        for (size_t b = a + 1; b < j; ++b) {
          const BandUse &x = bandUses[a].second, &y = bandUses[b].second;
          if (x.side != y.side) continue;
          const bool flatX = group[x.element] != kNotFlat, flatY = group[y.element] != kNotFlat;
          if (flatX && flatY)
            group[root(x.element)] = root(y.element);
          else if (flatX)
            anchored[x.element] = 1;
          else if (flatY)
            anchored[y.element] = 1;
        }
    }
    for (const auto& [e, k] : flatElements) anchored[root(e)] |= anchored[e];
    std::map<uint32_t, size_t> indexOf;
    for (const auto& [e, k] : flatElements)
      if (!anchored[root(e)]) {
        auto [it, fresh] = indexOf.emplace(root(e), loneGroups.size());
        if (fresh) loneGroups.emplace_back();
        loneGroups[it->second].emplace_back(e, k);
      }
  }
  // The border: edges between an above and a below triangle, as the above side runs them. Where the
  // plane touches a saddle, a vertex carries two passages of the border; that is allowed (each part
  // gets one copy of the vertex per fan), but every border vertex must be entered as often as it is left.
  std::vector<std::pair<uint32_t, uint32_t>> border;
  std::vector<uint32_t> borderComponent;  // the input component each border edge belongs to
  std::vector<uint32_t> borderVertices;
  std::vector<int> balance(positions.size(), 0);  // out - in
  std::vector<uint8_t> isBorder(positions.size(), 0), outDegree(positions.size(), 0);
  for (const EdgeUse& e : bandEdges) {
    if (e.above != 1 || e.below != 1) continue;
    border.emplace_back(e.from, e.to);
    borderComponent.push_back(inputComponents.ofTriangle[e.parent]);
    for (uint32_t v : {e.from, e.to})
      if (!isBorder[v]) isBorder[v] = 1, borderVertices.push_back(v);
    ++balance[e.from];
    --balance[e.to];
    out.saddle |= ++outDegree[e.from] > 1;
  }
  for (uint32_t v : borderVertices)
    if (balance[v] != 0 && capped)
      throw CutError("a border of the section does not close near (" + std::to_string(positions[v].x) + ", " +
                     std::to_string(positions[v].y) + ", " + std::to_string(positions[v].z) + ")");
  auto onBorder = [&](uint32_t v) { return v < isBorder.size() && isBorder[v]; };

  const double t3 = nowMs();

  // === Cap the section: one triangulation, used by both sides with opposite orientations.
  std::vector<Tri>& cap = out.cap;
  std::vector<uint8_t> capIsNew;
  if (capped && !border.empty()) {
    // One triangulation of the whole section first: nested loops (outer and inner table) are holes and
    // islands of each other. If the loops cross, the input holds several solids that overlap (separate
    // bones of one segmentation): cap each solid on its own, a cavity going with the solid around it.
    try {
      cap = capper.cap(positions, border, &capIsNew);
    } catch (const engine::GeometryError&) {
      capIsNew.clear();
      std::map<uint32_t, std::vector<std::pair<uint32_t, uint32_t>>> bySolid;
      std::map<uint32_t, uint32_t> solidOf;
      for (size_t i = 0; i < border.size(); ++i) {
        auto [it, fresh] = solidOf.emplace(borderComponent[i], 0);
        if (fresh) it->second = solidOfComponent(target, borderComponent[i]);
        bySolid[it->second].push_back(border[i]);
        out.borderSolid.push_back(it->second);
      }
      for (const auto& [id, edges] : bySolid) {
        try {
          const std::vector<Tri> part = capSection(positions, edges, n);
          cap.insert(cap.end(), part.begin(), part.end());
        } catch (const engine::GeometryError& e) {
          // Where the border folds within rho (crossing edges with a vertex off the plane), release
          // one such vertex of each pair and cut again, rather than every vertex off the plane at the
          // last attempt.
          for (const auto& [x, y] : crossingBorderEdges(positions, edges, n)) {
            if (uncollapse({edges[x].first, edges[x].second, edges[y].first, edges[y].second})) continue;
            const uint32_t v = toRelease({edges[x].first, edges[x].second, edges[y].first, edges[y].second}, 4);
            if (v != kNoVertex) release(v);
          }
          if (retry.empty()) throw CutError(std::string(e.what()) + "; move the plane by more than rho");
          leftAsItWas = true;  // no cap to compare the next one with
          return std::nullopt;
        }
      }
    }
  }
  const double tCapped = nowMs();
  auto bandEdgeAt = [&](uint32_t a, uint32_t b) -> const EdgeUse* {  // bandEdges are in key order
    const uint64_t key = edgeKey(a, b);
    const auto it = std::lower_bound(bandEdges.begin(), bandEdges.end(), key,
                                     [](const EdgeUse& e, uint64_t k) { return e.key < k; });
    return it != bandEdges.end() && it->key == key ? &*it : nullptr;
  };
  auto isBandEdge = [&](uint32_t a, uint32_t b) { return bandEdgeAt(a, b) != nullptr; };
  auto isBorderEdge = [&](uint32_t a, uint32_t b) {
    const EdgeUse* e = bandEdgeAt(a, b);
    return e && e->above == 1 && e->below == 1;
  };
  // The section triangles wholly within rho of the plane at the chord a b whose two other edges are
  // border edges (ears of the border), in flatEars: they go to the other side, and the attempt begins
  // again, so that the border runs along the chord instead of around them. True if there was one.
  std::vector<uint32_t> flatEars;
  auto earsAt = [&](uint32_t a, uint32_t b) {
    const size_t before = flatEars.size();
    for (const auto& [e, k] : flatElements)
      for (int i = 0; i < 3; ++i) {
        const uint32_t x = tris[e][i], y = tris[e][(i + 1) % 3], c = tris[e][(i + 2) % 3];
        if (edgeKey(x, y) == edgeKey(a, b) && isBorderEdge(x, c) && isBorderEdge(y, c)) flatEars.push_back(k);
      }
    return flatEars.size() > before;
  };

  // Chords: an edge inside one side whose two ends are both on the border. Where the cap takes the
  // same two vertices as one of its edges, that edge would have three triangles. If the cap's two
  // triangles at it make a convex quad seen along n (or do once a side of the quad is flipped), the cap
  // takes the quad's other diagonal instead (unless that is an edge of the surface or of the cap
  // already); else the chord is split at its midpoint (it stays within rho of the plane, the surface is
  // unchanged), which a chord shorter than 2 rho puts within rho of an input vertex, and a longer one may
  // put near a third corner. The others stay whole, and settling makes no cap edge of them (out.chords).
  // (Flipping only chords shorter than 2 rho left 54 new vertices near input ones over the property
  // test, against 50; flipping no side first, 49 against 38.)
  if (capped) {
    std::vector<uint64_t> chords;
    for (const EdgeUse& e : bandEdges) {
      const uint32_t a = uint32_t(e.key >> 32), b = uint32_t(e.key & 0xffffffffu);
      if (!(e.above == 1 && e.below == 1) && onBorder(a) && onBorder(b)) chords.push_back(e.key);
    }
    std::optional<CapFlips> flips;
    if (!chords.empty()) flips.emplace(cap, positions, n, isBandEdge);
    // Where the chord's quad is not convex (or its other diagonal is taken), flipping one of the quad's
    // sides first may make it so; that flip is undone where the chord's still fails.
    auto flipWithASideFirst = [&](uint32_t a, uint32_t b) {
      std::vector<std::pair<uint32_t, uint32_t>> sides;
      for (uint32_t c : flips->at(a, b))
        for (int i = 0; i < 3; ++i) {
          const uint32_t x = cap[c][i], y = cap[c][(i + 1) % 3];
          if (edgeKey(x, y) != edgeKey(a, b)) sides.emplace_back(x, y);
        }
      for (const auto& [x, y] : sides) {
        const size_t mark = flips->log().size();
        if (!flips->flip(x, y)) continue;
        if (flips->flip(a, b)) return true;
        flips->undoTo(mark);
      }
      return false;
    };
    // Else the polygon of the cap triangles at the chord and up to four rings around them, triangulated
    // anew (largest smallest angle) without an edge of the surface inside it. (Four rings left 23 new
    // vertices near input ones over the property test, two 24, one 30, six 26.)
    std::vector<uint32_t> region;
    auto triangulateAroundChord = [&](uint32_t a, uint32_t b) {
      region = flips->at(a, b);
      return region.size() == 2 && flips->triangulateRegion(region, 4, std::numeric_limits<uint32_t>::max(), {});
    };
    std::unordered_map<uint64_t, uint32_t> chordMidpoint;
    for (const uint64_t key : chords) {
      const uint32_t a = uint32_t(key >> 32), b = uint32_t(key & 0xffffffffu);
      const bool taken = !flips->at(a, b).empty();
      if (!taken || flips->flip(a, b) || flipWithASideFirst(a, b) || triangulateAroundChord(a, b)) {
        report.chordsFlipped += taken;
        out.chords.push_back(key);  // in key order, as bandEdges
        continue;
      }
      if (restarts < 2 && earsAt(a, b)) continue;
      chordMidpoint.emplace(key, uint32_t(positions.size()));
      positions.push_back(0.5 * (positions[a] + positions[b]));
      newFrom.emplace_back(a, b);
    }
    // The capper forgets what the flips replaced, and the next attempt tests their triangles again.
    if (flips)
      for (const auto& [c, before] : flips->log()) {
        capper.forget(positions, before);
        if (capIsNew.size() == cap.size()) capIsNew[c] = 1;
      }
    report.chordsKeptWhole = out.chords.size();
    report.splitEdges += chordMidpoint.size();
    if (!chordMidpoint.empty()) {
      const size_t count = tris.size();
      auto chordAt = [&](uint32_t a, uint32_t b) {
        return onBorder(a) && onBorder(b) && chordMidpoint.count(edgeKey(a, b));
      };
      for (size_t t = 0; t < count; ++t) {
        const Tri& here = tris[t];
        if (!chordAt(here[0], here[1]) && !chordAt(here[1], here[2]) && !chordAt(here[2], here[0])) continue;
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
    std::vector<uint32_t> root(positions.size());
    for (uint32_t v : borderVertices) root[v] = v;
    auto find = [&](uint32_t v) {
      while (root[v] != v) v = root[v] = root[root[v]];
      return v;
    };
    for (const auto& [a, b] : border) {
      const uint32_t ra = find(a), rb = find(b);
      if (ra != rb) root[ra] = rb;
    }
    report.borderLoops = 0;
    report.maxBorderDistance = 0;
    for (uint32_t v : borderVertices) {
      report.borderLoops += find(v) == v;
      report.maxBorderDistance = std::max(report.maxBorderDistance, v < nv ? std::abs(dist[v]) : 0.0);
    }
  }
  // A lone group goes to the other side when the cap covers it (or there is no cap): the cap triangle
  // at one of its border edges lies on the group's side of that edge, in the plane. Where the cap has
  // a hole for it instead (a dimple within rho, nested in the section), it stays.
  auto coveredByCap = [&](const std::vector<std::pair<uint32_t, uint32_t>>& group) {
    for (const auto& [e, k] : group)
      for (int j = 0; j < 3; ++j) {
        const uint32_t a = tris[e][j], b = tris[e][(j + 1) % 3], c = tris[e][(j + 2) % 3];
        for (const Tri& ct : cap)
          for (int m = 0; m < 3; ++m)
            if ((ct[m] == a && ct[(m + 1) % 3] == b) || (ct[m] == b && ct[(m + 1) % 3] == a)) {
              const Vec3 ab = positions[b] - positions[a];
              return glm::dot(glm::cross(ab, positions[c] - positions[a]), n) *
                         glm::dot(glm::cross(ab, positions[ct[(m + 2) % 3]] - positions[a]), n) >
                     0.0;
            }
      }
    return cap.empty();  // no cap (an open cut): the group would be a piece of its own
  };
  if ((!loneGroups.empty() && restarts == 0) || !flatEars.empty()) {
    bool flipped = false;
    for (const auto& group : loneGroups) {
      if (restarts > 0 || !coveredByCap(group)) continue;
      for (const auto& [e, k] : group) s.sideByArea[k] = int8_t(-s.sideByArea[k]);
      flipped = true;
    }
    for (const uint32_t k : flatEars) s.sideByArea[k] = int8_t(-s.sideByArea[k]), flipped = true;
    s.flatEarsMoved += flatEars.size();
    if (flipped)
      return attempt(s, target, inputNear, n, rho, capped, released, nReleased, releaseAll, capper, nullptr, retry,
                     leftAsItWas, report, timings, restarts + 1);
  }
  if (!cap.empty()) {
    // A vertex left up to rho off the plane tilts the cap's triangles at it, or dips a surface triangle
    // through the cap; where the surface next to the border is shallow, cap and surface can cross.
    // Release the vertices within rho of both triangles from the band and cut again.
    std::vector<Tri> nearBorder;
    for (const Tri& t : tris)
      if (onBorder(t[0]) || onBorder(t[1]) || onBorder(t[2])) nearBorder.push_back(t);
    std::vector<uint8_t> tilted(positions.size(), 0);
    for (uint32_t v = 0; v < nv; ++v) tilted[v] = (label[v] == 0 && dist[v] != 0.0) || collapsed[v];
    // A triangle that has no changed vertex is the same as in the last attempt (its corners kept their
    // labels, so its split did not change), and so is a new vertex on an edge between unchanged ones.
    std::vector<uint8_t> surfaceIsNew;
    const bool incremental = changed && capIsNew.size() == cap.size();
    if (incremental) {
      std::vector<uint8_t> vertexChanged(changed->begin(), changed->end());
      vertexChanged.resize(positions.size());
      for (size_t k = 0; k < newFrom.size(); ++k)
        vertexChanged[nv + k] = vertexChanged[newFrom[k].first] || vertexChanged[newFrom[k].second];
      surfaceIsNew.reserve(nearBorder.size());
      for (const Tri& t : nearBorder)
        surfaceIsNew.push_back(vertexChanged[t[0]] || vertexChanged[t[1]] || vertexChanged[t[2]]);
    }
    // On one thread: the other core runs the searches beside the attempts.
    auto crossing = detail::crossingCapTriangles(positions, tilted, nearBorder, cap, incremental ? &capIsNew : nullptr,
                                                 incremental ? &surfaceIsNew : nullptr, false);
    // Cap edges flipped where that holds the cap off the surface; the pairs left release a vertex.
    if (!crossing.empty()) {
      std::vector<Tri> replaced;
      std::vector<uint8_t> flippedHere;
      crossing = flipCapOffSurface(positions, n, tilted, nearBorder, isBandEdge, cap, crossing, replaced, flippedHere,
                                   report.capFlips, report.capRegions);
      for (const Tri& t : replaced) capper.forget(positions, t);
      if (capIsNew.size() == cap.size())
        for (size_t c = 0; c < cap.size(); ++c) capIsNew[c] |= flippedHere[c];
    }
    // One vertex per crossing pair: of its six corners, one whose release makes the fewest new vertices
    // within rho of it, the surface triangle's before the cap triangle's, then the furthest from the
    // plane. In the property test's cuts, releasing every corner of the pair released 2,734 vertices and
    // left 764 new vertices near input ones; the surface triangle's corner furthest from the plane (else
    // the cap triangle's), 1,659 and 374; this, 1,551 and 291 (2026-12-22). Fewest first with no
    // preference for the surface triangle gave 241, for 27 more attempts and a third one on the 1M
    // skull's small piece. A vertex chosen here is labelled on its side at once, so that the choices
    // after it count the edges it makes cross (two ends of a short edge, released for two pairs, left
    // a split point no move could take rho from both): with chords flipped, 252 -> 231 (2026-12-22).
    // Leaving out the pairs that a vertex chosen already touches released fewer (1,391 for 1,507) and
    // left 212, but gave the small piece a third attempt. Before the cap flips (2026-12-23), counting
    // twice the splits that no point of their edge could be settled at took 228 to 208, and putting a
    // clean vertex across such a split back on the plane took it to 195 (for a fourth attempt on the
    // small piece); with the flips, which leave about 100 vertices to release, the count gave 49 against
    // 50, and went.
    for (const auto& [c, t] : crossing) {
      const Tri &surface = nearBorder[t], &capTriangle = cap[c];
      if (uncollapse({surface[0], surface[1], surface[2], capTriangle[0], capTriangle[1], capTriangle[2]})) continue;
      const uint32_t v =
          toRelease({surface[0], surface[1], surface[2], capTriangle[0], capTriangle[1], capTriangle[2]}, 3);
      if (v != kNoVertex)
        release(v);
      else
        leftAsItWas = true;  // nothing of this pair is released: it may cross again
    }
    if (!crossing.empty()) {
      if (retry.empty()) {
        const Vec3& p = positions[cap[crossing[0].first][0]];
        throw CutError("the cap would cross the surface near (" + std::to_string(p.x) + ", " + std::to_string(p.y) +
                       ", " + std::to_string(p.z) + "); move the plane by more than rho");
      }
      return std::nullopt;
    }
    out.nearBorder = std::move(nearBorder);
    out.tilted = std::move(tilted);
  }
  out.nSplit = nSplit;
  out.newFrom = std::move(newFrom);
  out.border = std::move(border);
  report.capTriangles = cap.size();
  const double t4 = nowMs();
  timings["label"] = t1 - tAttempt;
  timings["split"] = t2 - t1;
  timings["border"] = t3 - t2;
  timings["cap"] = tCapped - t3;
  timings["cap_check"] = t4 - tCapped;
  return out;
}

using detail::runBoth;

// A far region copied beside the attempts: its triangles, vertices in order of first use.
struct RegionCopy {
  uint32_t search = 0;  // the search that took it
  TriMesh mesh;
  std::vector<uint32_t> parent, globalOf;  // per triangle its input triangle; per vertex its input id
  double volume = 0.0;
};

// Copies the cells (below #T a triangle, else #T + a patch taken whole) into into (empty), with their
// volume, leaving room for spareTriangles and spareVertices more. A whole patch reads its corners from the patch lists
// and looks up only the vertices it shares with other patches, by ordered id (nearly in sequence); a triangle looks up
// each corner. copyId is begun here. It writes through pointers into sized arrays: with appends it took about 30%
// longer (30k triangles of the 1M skull, 2026-12-21), and about 40% longer again with a lookup per corner.
void copyRegion(const TriMesh& mesh, const CutTarget::Patches& patches, const std::vector<uint32_t>& cells,
                size_t spareTriangles, size_t spareVertices, IdMap& copyId, RegionCopy& into) {
  const uint32_t nt = uint32_t(mesh.nTriangles());
  size_t nTriangles = 0, maxVertices = 0;
  for (uint32_t cell : cells) {
    nTriangles += cell < nt ? 1 : patches.size(cell - nt);
    maxVertices += cell < nt ? 3 : patches.vertexBegin[cell - nt + 1] - patches.vertexBegin[cell - nt];
  }
  thread_local std::vector<uint32_t> newOrdered;  // per vertex of the copy: its ordered id
  if (newOrdered.size() < maxVertices) newOrdered.resize(maxVertices);
  into.mesh.triangles.reserve(nTriangles + spareTriangles), into.parent.reserve(nTriangles + spareTriangles);
  into.mesh.triangles.resize(nTriangles);
  into.parent.resize(nTriangles);
  Tri* triangle = into.mesh.triangles.data();
  uint32_t* parent = into.parent.data();
  uint32_t* const firstNew = newOrdered.data();
  uint32_t* next = firstNew;
  copyId.begin(mesh.nVertices());
  auto vertex = [&](uint32_t ordered, bool shared) {
    if (shared && copyId.has(ordered)) return copyId.get(ordered);
    const uint32_t id = uint32_t(next - firstNew);
    if (shared) copyId.set(ordered, id);
    *next++ = ordered;
    return id;
  };
  // The shared vertices' entries are read out of order: ask for them a few cells ahead.
  auto prefetch = [&](uint32_t cell) {
    if (cell < nt) {
      for (uint32_t v : mesh.triangles[cell]) __builtin_prefetch(&patches.orderOf[v]);
      return;
    }
    for (uint32_t k = patches.vertexBegin[cell - nt]; k < patches.vertexBegin[cell - nt + 1]; ++k)
      if (patches.sharedVertex[k]) copyId.prefetch(patches.vertices[k]);
  };
  constexpr size_t kAhead = 2;
  std::vector<uint32_t> single;  // the triangles taken one by one: their volume, once the positions are in
  for (size_t i = 0; i < cells.size(); ++i) {
    if (i + kAhead < cells.size()) prefetch(cells[i + kAhead]);
    const uint32_t cell = cells[i];
    if (cell < nt) {
      const Tri& tri = mesh.triangles[cell];
      single.push_back(uint32_t(triangle - into.mesh.triangles.data()));
      *triangle++ = {vertex(patches.orderOf[tri[0]], true), vertex(patches.orderOf[tri[1]], true),
                     vertex(patches.orderOf[tri[2]], true)};
      *parent++ = cell;
      continue;
    }
    const uint32_t q = cell - nt, vb = patches.vertexBegin[q], ve = patches.vertexBegin[q + 1];
    uint32_t id[3 * CutTarget::kPatchSize];
    for (uint32_t k = vb; k < ve; ++k) id[k - vb] = vertex(patches.vertices[k], patches.sharedVertex[k]);
    const uint8_t* corner = &patches.corners[3 * size_t(patches.begin[q])];
    for (uint32_t k = patches.begin[q]; k < patches.begin[q + 1]; ++k, corner += 3) {
      *triangle++ = {id[corner[0]], id[corner[1]], id[corner[2]]};
      *parent++ = patches.triangles[k];
    }
  }
  const size_t nVertices = size_t(next - firstNew);
  into.mesh.positions.reserve(nVertices + spareVertices);
  into.mesh.positions.resize(nVertices);
  into.globalOf.resize(nVertices);
  for (size_t j = 0; j < nVertices; ++j) {
    into.globalOf[j] = patches.inputOf[firstNew[j]];
    into.mesh.positions[j] = mesh.positions[into.globalOf[j]];
  }
  double sixVolume = 0.0;
  for (uint32_t cell : cells)
    if (cell >= nt) sixVolume += patches.sixVolume[cell - nt];
  const std::vector<Vec3>& p = into.mesh.positions;
  for (uint32_t t : single) {
    const Tri& tri = into.mesh.triangles[t];
    sixVolume += glm::dot(p[tri[0]], glm::cross(p[tri[1]], p[tri[2]]));
  }
  into.volume = sixVolume / 6.0;
}

// Who took each triangle and each patch when the searches ended; shared by the pieces compacted
// from it (the largest piece keeps it until it is asked for).
struct Ownership {
  std::shared_ptr<const CutTarget::Patches> patches;
  std::vector<uint32_t> nearBase;    // per patch with a section triangle in it: where its triangles' owners
                                     // start in owner; kFree for the others
  std::vector<uint32_t> owner;       // per triangle of those patches: the search that took it, kFree or kNear
  std::vector<uint32_t> patchOwner;  // per other patch: the search that took it whole, kFree, kNear or kKept
  bool whole(uint32_t patch) const { return nearBase[patch] == kNone; }
  uint32_t& triangleOwner(uint32_t t) { return triangleOwner(patches->of[t], t); }
  uint32_t& triangleOwner(uint32_t patch, uint32_t t) { return owner[nearBase[patch] + patches->index[t]]; }
  uint32_t of(uint32_t t) const {
    const uint32_t q = patches->of[t];
    return whole(q) ? patchOwner[q] : owner[nearBase[q] + patches->index[t]];
  }
  static constexpr uint32_t kNone = 0xffffffffu;
};

// Section 3.3.6's simultaneous breadth-first searches, one per group of section elements, over the
// triangles away from the plane; searches that meet are one piece and merge. A search ends when its
// queue is empty; they stop when at most one is still running, which is the largest piece: its
// triangles are whatever no finished search took. So the work follows every piece but the largest.
// They take the target's patches that no section triangle is in as a whole (cells nt + patch) and the
// triangles of the others one by one (cells below nt).
class Floods {
 public:
  static constexpr uint32_t kFree = 0xffffffffu, kNear = 0xfffffffeu;
  // own: who has each triangle and patch so far (the section's triangles kNear, and the patches no
  // search may take); the searches write theirs into it.
  Floods(const engine::MeshAdjacency& adjacency, Ownership& own, uint32_t count)
      : adjacency_(adjacency),
        patches_(*own.patches),
        own_(own),
        nt_(uint32_t(patches_.of.size())),
        root_(count),
        queue_(count),
        head_(count, 0),
        taken_(count),
        count_(count, 0) {
    std::iota(root_.begin(), root_.end(), 0u);
  }
  uint32_t find(uint32_t f) {
    while (root_[f] != f) f = root_[f] = root_[root_[f]];
    return f;
  }
  // Search f starts at (or meets another search at) triangle t.
  void seed(uint32_t f, uint32_t t) {
    f = find(f);
    seeded_ += reach(f, t);
  }
  bool running(uint32_t f) { return live(f); }  // f is a search that has not ended or merged
  // Searches f and g (any two) are one from now on, as when they meet.
  void join(uint32_t f, uint32_t g) {
    f = find(f), g = find(g);
    if (f != g) merge(f, g);
  }
  // Runs the searches in turns, on this thread, until at most one is still running: returns that
  // one (the largest piece's), or kFree. (Both sides in one round-robin: the work is then at most
  // twice what the finished searches took, whatever the scheduler does; with the patches taken whole
  // it is cheap enough that a thread per side gained nothing measurable, 2026-12-13.)
  uint32_t run() {
    std::vector<uint32_t> running;
    for (uint32_t f = 0; f < root_.size(); ++f)
      if (live(f)) running.push_back(f);
    while (running.size() > 1) {
      for (uint32_t& f : running) {
        if (f == kFree || !live(f)) {  // merged, or ended (listed twice)
          f = kFree;
          continue;
        }
        for (size_t spent = 0; spent < kTurn && head_[f] < queue_[f].size();) spent += step(f);
        if (head_[f] == queue_[f].size()) f = kFree;
      }
      std::erase(running, kFree);
      std::sort(running.begin(), running.end());
      running.erase(std::unique(running.begin(), running.end()), running.end());
    }
    return running.size() == 1 ? running[0] : kFree;
  }
  // The same by class (classOf, per search; searches that meet must be of one class): the classes
  // take turns, each one search at a time, until at most one class still runs, or until stop turns
  // true (seen between turns). ended(f) is called with each search f (a root) as it ends, its cells
  // final. So the work is the old one with a class for a piece, however many searches a class has.
  template <class Ended>
  void runByClass(const std::vector<uint32_t>& classOf, const std::atomic<bool>& stop, const Ended& ended) {
    struct Class {
      std::vector<uint32_t> searches;
      size_t next = 0;  // searches before it have ended or merged
    };
    std::map<uint32_t, Class> classes;
    for (uint32_t f = 0; f < root_.size(); ++f)
      if (live(f)) classes[classOf[f]].searches.push_back(f);
    auto current = [&](Class& c) {  // the class's next live search, or kFree
      for (; c.next < c.searches.size(); ++c.next)
        if (live(c.searches[c.next])) return c.searches[c.next];
      return kFree;
    };
    for (;;) {
      size_t running = 0;
      for (auto& [id, c] : classes) running += current(c) != kFree;
      if (running <= 1 || stop.load(std::memory_order_relaxed)) return;
      for (auto& [id, c] : classes) {
        size_t spent = 0;
        for (uint32_t f = current(c); f != kFree && spent < kTurn; f = current(c)) {
          while (spent < kTurn && head_[f] < queue_[f].size()) spent += step(f);  // f: the one it merged into
          if (head_[f] == queue_[f].size()) ended(f);
        }
      }
    }
  }
  // Every cell search f (a root) took, when it has finished: wholePatch(patch) or triangle(t).
  template <class PatchVisitor, class TriangleVisitor>
  void forEachCell(uint32_t f, const PatchVisitor& wholePatch, const TriangleVisitor& triangle) const {
    auto cell = [&](uint32_t c) { c < nt_ ? triangle(c) : wholePatch(c - nt_); };
    for (uint32_t c : queue_[f]) cell(c);
    for (const std::vector<uint32_t>& part : taken_[f])
      for (uint32_t c : part) cell(c);
  }
  // Every triangle search f (a root) took, when it has finished.
  template <class Visitor>
  void forEachTaken(uint32_t f, const Visitor& visit) const {
    forEachCell(
        f,
        [&](uint32_t p) {
          for (uint32_t k = patches_.begin[p]; k < patches_.begin[p + 1]; ++k) visit(patches_.triangles[k]);
        },
        visit);
  }
  size_t searched() const { return seeded_ + searched_; }  // triangles taken by all searches
  size_t size(uint32_t f) const { return count_[f]; }      // triangles search f (a root) took

 private:
  static constexpr size_t kTurn = 256;  // triangles per search and turn (the last cell of a turn may add
                                        // its patch's neighbours whole)
  bool live(uint32_t f) { return find(f) == f && head_[f] < queue_[f].size(); }
  // Search f takes its next cell's neighbours; f becomes the search it merged into, if it did. Returns
  // the triangles taken.
  size_t step(uint32_t& f) {
    const uint32_t c = queue_[f][head_[f]++];
    size_t taken = 0;
    if (c < nt_) {
      for (uint32_t i = 0; i < 3; ++i) {
        const uint32_t o = adjacency_.opposite(3 * c + i);
        if (o < engine::kNonManifold) taken += reach(f, engine::triangleOf(o));
      }
    } else {
      // A neighbour patch away from the plane is taken whole at once; in the others, the triangles
      // next to this patch one by one.
      const uint32_t p = c - nt_;
      for (uint32_t k = patches_.neighbourBegin[p]; k < patches_.neighbourBegin[p + 1]; ++k) {
        const uint32_t q = patches_.neighbour[k];
        if (own_.whole(q)) {  // its patch is known: no triangle of it need be read
          taken += take(f, own_.patchOwner[q], nt_ + q, patches_.size(q));
          continue;
        }
        for (uint32_t b = patches_.runBegin[k]; b < patches_.runBegin[k + 1]; ++b)
          taken += reach(f, patches_.boundary[b]);
      }
    }
    searched_ += taken;
    return taken;
  }
  // Search f reaches triangle u: takes it (or its patch, when no section triangle is in it) if free,
  // or merges with the search that has it. Returns the triangles taken.
  uint32_t reach(uint32_t& f, uint32_t u) {
    const uint32_t q = patches_.of[u];
    if (own_.whole(q)) return take(f, own_.patchOwner[q], nt_ + q, patches_.size(q));
    return take(f, own_.triangleOwner(q, u), u, 1);
  }
  // Search f reaches a cell of n triangles whose owner is w: takes it if free, or merges with the
  // search that has it. Returns the triangles taken.
  uint32_t take(uint32_t& f, uint32_t& w, uint32_t cell, uint32_t n) {
    if (w == kFree) {
      w = f;
      queue_[f].push_back(cell);
      count_[f] += n;
      return n;
    }
    if (w != kNear && w != f && find(w) != f) f = merge(f, find(w));
    return 0;
  }
  // One search of two that met: the one with the longer queue goes on, with the other's pending cells.
  uint32_t merge(uint32_t a, uint32_t b) {
    if (a == b) return a;
    if (queue_[a].size() < queue_[b].size()) std::swap(a, b);
    root_[b] = a;
    count_[a] += count_[b];
    queue_[a].insert(queue_[a].end(), queue_[b].begin() + long(head_[b]), queue_[b].end());
    queue_[b].resize(head_[b]);
    taken_[a].push_back(std::move(queue_[b]));
    for (std::vector<uint32_t>& part : taken_[b]) taken_[a].push_back(std::move(part));
    queue_[b] = {};
    taken_[b] = {};
    return a;
  }
  const engine::MeshAdjacency& adjacency_;
  const CutTarget::Patches& patches_;
  Ownership& own_;
  uint32_t nt_;
  std::vector<uint32_t> root_;
  std::vector<std::vector<uint32_t>> queue_;  // cells taken, in order; pending from head_
  std::vector<size_t> head_;
  std::vector<std::vector<std::vector<uint32_t>>> taken_;  // cells of searches merged into this one
  std::vector<size_t> count_;                              // triangles taken
  size_t seeded_ = 0, searched_ = 0;
};

// A piece as marks on the input, compacted into a mesh: every far triangle its searches took (the
// largest piece: and every one no finished search took, and those of the cavities merged into it,
// kKept), in input order, its vertices compacted in input order, on two threads; then its section
// elements and the cavities the cut made that went into it. O(#T) of the input, when the piece's mesh
// is first asked for.
struct MarkedPiece {
  static constexpr uint32_t kKept = 0xfffffffdu;
  const TriMesh* mesh = nullptr;
  uint32_t nInputVertices = 0;
  bool saddle = false;
  std::shared_ptr<Ownership> ownership;
  std::vector<uint8_t> keepSearch;  // per search: one of this piece's
  bool keepFree = false;            // the largest piece: keep what no search took
  std::vector<Tri> section;         // its section elements, input vertex ids (new ones from nInputVertices)
  std::vector<uint32_t> sectionParent;
  std::shared_ptr<const std::vector<Vec3>> newPositions;  // the cut's new vertices
  TriMesh extra;                                          // cavities merged into it, in their own numbering
  std::vector<uint32_t> extraParent;

  void compact(PlaneCutPiece::Storage& into) const {
    const uint32_t nt = uint32_t(mesh->nTriangles());
    auto keep = [&](uint32_t t) {
      const uint32_t w = ownership->of(t);
      return w < keepSearch.size() ? keepSearch[w] != 0 : keepFree && (w == Floods::kFree || w == kKept);
    };
    auto positionOf = [&](uint32_t g) -> const Vec3& {
      return g < nInputVertices ? mesh->positions[g] : (*newPositions)[g - nInputVertices];
    };
    auto part = [](size_t size, int i) { return std::pair<size_t, size_t>(size * i / 2, size * (i + 1) / 2); };
    auto inParts = [&](const auto& work) { runBoth([&] { work(1); }, [&] { work(0); }); };
    // Far triangles with their input ids first (each half counted, then written at its offset), then
    // renumbered in place. Vertices used are marked with relaxed atomic stores of 1.
    std::vector<uint8_t> used(nInputVertices + newPositions->size(), 0);
    size_t kept[2] = {0, 0};
    inParts([&](int i) {
      const auto [begin, end] = part(nt, i);
      for (size_t t = begin; t < end; ++t) kept[i] += keep(uint32_t(t));
    });
    const size_t nKept = kept[0] + kept[1];
    TriMesh& m = into.mesh;
    m.triangles.reserve(nKept + section.size() + extra.nTriangles());
    into.parent.reserve(nKept + section.size() + extra.nTriangles());
    m.triangles.resize(nKept);
    into.parent.resize(nKept);
    inParts([&](int i) {
      const auto [begin, end] = part(nt, i);
      size_t k = i == 0 ? 0 : kept[0];
      for (size_t t = begin; t < end; ++t) {
        if (!keep(uint32_t(t))) continue;
        const Tri& tri = mesh->triangles[t];
        for (uint32_t v : tri) std::atomic_ref<uint8_t>(used[v]).store(1, std::memory_order_relaxed);
        m.triangles[k] = tri;
        into.parent[k++] = uint32_t(t);
      }
    });
    for (const Tri& t : section)
      for (uint32_t v : t) used[v] = 1;
    std::vector<uint32_t> remap(used.size());
    uint32_t count = 0;
    for (uint32_t v = 0; v < used.size(); ++v)
      if (used[v]) remap[v] = count++;
    m.positions.reserve(count + extra.nVertices());
    m.positions.resize(count);
    inParts([&](int i) {
      const auto [begin, end] = part(used.size(), i);
      for (size_t v = begin; v < end; ++v)
        if (used[v]) m.positions[remap[v]] = positionOf(uint32_t(v));
      const auto [first, last] = part(nKept, i);
      for (size_t k = first; k < last; ++k)
        for (uint32_t& v : m.triangles[k]) v = remap[v];
    });
    for (size_t i = 0; i < section.size(); ++i) {
      m.triangles.push_back({remap[section[i][0]], remap[section[i][1]], remap[section[i][2]]});
      into.parent.push_back(sectionParent[i]);
    }
    if (saddle) engine::splitNonManifoldVertices(m);
    const uint32_t base = uint32_t(m.positions.size());
    m.positions.insert(m.positions.end(), extra.positions.begin(), extra.positions.end());
    for (const Tri& t : extra.triangles) m.triangles.push_back({base + t[0], base + t[1], base + t[2]});
    into.parent.insert(into.parent.end(), extraParent.begin(), extraParent.end());
  }
};

}  // namespace

CutTarget::CutTarget(const TriMesh& mesh, const engine::AabbTree* tree)
    : mesh_(&mesh),
      tree_(tree),
      adjacency_(mesh),
      components_(engine::connectedComponents(mesh, adjacency_)),
      volume_(engine::signedVolume(mesh)),
      area_(engine::surfaceArea(mesh)),
      referenced_(mesh.nVertices(), 0),
      componentBegin_(components_.count + 1, 0),
      componentOrder_(mesh.nTriangles()),
      componentVolume_(components_.count, 0.0),
      componentBounds_(components_.count) {
  if (tree && &tree->mesh() != &mesh) throw std::invalid_argument("CutTarget: the tree is of another mesh");
  for (uint32_t t = 0; t < mesh.nTriangles(); ++t) {
    const Tri& tri = mesh.triangles[t];
    const uint32_t c = components_.ofTriangle[t];
    ++componentBegin_[c + 1];
    componentVolume_[c] += glm::dot(mesh.positions[tri[0]], glm::cross(mesh.positions[tri[1]], mesh.positions[tri[2]]));
    for (uint32_t v : tri) {
      referenced_[v] = 1;
      componentBounds_[c].extend(mesh.positions[v]);
    }
  }
  for (double& v : componentVolume_) v /= 6.0;
  std::partial_sum(componentBegin_.begin(), componentBegin_.end(), componentBegin_.begin());
  std::vector<uint32_t> next(componentBegin_.begin(), componentBegin_.end() - 1);
  for (uint32_t t = 0; t < mesh.nTriangles(); ++t) componentOrder_[next[components_.ofTriangle[t]]++] = t;

  // Patches: breadth-first from each triangle no patch holds yet, in input order, up to kPatchSize.
  auto patches = std::make_shared<Patches>();
  const uint32_t nt = uint32_t(mesh.nTriangles());
  patches->of.assign(nt, Floods::kFree);
  patches->index.resize(nt);
  patches->triangles.reserve(nt);
  patches->begin.push_back(0);
  std::vector<uint32_t> around;
  for (uint32_t seed = 0; seed < nt; ++seed) {
    if (patches->of[seed] != Floods::kFree) continue;
    const uint32_t p = patches->count(), first = uint32_t(patches->triangles.size());
    patches->of[seed] = p;
    patches->triangles.push_back(seed);
    for (uint32_t head = first; head < patches->triangles.size(); ++head) {
      const uint32_t t = patches->triangles[head];
      for (uint32_t i = 0; i < 3 && patches->triangles.size() - first < kPatchSize; ++i) {
        const uint32_t o = adjacency_.opposite(3 * t + i);
        if (o >= engine::kNonManifold || patches->of[engine::triangleOf(o)] != Floods::kFree) continue;
        patches->of[engine::triangleOf(o)] = p;
        patches->triangles.push_back(engine::triangleOf(o));
      }
    }
    patches->begin.push_back(uint32_t(patches->triangles.size()));
    for (uint32_t k = first; k < patches->triangles.size(); ++k)
      patches->index[patches->triangles[k]] = uint8_t(k - first);
  }
  // Then what is next to each, once every triangle has its patch.
  for (uint32_t p = 0; p < patches->count(); ++p) {
    around.clear();
    for (uint32_t k = patches->begin[p]; k < patches->begin[p + 1]; ++k)
      for (uint32_t i = 0; i < 3; ++i) {
        const uint32_t o = adjacency_.opposite(3 * patches->triangles[k] + i);
        if (o < engine::kNonManifold && patches->of[engine::triangleOf(o)] != p)
          around.push_back(engine::triangleOf(o));
      }
    std::sort(around.begin(), around.end(),
              [&](uint32_t a, uint32_t b) { return std::pair(patches->of[a], a) < std::pair(patches->of[b], b); });
    around.erase(std::unique(around.begin(), around.end()), around.end());
    patches->boundaryBegin.push_back(uint32_t(patches->boundary.size()));
    patches->neighbourBegin.push_back(uint32_t(patches->neighbour.size()));
    for (size_t k = 0; k < around.size(); ++k) {
      if (k == 0 || patches->of[around[k]] != patches->of[around[k - 1]]) {
        patches->neighbour.push_back(patches->of[around[k]]);
        patches->runBegin.push_back(uint32_t(patches->boundary.size()));
      }
      patches->boundary.push_back(around[k]);
    }
  }
  patches->boundaryBegin.push_back(uint32_t(patches->boundary.size()));
  patches->neighbourBegin.push_back(uint32_t(patches->neighbour.size()));
  patches->runBegin.push_back(uint32_t(patches->boundary.size()));
  patches->componentBegin.assign(components_.count + 1, 0);
  for (uint32_t p = 0; p < patches->count(); ++p)
    ++patches->componentBegin[components_.ofTriangle[patches->triangles[patches->begin[p]]] + 1];
  std::partial_sum(patches->componentBegin.begin(), patches->componentBegin.end(), patches->componentBegin.begin());
  patches->componentPatches.resize(patches->count());
  std::vector<uint32_t> slot(patches->componentBegin.begin(), patches->componentBegin.end() - 1);
  for (uint32_t p = 0; p < patches->count(); ++p)
    patches->componentPatches[slot[components_.ofTriangle[patches->triangles[patches->begin[p]]]]++] = p;
  // Each patch's vertices, so that a copy reads a patch's corners from one place and looks up only
  // the vertices it shares with other patches; the vertices numbered in the order the patches use them.
  std::vector<uint8_t> shared(mesh.nVertices(), 0);
  patches->corners.resize(3 * size_t(nt));
  patches->orderOf.assign(mesh.nVertices(), Floods::kFree);  // unreferenced vertices have none
  patches->inputOf.reserve(mesh.nVertices());
  patches->vertexBegin.push_back(0);
  std::vector<uint32_t> place(mesh.nVertices(), Floods::kFree);  // in the patch being listed
  for (uint32_t p = 0; p < patches->count(); ++p) {
    const uint32_t first = uint32_t(patches->vertices.size());
    for (uint32_t k = patches->begin[p]; k < patches->begin[p + 1]; ++k)
      for (int i = 0; i < 3; ++i) {
        const uint32_t v = mesh.triangles[patches->triangles[k]][i];
        if (place[v] == Floods::kFree || place[v] < first) {  // its first use in this patch
          place[v] = uint32_t(patches->vertices.size());
          if (patches->orderOf[v] == Floods::kFree) {  // its first use in any patch
            patches->orderOf[v] = uint32_t(patches->inputOf.size());
            patches->inputOf.push_back(v);
          } else {
            shared[v] = 1;
          }
          patches->vertices.push_back(patches->orderOf[v]);
        }
        patches->corners[3 * size_t(k) + i] = uint8_t(place[v] - first);
      }
    patches->vertexBegin.push_back(uint32_t(patches->vertices.size()));
  }
  patches->sharedVertex.resize(patches->vertices.size());
  for (size_t k = 0; k < patches->vertices.size(); ++k)
    patches->sharedVertex[k] = shared[patches->inputOf[patches->vertices[k]]];
  patches->sixVolume.assign(patches->count(), 0.0);
  patches->bounds.resize(patches->count());
  for (uint32_t p = 0; p < patches->count(); ++p)
    for (uint32_t k = patches->begin[p]; k < patches->begin[p + 1]; ++k) {
      const Tri& t = mesh.triangles[patches->triangles[k]];
      patches->sixVolume[p] += glm::dot(mesh.positions[t[0]], glm::cross(mesh.positions[t[1]], mesh.positions[t[2]]));
      for (uint32_t v : t) patches->bounds[p].extend(mesh.positions[v]);
    }
  patches_ = std::move(patches);
}

PlaneCutResult cutByPlane(const TriMesh& mesh, const Plane& plane, const PlaneCutParams& params) {
  const double t0 = nowMs();
  const CutTarget target(mesh);
  const double prepare = nowMs() - t0;
  PlaneCutResult result = cutByPlane(target, plane, params);
  // The target goes with this call, and the mesh may too (a temporary): no piece may refer to them.
  const double tCompact = nowMs();
  for (const PlaneCutPiece& p : result.pieces) p.mesh();
  result.report.timingsMs["compact"] = nowMs() - tCompact;
  result.report.timingsMs["prepare"] = prepare;  // part of this call's "cut"
  result.report.timingsMs["cut"] += prepare + result.report.timingsMs["compact"];
  return result;
}

namespace {

// One cut of target, with the input vertices alsoReleased (within rho of the plane) cut as above or below
// from the first attempt. Names in toRelease the input vertices on the plane whose release may free a
// split point near them that no place held (Settling::stuckAt).
PlaneCutResult cutOnce(const CutTarget& target, const Plane& plane, const PlaneCutParams& params,
                       const std::vector<uint32_t>& alsoReleased, std::vector<uint32_t>& toRelease) {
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
  const uint32_t nv = uint32_t(mesh.nVertices()), nt = uint32_t(mesh.nTriangles());
  auto distanceOf = [&](uint32_t v) { return glm::dot(n, mesh.positions[v]) - offset; };

  // === Find the section: the triangles within rho of the plane (a corner within rho, or corners on
  // both sides), through the tree when the target has one, and their vertices.
  Section s;
  InputVerticesNear inputNear(target, rho);
  if (target.tree()) {
    s.triangles = target.tree()->trianglesNearPlane(n, offset, rho);
    std::sort(s.triangles.begin(), s.triangles.end());
  } else {
    std::vector<double> d(nv);
    for (uint32_t v = 0; v < nv; ++v) d[v] = distanceOf(v);
    inputNear.keepNearPlane(d);
    for (uint32_t t = 0; t < nt; ++t) {
      const Tri& tri = mesh.triangles[t];
      const double a = d[tri[0]], b = d[tri[1]], c = d[tri[2]];
      if (!((a > rho && b > rho && c > rho) || (a < -rho && b < -rho && c < -rho))) s.triangles.push_back(t);
    }
  }
  thread_local IdMap localOf;
  localOf.begin(nv);
  s.local.reserve(s.triangles.size());
  for (uint32_t t : s.triangles) {
    Tri l;
    for (int i = 0; i < 3; ++i) {
      const uint32_t v = mesh.triangles[t][i];
      if (!localOf.has(v)) {
        localOf.set(v, uint32_t(s.globalOf.size()));
        s.globalOf.push_back(v);
        s.dist.push_back(distanceOf(v));
        s.positions.push_back(mesh.positions[v]);
      }
      l[i] = localOf.get(v);
    }
    s.local.push_back(l);
  }
  s.nInput = uint32_t(s.globalOf.size());
  s.sideByArea.assign(s.triangles.size(), 0);
  // Components the plane does not reach lie wholly beyond rho on one side: a piece each.
  std::vector<uint8_t> touched(target.components().count, 0);
  for (uint32_t t : s.triangles) touched[target.components().ofTriangle[t]] = 1;
  std::vector<int8_t> componentSide(target.components().count, 0);
  size_t nAbove = 0, nBelow = 0;
  for (uint32_t c = 0; c < target.components().count; ++c) {
    if (touched[c]) continue;
    componentSide[c] = distanceOf(mesh.triangles[target.componentTriangles(c)[0]][0]) > 0 ? 1 : -1;
    (componentSide[c] > 0 ? nAbove : nBelow) += 1;
  }
  for (double d : s.dist) nAbove += d > rho, nBelow += d < -rho;
  if (nAbove == 0 || nBelow == 0)
    throw CutError(std::string("the plane misses the mesh: every vertex is ") + (nAbove ? "above" : "below") +
                   " it or within rho of it");
  const double tFound = nowMs();

  // === Separate, first part, beside the cut of the section (section 3.3.6's searches). Who took each
  // triangle (kNear: the section's) and each patch (kNear: those of the components the plane does not
  // reach, where no search goes): see Floods. Each far triangle next to the section (a far use: it
  // shares an edge with a section triangle) seeds a search of its own; searches that meet merge, so
  // each is one connected region away from the plane. None of this depends on the attempts, so it
  // runs on a second thread while they do: the searches in turns until those still running are all
  // of one class (one solid, one side: the largest piece is among them), then the regions of the
  // classes that ended copied when small enough. After the attempts, the section's elements tell
  // which regions are one piece, and the searches go on from there (see "Separate, second part").
  const CutTarget::Patches& patches = target.patches();
  const auto ownership = std::make_shared<Ownership>();
  std::vector<uint32_t>& patchOwner = ownership->patchOwner;
  struct FarUse {
    uint32_t triangle;  // the far triangle
    uint64_t edge;      // the edge it shares with the section triangle, in local ids
    bool forward;       // the far triangle runs it from its smaller vertex to its larger
    int8_t side;
  };
  std::vector<FarUse> farUses;
  std::vector<uint32_t> classOf;  // per far use: 2 solid + (above)
  uint32_t nFar = 0;
  std::optional<Floods> searches;  // made on the second thread
  std::vector<RegionCopy> copies;
  thread_local IdMap regionId;  // this thread's, lent to the other while the attempts run
  IdMap& copyId = regionId;
  std::atomic<bool> failed{false};  // the attempts threw: the searches beside stop
  double besideMs = 0.0;
  auto searchBeside = [&] {
    const double tBegin = nowMs();
    ownership->patches = target.sharedPatches();
    patchOwner.assign(patches.count(), Floods::kFree);
    ownership->nearBase.assign(patches.count(), Ownership::kNone);
    uint32_t nearTriangles = 0;
    for (uint32_t t : s.triangles) {
      uint32_t& base = ownership->nearBase[patches.of[t]];
      if (base == Ownership::kNone) base = nearTriangles, nearTriangles += patches.size(patches.of[t]);
    }
    ownership->owner.assign(nearTriangles, Floods::kFree);
    for (uint32_t t : s.triangles) ownership->triangleOwner(t) = Floods::kNear;
    for (uint32_t c = 0; c < target.components().count; ++c)
      if (!touched[c])
        for (uint32_t k = patches.componentBegin[c]; k < patches.componentBegin[c + 1]; ++k)
          patchOwner[patches.componentPatches[k]] = Floods::kNear;
    std::vector<uint32_t> solidOf(target.components().count, Floods::kFree);
    for (size_t k = 0; k < s.triangles.size(); ++k) {
      const uint32_t t = s.triangles[k];
      for (uint32_t i = 0; i < 3; ++i) {
        const uint32_t o = adjacency.opposite(3 * t + i);
        if (o >= engine::kNonManifold || ownership->of(engine::triangleOf(o)) == Floods::kNear) continue;
        const uint32_t a = s.local[k][i], b = s.local[k][(i + 1) % 3];
        // The far triangle runs the shared edge b -> a; a is beyond rho on its side.
        farUses.push_back({engine::triangleOf(o), edgeKey(a, b), b < a, int8_t(s.dist[a] > 0 ? 1 : -1)});
        uint32_t& solid = solidOf[target.components().ofTriangle[t]];
        if (solid == Floods::kFree) solid = solidOfComponent(target, target.components().ofTriangle[t]);
        classOf.push_back(2 * solid + (farUses.back().side > 0));
      }
    }
    nFar = uint32_t(farUses.size());
    Floods& floods = searches.emplace(adjacency, *ownership, nFar);
    for (uint32_t u = 0; u < nFar; ++u) floods.seed(u, farUses[u].triangle);
    std::vector<uint32_t> ended;
    floods.runByClass(classOf, failed, [&](uint32_t f) { ended.push_back(f); });
    if (failed.load(std::memory_order_relaxed)) return;
    // Copy the regions of the classes that ended: the one still running holds the largest piece, and a
    // class of more than a quarter of the mesh may be one piece, which is left as marks (see below).
    std::vector<uint8_t> classRunning(2 * target.components().count, 0);
    for (uint32_t f = 0; f < nFar; ++f)
      if (floods.running(f)) classRunning[classOf[f]] = 1;
    std::vector<size_t> classSize(2 * target.components().count, 0);
    for (uint32_t f : ended) classSize[classOf[f]] += floods.size(f);
    for (uint32_t f : ended) {
      if (classRunning[classOf[f]] || classSize[classOf[f]] > nt / 4) continue;
      RegionCopy& r = copies.emplace_back();
      r.search = f;
      std::vector<uint32_t> cells;  // below nt a triangle, else nt + patch
      floods.forEachCell(
          f, [&](uint32_t q) { cells.push_back(nt + q); }, [&](uint32_t t) { cells.push_back(t); });
      // Room for the section's elements, which the piece appends (a split section triangle gives at
      // most three and two new vertices; the cap has about as many triangles as the border has vertices).
      copyRegion(mesh, patches, cells, 5 * s.triangles.size(), s.nInput + 2 * s.triangles.size(), copyId, r);
    }
    besideMs = nowMs() - tBegin;
  };

  // === Cut the section. A few attempts at most: each releases, per crossing, a vertex whose tilt made
  // the cap cross the surface (up to six rounds, as one vertex per crossing may take more than the four
  // that sufficed when every corner went). Should the section still fold within rho (its border crossing
  // itself once projected, or the cap still crossing the surface), the last attempt releases every
  // vertex off the plane: the border then runs through points on the plane only and cannot fold, at the
  // price of new vertices near input ones, which the report counts.
  PlaneCutResult result;
  PlaneCutReport& report = result.report;
  std::map<std::string, double>& timings = report.timingsMs;
  std::optional<SectionCut> cutSection;
  // Per local input vertex: not snapped to the plane. The clean vertices from the start; nReleased counts
  // the others, released where the cap crossed the surface.
  std::vector<uint8_t> released = cleanVertices(s, rho);
  const size_t nClean = size_t(std::count(released.begin(), released.end(), uint8_t(1)));
  size_t nReleased = 0;
  for (uint32_t v = 0; v < s.nInput && !alsoReleased.empty(); ++v)
    if (!released[v] && s.dist[v] != 0.0 && std::abs(s.dist[v]) <= rho &&
        std::binary_search(alsoReleased.begin(), alsoReleased.end(), s.globalOf[v]))
      released[v] = 1, ++nReleased;
  size_t attempts = 0;
  double tLast = tFound;
  SectionCapper capper(n);
  std::vector<uint8_t> changed;  // per local input vertex: at a vertex released since the last attempt
  bool leftAsItWas = false;      // the last attempt had a crossing that no release changes
  auto run = [&](bool releaseAll, std::vector<uint32_t>& retry) {
    report = PlaneCutReport{};
    tLast = nowMs();
    ++attempts;
    const std::vector<uint8_t>* since = attempts > 1 && !releaseAll && !leftAsItWas ? &changed : nullptr;
    leftAsItWas = false;
    return attempt(s, target, inputNear, n, rho, capped, released, nReleased, releaseAll, capper, since, retry,
                   leftAsItWas, report, timings);
  };
  auto cutTheSection = [&] {
    // The searches beside stop early only when this throws: when and where they stop must not
    // depend on how fast the attempts are, so that a cut gives the same pieces every time.
    struct Failed {
      std::atomic<bool>& flag;
      ~Failed() {
        if (std::uncaught_exceptions() > 0) flag.store(true, std::memory_order_relaxed);
      }
    } guard{failed};
    try {
      for (int round = 0; round < 6 && !cutSection; ++round) {
        std::vector<uint32_t> retry;
        cutSection = run(false, retry);
        if (cutSection) break;
        // Release the vertices the attempt named (one per crossing pair), not their neighbours in the
        // band as well: those that release cleanly already are, and the others would leave more new
        // vertices near input ones.
        // A vertex named that was released already had an edge collapsed on it: that edge is split at a
        // new vertex again (released 2). A vertex may be named twice.
        std::vector<uint32_t> fresh;
        for (uint32_t v : retry)
          if (released[v] == 1) released[v] = 2;
        for (uint32_t v : retry)
          if (!released[v]) released[v] = 1, ++nReleased;
        for (uint32_t v : retry)
          if (std::find(fresh.begin(), fresh.end(), v) == fresh.end()) fresh.push_back(v);
        // What the next attempt changes: the triangles at the vertices released now, and their corners.
        changed.assign(s.nInput, 0);
        for (uint32_t v : fresh) changed[v] = 2;
        for (const Tri& t : s.local)
          if (changed[t[0]] == 2 || changed[t[1]] == 2 || changed[t[2]] == 2)
            for (uint32_t v : t) changed[v] = std::max<uint8_t>(changed[v], 1);
      }
    } catch (const CutError&) {
      // fall through to the last attempt; a plane that misses fails the same way there
    }
    if (!cutSection) {
      std::vector<uint32_t> retry;
      try {
        cutSection = run(true, retry);
      } catch (const CutError& e) {
        // With every vertex off the plane released, the border is the exact section: if it still crosses
        // itself, the surface does.
        if (std::string(e.what()).find("crosses itself") != std::string::npos)
          throw CutError(
              "the section crosses itself: the surface intersects itself at the plane; repair the mesh "
              "first (skullcut repair) or move the plane");
        throw;
      }
      if (!cutSection)
        throw CutError(
            "the cap keeps crossing the surface next to it (the plane grazes it); move the plane by more "
            "than rho");
    }
  };
  runBoth(searchBeside, cutTheSection);
  Floods& floods = *searches;
  SectionCut& sc = *cutSection;
  const std::vector<Vec3>& positions = s.positions;
  const double tCut = nowMs();
  report.rho = rho;
  report.capped = capped;
  report.attempts = attempts;
  report.cleanVertices = nClean;
  report.flatEarsMoved = s.flatEarsMoved;

  // === Measures of what the cut created, on a second thread while this one separates (they read the
  // section's cut only and write report fields of their own).
  double measureMs = 0.0;
  // The split points near input vertices settle first (separate does not read the new vertices' places;
  // the pieces wait for them).
  std::atomic<bool> settled{false};
  double settleMs = 0.0;
  std::vector<Tri> settledCap;  // the cap as settling left it, where it triangulated a fan anew (else empty)
  std::optional<BandVertices> band;
  detail::Beside measuring([&] {
    {
      struct Done {
        std::atomic<bool>& flag;
        ~Done() {
          flag.store(true, std::memory_order_release);
          flag.notify_all();
        }
      } done{settled};
      const double tSettle = nowMs();
      band.emplace(s.positions, s.dist, s.nInput, n, rho);
      if (sc.tilted.empty()) sc.tilted.assign(positions.size(), 0);
      const Settling settling = settleSplitPoints(s.positions, s.nInput, sc.nSplit, sc.newFrom, s.dist, rho, n, sc.tris,
                                                  sc.nearBorder, sc.cap, sc.border, sc.borderSolid, sc.chords,
                                                  inputNear, *band, sc.tilted, sc.offPlane, settledCap);
      report.maxBorderDistance = std::max(report.maxBorderDistance, settling.largestDistance);
      report.settledVertices = sc.offPlane.size();
      report.settledWithNewFan = settling.newFans;
      for (uint32_t c : settling.stuckAt)
        if (!released[c] && s.dist[c] != 0.0) toRelease.push_back(s.globalOf[c]);
      for (uint32_t v = sc.nSplit; v < positions.size(); ++v) sc.offPlane.push_back(v);  // chord midpoints
      settleMs = nowMs() - tSettle;
    }
    const double tMeasure = nowMs();
    // Of the new vertices near input ones, those no cut could keep off input vertices: split points of an
    // edge whose ends lie further than rho from the plane on either side of it, so that it must be split
    // within rho of the plane, where every such point of it lies within rho of an input vertex.
    auto unavoidable = [&](uint32_t v) {
      if (v >= sc.nSplit) return false;  // a chord's midpoint
      const auto [a, b] = sc.newFrom[v - s.nInput];
      const double da = s.dist[a], db = s.dist[b];
      if (!(std::abs(da) > rho && std::abs(db) > rho && (da > 0) != (db > 0))) return false;
      const Vec3 &A = positions[a], &B = positions[b];
      const double lo = std::clamp((rho - da) / (db - da), 0.0, 1.0),
                   hi = std::clamp((-rho - da) / (db - da), 0.0, 1.0);
      const auto corners = [&](auto&& f) { inputNear.forEachNearSegment(A + lo * (B - A), A + hi * (B - A), f); };
      return placesOnEdge(A, B, da, db, rho, 0.5 * (lo + hi), corners)[0] < 0.0;
    };
    // A new vertex on the plane within rho of an input vertex can only be near one within rho of the
    // plane (band); those off the plane (up to rho) may be near input vertices further off it: ask inputNear.
    {
      std::vector<uint8_t> offPlane(positions.size() - s.nInput, 0);
      for (uint32_t v : sc.offPlane) offPlane[v - s.nInput] = 1;
      for (uint32_t v = s.nInput; v < positions.size(); ++v)
        if (offPlane[v - s.nInput] ? inputNear.any(positions[v]) : band->any(positions[v])) {
          ++report.newVerticesNearInput;
          report.unavoidablyNearInput += unavoidable(v);
        }
    }
    report.newTriangles = size_t(std::count(sc.isNew.begin(), sc.isNew.end(), char(1)));
    double shortest = 1e300, smallestTan = std::numeric_limits<double>::infinity();
    auto measure = [&](const Tri& t, bool capTriangle) {
      const Vec3 &a = positions[t[0]], &b = positions[t[1]], &c = positions[t[2]];
      smallestTan = std::min(smallestTan, triangleMinAngleTan(a, b, c));
      for (int i = 0; i < 3; ++i) {
        const uint32_t u = t[i], w = t[(i + 1) % 3];
        if (capTriangle || u >= s.nInput || w >= s.nInput)
          shortest = std::min(shortest, glm::length(positions[u] - positions[w]));
      }
    };
    for (size_t t = 0; t < sc.tris.size(); ++t)
      if (sc.isNew[t]) measure(sc.tris[t], false);
    for (const Tri& c : settledCap.empty() ? sc.cap : settledCap) {
      measure(c, true);
      report.capArea +=
          0.5 * glm::length(glm::cross(positions[c[1]] - positions[c[0]], positions[c[2]] - positions[c[0]]));
    }
    report.shortestNewEdge = shortest < 1e300 ? shortest : 0.0;
    report.smallestNewAngleDeg = std::isinf(smallestTan) ? 180.0 : std::atan(smallestTan) * 180.0 / M_PI;
    report.inputVolume = target.volume();
    report.inputArea = target.area();
    measureMs = nowMs() - tMeasure;
  });

  // === Separate, second part. Section elements are the local elements and the cap triangles once per
  // side, and the far uses (whose searches ran beside the attempts); a union-find joins those that
  // share an edge on the same side. Checking that each section edge has two uses of opposite direction
  // per side shows the pieces are closed and oriented (the far region inherits that from the input).
  const uint32_t nLocal = uint32_t(sc.tris.size()), nCap = uint32_t(sc.cap.size());
  const uint32_t capBase = nLocal, farBase = nLocal + 2 * nCap;  // cap above, cap below, then far uses
  struct Use {
    uint32_t element;
    int8_t side;
    bool forward;  // runs the edge from its smaller vertex to its larger
  };
  // Sorted by edge below: no allocation per edge. Written through a pointer (appends took twice as long).
  std::vector<std::pair<uint64_t, Use>> uses(3 * (size_t(nLocal) + 2 * nCap) + nFar);
  std::pair<uint64_t, Use>* use = uses.data();
  auto addUses = [&](const Tri& t, uint32_t element, int8_t sd) {
    for (int i = 0; i < 3; ++i) *use++ = {edgeKey(t[i], t[(i + 1) % 3]), {element, sd, t[i] < t[(i + 1) % 3]}};
  };
  for (uint32_t e = 0; e < nLocal; ++e) addUses(sc.tris[e], e, sc.side[e]);
  // The cap faces out of each part: the above part's cap faces -n, the below part's +n (capSection gives
  // +n), or the other way round when the whole input is inside out (negative volume).
  const bool insideOut = target.volume() < 0;
  auto capFor = [&](uint32_t c, int8_t sd) {
    return (sd > 0) != insideOut ? Tri{sc.cap[c][0], sc.cap[c][2], sc.cap[c][1]} : sc.cap[c];
  };
  for (uint32_t c = 0; c < nCap; ++c) {
    addUses(capFor(c, 1), capBase + c, 1);
    addUses(capFor(c, -1), capBase + nCap + c, -1);
  }
  for (uint32_t u = 0; u < nFar; ++u) *use++ = {farUses[u].edge, {farBase + u, farUses[u].side, farUses[u].forward}};
  const uint32_t nElements = farBase + nFar;
  std::vector<uint32_t> root(nElements);
  std::iota(root.begin(), root.end(), 0u);
  auto find = [&](uint32_t x) {
    while (root[x] != x) x = root[x] = root[root[x]];
    return x;
  };
  auto unite = [&](uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) root[std::max(a, b)] = std::min(a, b);
  };
  sortByEdge(uses, positions.size());
  for (size_t begin = 0; begin < uses.size();) {
    const uint64_t key = uses[begin].first;
    size_t end = begin;
    while (end < uses.size() && uses[end].first == key) ++end;
    // Per side (0 below, 1 above): the uses, those running the edge forward, and the first element,
    // which the others of that side join.
    int count[2] = {0, 0}, forward[2] = {0, 0};
    uint32_t firstOf[2] = {Floods::kFree, Floods::kFree};
    for (size_t i = begin; i < end; ++i) {
      const Use& u = uses[i].second;
      const int k = u.side > 0;
      ++count[k], forward[k] += u.forward;
      if (firstOf[k] == Floods::kFree)
        firstOf[k] = u.element;
      else
        unite(firstOf[k], u.element);
    }
    begin = end;
    if (!capped) continue;
    for (int k = 0; k < 2; ++k) {
      if (count[k] != 0 && (count[k] != 2 || forward[k] != 1)) {
        settled.wait(false, std::memory_order_acquire);  // the vertex may be a split point being moved
        const Vec3& p = positions[key >> 32];
        throw CutError("the cut would leave a piece that is not a closed, oriented solid near (" + std::to_string(p.x) +
                       ", " + std::to_string(p.y) + ", " + std::to_string(p.z) + "); move the plane by more than rho");
      }
    }
  }
  // The groups: elements joined through the section on one side (far uses are elements too).
  std::vector<uint32_t> groupOf(nElements);
  std::vector<uint32_t> groupIndex(nElements, Floods::kFree);
  std::vector<int8_t> groupSide;
  for (uint32_t e = 0; e < nElements; ++e) {
    uint32_t& g = groupIndex[find(e)];
    if (g == Floods::kFree) {
      g = uint32_t(groupSide.size());
      const uint32_t first = find(e);  // the group's smallest element: local, cap above, cap below or far
      groupSide.push_back(first < nLocal
                              ? sc.side[first]
                              : (first < capBase + nCap ? 1 : (first < farBase ? -1 : farUses[first - farBase].side)));
    }
    groupOf[e] = g;
  }
  // The searches of each group are one (its far regions are one piece's), and go on in turns until
  // at most one is still running, the largest piece's.
  std::vector<uint32_t> searchOfGroup(groupSide.size(), Floods::kFree);  // one of its far uses
  for (uint32_t u = 0; u < nFar; ++u) {
    uint32_t& first = searchOfGroup[groupOf[farBase + u]];
    if (first == Floods::kFree)
      first = u;
    else
      floods.join(first, u);
  }
  const uint32_t largest = floods.run();
  report.searchedTriangles = floods.searched();
  const double tFlood = nowMs();

  settled.wait(false, std::memory_order_acquire);
  if (!settledCap.empty()) sc.cap = settledCap;  // separate read the cap as the attempt left it
  // === The pieces: one per search, and one per component the plane does not reach. The largest, and
  // any other that is a large part of the input, stay marks on the input (MarkedPiece) until their
  // mesh is first asked for; the others are copied here, vertices renumbered in order of first use.
  auto globalId = [&](uint32_t l) { return l < s.nInput ? s.globalOf[l] : nv + (l - s.nInput); };
  auto positionOf = [&](uint32_t g) -> const Vec3& {
    return g < nv ? mesh.positions[g] : positions[s.nInput + g - nv];
  };
  std::vector<PlaneCutPiece> pieces;
  std::vector<size_t> pieceTriangles;                                   // per piece, without compacting the largest
  std::vector<uint32_t> pieceOfSearch(nFar, Floods::kFree);             // per search (a root)
  std::vector<uint32_t> pieceOfGroup(groupSide.size(), Floods::kFree);  // per group without a search
  std::vector<std::vector<uint32_t>> sectionElements;                   // per piece: local and cap elements
  std::vector<std::shared_ptr<MarkedPiece>> deferredOf;                 // per piece left as marks: the marks
  auto newPiece = [&](bool above) {
    deferredOf.emplace_back();
    pieces.emplace_back().side = above ? Side::Above : Side::Below;
    pieces.back().storage = std::make_shared<PlaneCutPiece::Storage>();
    sectionElements.emplace_back();
    pieceTriangles.push_back(0);
    return uint32_t(pieces.size() - 1);
  };
  auto pieceOf = [&](uint32_t group) {
    const uint32_t search = searchOfGroup[group];
    uint32_t& p = search == Floods::kFree ? pieceOfGroup[group] : pieceOfSearch[floods.find(search)];
    if (p == Floods::kFree) p = newPiece(groupSide[group] > 0);
    return p;
  };
  for (uint32_t e = 0; e < farBase; ++e) sectionElements[pieceOf(groupOf[e])].push_back(e);
  for (uint32_t e = farBase; e < nElements; ++e) pieceOf(groupOf[e]);
  // An element as a triangle of input ids (new vertices from nv on) and its parent.
  auto sectionTriangle = [&](uint32_t e, uint32_t& from) {
    const bool local = e < nLocal;
    const uint32_t c = e - capBase < nCap ? e - capBase : e - capBase - nCap;
    const Tri t = local ? sc.tris[e] : capFor(c, e - capBase < nCap ? 1 : -1);
    from = local ? sc.parent[e] : kCapTriangle;
    return Tri{globalId(t[0]), globalId(t[1]), globalId(t[2])};
  };
  // Copies of triangles into piece p, its vertices numbered in order of first use: every add to one
  // piece comes between two calls of startPiece (one piece at a time).
  thread_local IdMap newId;
  auto startPiece = [&] { newId.begin(nv + (positions.size() - s.nInput)); };
  auto add = [&](uint32_t p, Tri t, uint32_t from) {
    PlaneCutPiece::Storage& piece = *pieces[p].storage;
    for (uint32_t& v : t) {
      if (!newId.has(v)) {
        newId.set(v, uint32_t(piece.mesh.positions.size()));
        piece.mesh.positions.push_back(positionOf(v));
      }
      v = newId.get(v);
    }
    piece.mesh.triangles.push_back(t);
    piece.parent.push_back(from);
  };
  const uint32_t largestPiece = largest == Floods::kFree ? Floods::kFree : pieceOfSearch[floods.find(largest)];
  std::vector<uint32_t> searchRoot(nFar);  // found once: find() compresses paths
  for (uint32_t f = 0; f < nFar; ++f) searchRoot[f] = floods.find(f);
  // Components the plane does not reach: a solid is a piece of its own; a cavity (capped cuts) goes
  // into the piece around it, below, and is a piece of its own only when none holds it.
  std::vector<uint32_t> untouchedSolid, untouchedCavity;
  for (uint32_t c = 0; c < target.components().count; ++c)
    if (!touched[c]) (capped && target.componentVolume(c) < 0 ? untouchedCavity : untouchedSolid).push_back(c);
  const uint32_t firstUntouched = uint32_t(pieces.size());
  for (uint32_t c : untouchedSolid) newPiece(componentSide[c] > 0);
  // Piece p as marks on the input (see MarkedPiece).
  const auto newPositions = std::make_shared<const std::vector<Vec3>>(positions.begin() + s.nInput, positions.end());
  auto marked = [&](uint32_t p, bool keepFree) {
    MarkedPiece m;
    m.mesh = &mesh;
    m.nInputVertices = nv;
    m.saddle = sc.saddle;
    m.ownership = ownership;
    m.keepFree = keepFree;
    m.newPositions = newPositions;
    m.keepSearch.resize(nFar);
    for (uint32_t f = 0; f < nFar; ++f) m.keepSearch[f] = pieceOfSearch[searchRoot[f]] == p;
    for (uint32_t e : sectionElements[p]) {
      uint32_t from;
      m.section.push_back(sectionTriangle(e, from));
      m.sectionParent.push_back(from);
    }
    return m;
  };
  // Piece p left as marks, compacted when its mesh is asked for.
  auto defer = [&](uint32_t p, MarkedPiece&& m) {
    const auto d = deferredOf[p] = std::make_shared<MarkedPiece>(std::move(m));
    PlaneCutPiece::Storage& storage = *pieces[p].storage;
    storage.made.store(false);
    storage.make = [d](PlaneCutPiece::Storage& into) { d->compact(into); };
  };
  std::vector<Aabb> markBox(pieces.size());  // of the pieces left as marks but the largest
  // The other pieces with their volumes (the largest's is the input's less theirs: the pieces
  // partition the solid), so that no pass goes over the largest piece. One that is a large part of the
  // input is left as marks, like the largest.
  size_t othersFar = 0;
  for (uint32_t f = 0; f < nFar; ++f)
    if (searchRoot[f] == f && pieceOfSearch[f] != largestPiece) othersFar += floods.size(f);
  for (uint32_t p = 0; p < pieces.size(); ++p) {
    if (p == largestPiece) continue;
    PlaneCutPiece::Storage& piece = *pieces[p].storage;
    startPiece();
    double knownVolume = std::nan("");  // from the copies made beside the attempts
    if (p >= firstUntouched) {
      for (uint32_t t : target.componentTriangles(untouchedSolid[p - firstUntouched])) add(p, mesh.triangles[t], t);
    } else {
      size_t far = 0;
      for (uint32_t f = 0; f < nFar; ++f)
        if (searchRoot[f] == f && pieceOfSearch[f] == p) far += floods.size(f);
      if (far > nt / 4) {  // left as marks too, its volume and box from the patches
        double sixVolume = 0.0;
        auto addTriangle = [&](const Tri& t) {
          sixVolume += glm::dot(positionOf(t[0]), glm::cross(positionOf(t[1]), positionOf(t[2])));
          for (uint32_t v : t) markBox[p].extend(positionOf(v));
        };
        for (uint32_t f = 0; f < nFar; ++f)
          if (searchRoot[f] == f && pieceOfSearch[f] == p)
            floods.forEachCell(
                f,
                [&](uint32_t q) {
                  sixVolume += patches.sixVolume[q];
                  markBox[p].extend(patches.bounds[q]);
                },
                [&](uint32_t t) { addTriangle(mesh.triangles[t]); });
        defer(p, marked(p, false));
        for (const Tri& t : deferredOf[p]->section) addTriangle(t);
        pieces[p].volume = sixVolume / 6.0;
        pieceTriangles[p] = far + deferredOf[p]->section.size();
        continue;
      }
      // Its far triangles: the regions copied beside the attempts when they are all of them (the first
      // taken over as it is, the others renumbered into it), else copied now.
      std::vector<RegionCopy*> copied;
      size_t copiedTriangles = 0;
      for (RegionCopy& r : copies)
        if (pieceOfSearch[searchRoot[r.search]] == p) copied.push_back(&r), copiedTriangles += r.mesh.nTriangles();
      const bool fromCopies = !copied.empty() && copiedTriangles == far;
      if (fromCopies) {
        knownVolume = 0.0;
        for (RegionCopy* r : copied) {
          knownVolume += r->volume;
          if (piece.mesh.positions.empty()) {
            for (uint32_t j = 0; j < r->globalOf.size(); ++j) newId.set(r->globalOf[j], j);
            piece.mesh = std::move(r->mesh);
            piece.parent = std::move(r->parent);
            continue;
          }
          std::vector<uint32_t> remap(r->globalOf.size());
          for (uint32_t j = 0; j < r->globalOf.size(); ++j) {
            const uint32_t g = r->globalOf[j];
            if (!newId.has(g)) {
              newId.set(g, uint32_t(piece.mesh.positions.size()));
              piece.mesh.positions.push_back(r->mesh.positions[j]);
            }
            remap[j] = newId.get(g);
          }
          for (const Tri& t : r->mesh.triangles)
            piece.mesh.triangles.push_back({remap[t[0]], remap[t[1]], remap[t[2]]});
          piece.parent.insert(piece.parent.end(), r->parent.begin(), r->parent.end());
        }
      } else {
        for (uint32_t f = 0; f < nFar; ++f) {
          if (searchRoot[f] != f || pieceOfSearch[f] != p) continue;
          piece.mesh.triangles.reserve(floods.size(f) + sectionElements[p].size());
          floods.forEachTaken(f, [&](uint32_t t) { add(p, mesh.triangles[t], t); });
        }
      }
      const size_t farTriangles = piece.mesh.nTriangles();
      for (uint32_t e : sectionElements[p]) {
        uint32_t from;
        const Tri t = sectionTriangle(e, from);
        add(p, t, from);
      }
      if (fromCopies) knownVolume += engine::signedVolume(piece.mesh, farTriangles, piece.mesh.nTriangles());
    }
    if (sc.saddle) engine::splitNonManifoldVertices(piece.mesh);  // one copy of a saddle vertex per fan
    pieces[p].volume = std::isnan(knownVolume) ? engine::signedVolume(piece.mesh) : knownVolume;
    pieceTriangles[p] = piece.mesh.nTriangles();
  }
  // The largest piece: what to copy once asked for. Its triangles are the far ones of the components
  // the plane reaches that no finished search took, and its section elements.
  if (largestPiece != Floods::kFree) {
    defer(largestPiece, marked(largestPiece, true));
    const MarkedPiece& d = *deferredOf[largestPiece];
    size_t touchedTriangles = 0;
    for (uint32_t c = 0; c < target.components().count; ++c)
      if (touched[c]) touchedTriangles += target.componentTriangles(c).size();
    pieceTriangles[largestPiece] = touchedTriangles - s.triangles.size() - othersFar + d.section.size();
    double othersVolume = 0.0;
    for (uint32_t p = 0; p < pieces.size(); ++p)
      if (p != largestPiece) othersVolume += pieces[p].volume;
    for (uint32_t c : untouchedCavity) othersVolume += target.componentVolume(c);
    pieces[largestPiece].volume = target.volume() - othersVolume;
  }
  const double tBuilt = nowMs();

  // === Cavities: a piece of negative volume (the inside of a bone's inner table, an air cell) that no
  // longer touches its solid after the cut belongs to the smallest positive piece on its side that
  // encloses it, so every piece is a solid. When one positive piece on its side has a box holding the
  // cavity's box, that is the one (a valid solid nests every cavity in a solid); when several do, the
  // parity of a ray through each (O(#T) of the candidate) decides. The largest piece's box is taken as
  // that of the components the plane reaches (it holds the piece's); a cavity the plane does not reach
  // goes into it without a copy (its patches are marked kKept).
  if (capped) {
    Aabb largestBox;
    for (uint32_t c = 0; c < target.components().count; ++c)
      if (touched[c]) largestBox.extend(target.componentBounds(c));
    auto boxOf = [&](uint32_t p) {
      return p == largestPiece ? largestBox : (deferredOf[p] ? markBox[p] : pieces[p].storage->mesh.bounds());
    };
    std::vector<Aabb> boxes(pieces.size());
    for (uint32_t p = 0; p < pieces.size(); ++p) boxes[p] = boxOf(p);
    auto holds = [](const Aabb& outer, const Aabb& inner) {
      return glm::all(glm::lessThanEqual(outer.lo, inner.lo)) && glm::all(glm::greaterThanEqual(outer.hi, inner.hi));
    };
    // The piece a cavity (box, side, a point of it) goes into, or kFree.
    auto home = [&](const Aabb& box, Side sd, const Vec3& p, uint32_t self) {
      std::vector<uint32_t> candidates;
      for (uint32_t o = 0; o < pieces.size(); ++o)
        if (o != self && pieces[o].volume > 0.0 && pieces[o].side == sd && holds(boxes[o], box))
          candidates.push_back(o);
      if (candidates.size() == 1) return candidates[0];
      uint32_t best = Floods::kFree;
      for (uint32_t o : candidates) {
        if (best != Floods::kFree && pieces[o].volume >= pieces[best].volume) continue;
        if (insideByParity(pieces[o].mesh(), p)) best = o;  // compacts the largest piece if it is a candidate
      }
      return best;
    };
    auto append = [&](uint32_t into, const PlaneCutPiece::Storage& from) {
      const bool intoMarks = deferredOf[into] && pieces[into].sharesInput();
      TriMesh& m = intoMarks ? deferredOf[into]->extra : pieces[into].storage->mesh;
      std::vector<uint32_t>& parent = intoMarks ? deferredOf[into]->extraParent : pieces[into].storage->parent;
      const uint32_t base = uint32_t(m.positions.size());
      m.positions.insert(m.positions.end(), from.mesh.positions.begin(), from.mesh.positions.end());
      for (const Tri& t : from.mesh.triangles) m.triangles.push_back({base + t[0], base + t[1], base + t[2]});
      parent.insert(parent.end(), from.parent.begin(), from.parent.end());
      pieceTriangles[into] += from.mesh.nTriangles();
    };
    // Cavities the plane does not reach.
    for (uint32_t c : untouchedCavity) {
      const std::span<const uint32_t> triangles = target.componentTriangles(c);
      const Side sd = componentSide[c] > 0 ? Side::Above : Side::Below;
      const uint32_t into =
          home(target.componentBounds(c), sd, mesh.positions[mesh.triangles[triangles[0]][0]], Floods::kFree);
      if (into == largestPiece && pieces[into].sharesInput()) {
        for (uint32_t k = patches.componentBegin[c]; k < patches.componentBegin[c + 1]; ++k)
          patchOwner[patches.componentPatches[k]] = MarkedPiece::kKept;
        pieceTriangles[into] += triangles.size();
        pieces[into].volume += target.componentVolume(c);
        continue;
      }
      const uint32_t p = newPiece(sd == Side::Above);
      boxes.push_back(target.componentBounds(c));
      startPiece();
      for (uint32_t t : triangles) add(p, mesh.triangles[t], t);
      pieces[p].volume = target.componentVolume(c);
      pieceTriangles[p] = triangles.size();
      if (into == Floods::kFree) continue;  // held by no piece: a piece of its own
      append(into, *pieces[p].storage);
      pieces[into].volume += pieces[p].volume;
      pieces[p].storage.reset();
    }
    // Cavities the cut made (pieces of a cavity component the plane reaches).
    for (uint32_t p = 0; p < firstUntouched; ++p) {
      if (!(pieces[p].volume < 0.0) || p == largestPiece) continue;
      pieces[p].mesh();  // compacted, if it was left as marks
      const PlaneCutPiece::Storage& cavity = *pieces[p].storage;
      if (cavity.mesh.positions.empty()) continue;
      const uint32_t into = home(boxes[p], pieces[p].side, cavity.mesh.positions[cavity.mesh.triangles[0][0]], p);
      if (into == Floods::kFree) continue;
      append(into, cavity);
      pieces[into].volume += pieces[p].volume;
      pieces[p].storage.reset();
    }
  }
  std::vector<uint32_t> order;
  for (uint32_t p = 0; p < pieces.size(); ++p)
    if (pieces[p].storage) order.push_back(p);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    if (pieces[a].side != pieces[b].side) return pieces[a].side == Side::Above;
    return pieceTriangles[a] > pieceTriangles[b];
  });
  for (uint32_t p : order) {
    const bool above = pieces[p].side == Side::Above;
    ++(above ? report.piecesAbove : report.piecesBelow);
    (above ? report.volumeAbove : report.volumeBelow) += pieces[p].volume;
    result.pieces.push_back(std::move(pieces[p]));
  }
  const double tPieces = nowMs();

  measuring.join();
  const double tEnd = nowMs();
  timings["find"] = tFound - t0;
  timings["retries"] = tLast - tFound;
  timings["beside"] = besideMs;
  timings["separate"] = tFlood - tCut;
  timings["pieces"] = tBuilt - tFlood;
  timings["cavities"] = tPieces - tBuilt;
  timings["measure"] = measureMs;
  timings["settle"] = settleMs;  // beside separate, before measure
  timings["cut"] = tEnd - t0;
  return result;
}

}  // namespace

PlaneCutResult cutByPlane(const CutTarget& target, const Plane& plane, const PlaneCutParams& params) {
  std::vector<uint32_t> toRelease, none;
  PlaneCutResult first = cutOnce(target, plane, params, {}, toRelease);
  // A split point near an input vertex on the plane, a corner of its triangles, that no place on its edge
  // held: where the second cut, with such corners released, leaves fewer new vertices near input ones,
  // it is the cut (the property test's cuts: one such, on bull.off). Not where every one left is
  // unavoidable: no labels change those.
  if (toRelease.empty() || first.report.newVerticesNearInput == first.report.unavoidablyNearInput) return first;
  std::sort(toRelease.begin(), toRelease.end());
  toRelease.erase(std::unique(toRelease.begin(), toRelease.end()), toRelease.end());
  std::optional<PlaneCutResult> second;
  try {
    second = cutOnce(target, plane, params, toRelease, none);
  } catch (const CutError&) {
    return first;  // the first stands
  }
  PlaneCutResult& kept = second->report.newVerticesNearInput < first.report.newVerticesNearInput ? *second : first;
  kept.report.attempts = first.report.attempts + second->report.attempts;
  kept.report.timingsMs["cut"] = first.report.timingsMs["cut"] + second->report.timingsMs["cut"];
  return std::move(kept);
}

TriMesh mergePieces(const PlaneCutResult& result, Side side) {
  TriMesh merged;
  for (const PlaneCutPiece& p : result.pieces) {
    if (p.side != side) continue;
    const uint32_t base = uint32_t(merged.positions.size());
    merged.positions.insert(merged.positions.end(), p.mesh().positions.begin(), p.mesh().positions.end());
    for (const Tri& t : p.mesh().triangles) merged.triangles.push_back({base + t[0], base + t[1], base + t[2]});
  }
  return merged;
}

}  // namespace cut
