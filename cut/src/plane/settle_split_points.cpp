// Not the paper's: settling split points off input vertices (settle_split_points.h). One Settler per
// cut: the points and their places are found first, then moved one after another in rounds, each move
// checked against the cap as the moves before it left it.

#include "plane/settle_split_points.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/geometric.hpp>

#include "cap_check.h"
#include "cut/section_cap.h"
#include "plane/places_on_edge.h"
#include "plane/polygon.h"

namespace cut::plane {

namespace {

constexpr uint32_t kNone = 0xffffffffu;
constexpr int kRegionRings = 6;  // rings of cap triangles a region around a moved point may take
constexpr int kRounds = 8;       // rounds with crossings after which no point moves

class Settler {
 public:
  Settler(Section& s, SectionCut& cut, const SettleSetup& setup, std::vector<Tri>& capOut)
      : positions(s.positions),
        nv(s.nInput),
        nSplit(cut.nSplit),
        newFrom(cut.newFrom),
        dist(s.dist),
        rho(setup.rho),
        n(setup.n),
        surface(cut.tris),
        nearBorder(cut.nearBorder),
        cap(cut.cap),
        border(cut.border),
        borderSolid(cut.borderSolid),
        chords(cut.chords),
        inputNear(setup.inputNear),
        band(setup.band),
        tilted(cut.tilted),
        settled(cut.offPlane),
        settledCap(capOut) {}
  Settling run();

 private:
  // What a crossing left of a point's move: free, only where its fan holds, or none.
  enum Ban : uint8_t { kFree, kKeepFan, kStay };
  struct InPlane {
    double u, w;
  };
  bool findPoints();
  void incidence(const std::vector<Tri>& tris, std::vector<uint32_t>& begin, std::vector<uint32_t>& at) const;
  template <class F>
  void forEachInputCorner(uint32_t i, F&& f) const {
    for (uint32_t k = surfaceBegin[i]; k < surfaceBegin[i + 1]; ++k)
      for (uint32_t c : surface[surfaceAt[k]])
        if (c < nv) f(c);
  }
  bool findPlaces();
  double turn(const Vec3& a, const Vec3& b, const Vec3& c) const { return turnSeenFrom(n, a, b, c); }
  // Whether segments pq and rs meet, seen along n (touching counts).
  bool meet(const Vec3& p, const Vec3& q, const Vec3& r, const Vec3& s) const {
    return !(turn(p, q, r) * turn(p, q, s) > 0.0) && !(turn(r, s, p) * turn(r, s, q) > 0.0);
  }
  bool strictlyIn(const Vec3& z, const Vec3& a, const Vec3& b, const Vec3& c) const {
    const double x = turn(a, b, z), y = turn(b, c, z), w = turn(c, a, z);
    return (x > 0.0 && y > 0.0 && w > 0.0) || (x < 0.0 && y < 0.0 && w < 0.0);
  }
  InPlane project(const Vec3& p) const { return InPlane{glm::dot(p, axisU), glm::dot(p, axisW)}; }
  void listCapTriangles();
  static int at(const Tri& t, uint32_t v) { return t[0] == v ? 0 : (t[1] == v ? 1 : 2); }
  static bool has(const Tri& t, uint32_t a, uint32_t b) {
    return (t[0] == a && t[1] == b) || (t[1] == a && t[2] == b) || (t[2] == a && t[0] == b);
  }
  uint32_t capTriangleAt(uint32_t a, uint32_t b);
  void rewrite(uint32_t v, const std::vector<uint32_t>& places);
  bool nearInputAt(uint32_t i, int k);
  bool newTrianglesCross(uint32_t v, const Vec3& q, const std::vector<Tri>& tris);
  bool takesChord(const Tri& t) const;
  bool triangulateAnew(uint32_t v, const Vec3& q, const std::vector<std::pair<Vec3, Vec3>>& keepAtQ);
  void grow();
  bool holdsQ(const Vec3& q) const;
  bool triangulateRegion(uint32_t v, const Vec3& q, uint32_t i, const std::vector<std::pair<Vec3, Vec3>>& keepAtQ);
  bool regrow(uint32_t v, uint32_t i, const Vec3& q, const std::vector<std::pair<Vec3, Vec3>>& keepAtQ = {});
  bool quadHoldsNoBorder(uint32_t v, const Vec3& p, const Vec3& q, uint32_t a0, uint32_t ak, bool bow);
  bool fanAnew(uint32_t v, uint32_t i, const Vec3& p, const Vec3& q, uint32_t a0, uint32_t ak, bool inside);
  bool moveTo(uint32_t v, uint32_t i);
  void moveAll();
  void undoAll();
  bool checkRound();
  Settling result();

  // The inputs (see settleSplitPoints).
  std::vector<Vec3>& positions;
  const uint32_t nv, nSplit;
  const std::vector<std::pair<uint32_t, uint32_t>>& newFrom;
  const std::vector<double>& dist;
  const double rho;
  const Vec3 n;
  const std::vector<Tri>&surface, &nearBorder, &cap;
  const std::vector<std::pair<uint32_t, uint32_t>>& border;
  const std::vector<uint32_t>& borderSolid;
  const std::vector<uint64_t>& chords;
  const InputVerticesNear& inputNear;
  const BandVertices& band;
  std::vector<uint8_t>& tilted;
  std::vector<uint32_t>& settled;
  std::vector<Tri>& settledCap;

  std::vector<uint32_t> slot;  // per split point near an input vertex: its index among them
  std::vector<uint32_t> points;
  uint32_t nPoints = 0;
  std::vector<uint32_t> surfaceBegin, surfaceAt;  // per point, its surface triangles
  // Where each point may go (up to two places, nearer first) and their distances from the plane.
  std::vector<uint32_t> candidates;
  std::vector<std::array<Vec3, 2>> to;
  std::vector<std::array<double, 2>> toDist;
  std::vector<uint8_t> nPlaces, placeTaken;
  // For moves out of a fan, the border seen along n: each border vertex's coordinates in the plane,
  // kept as points move.
  Vec3 axisU, axisW;
  std::vector<InPlane> inPlane;
  std::vector<uint32_t> solidAt;  // per border vertex, where the solids are capped each on its own: its solid
  // Per point, its triangles in the cap as the moves leave it (settledCap), and per cap triangle the
  // point whose move rewrote it.
  std::vector<std::vector<uint32_t>> capOf;
  std::vector<uint32_t> rewrittenBy;
  std::vector<uint8_t> isMoved, banned;
  std::vector<uint32_t> moved;
  std::vector<Vec3> from;  // where a moved point was
  std::vector<uint32_t> chain, corners;
  std::vector<Vec3> cornerAt;
  std::vector<std::pair<Vec3, Vec3>> mustBeAtQ;
  std::vector<Tri> fan, one = std::vector<Tri>(1);
  // Per vertex, its triangles in the attempt's cap (built when first needed); with the places rewritten
  // since (newPlaces), where the cap triangle at a directed edge is found.
  std::vector<uint32_t> capBegin, capAt, newPlaces;
  std::vector<std::array<int8_t, 2>> inputNearTo;         // per point and place: an input vertex within rho
  std::vector<uint32_t> surfaceAtBegin, surfaceAtVertex;  // per vertex, its triangles in nearBorder
  std::vector<Tri> newTriangles, surfaceNearNew;
  std::vector<uint32_t> picked;
  std::vector<uint32_t> region;
  std::vector<std::pair<uint32_t, uint32_t>> sides;
  int place = 0;  // which of its places the point being moved tries
};

// The split points near an input corner of a triangle of theirs (one within rho of the plane: the points
// are on it), and those near an input vertex that is no corner of theirs (another sheet of the surface
// close by); not those at a chord. False where there is none.
bool Settler::findPoints() {
  slot.assign(positions.size(), kNone);
  for (const Tri& t : surface)
    for (uint32_t c : t)
      if (c < nv && std::abs(dist[c]) < rho)
        for (uint32_t v : t)
          if (v >= nv && v < nSplit && slot[v] == kNone && glm::length(positions[c] - positions[v]) < rho)
            slot[v] = uint32_t(points.size()), points.push_back(v);
  for (uint32_t v = nv; v < nSplit; ++v)
    if (slot[v] == kNone && band.any(positions[v])) slot[v] = uint32_t(points.size()), points.push_back(v);
  if (points.empty()) return false;
  for (size_t k = nSplit - nv; k < newFrom.size(); ++k)
    for (uint32_t end : {newFrom[k].first, newFrom[k].second})
      if (end < nSplit) slot[end] = kNone;
  nPoints = uint32_t(points.size());
  return true;
}

// Per split point, its triangles of tris (counted, then placed).
void Settler::incidence(const std::vector<Tri>& tris, std::vector<uint32_t>& begin, std::vector<uint32_t>& at) const {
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
}

// Where each point may go: the points of its edge nearest it on either side (nearer first) that are at
// least rho from every input corner of its surface triangles and from the band's input vertices within
// 2 rho of it, and within rho of the plane, where there are such. The second is tried where the cap does
// not hold the first. False where no point has a place.
bool Settler::findPlaces() {
  to.resize(nPoints), toDist.resize(nPoints), nPlaces.assign(nPoints, 0), placeTaken.assign(nPoints, 0);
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
  return !candidates.empty();
}

void Settler::listCapTriangles() {
  for (auto& list : capOf) list.clear();
  for (uint32_t c = 0; c < cap.size(); ++c)
    for (uint32_t v : cap[c])
      if (v < slot.size() && slot[v] != kNone) capOf[slot[v]].push_back(c);
}

// The cap triangle with edge a b, or kNone.
uint32_t Settler::capTriangleAt(uint32_t a, uint32_t b) {
  if (capBegin.empty()) trianglesAtVertices(cap, positions.size(), capBegin, capAt);
  for (uint32_t k = capBegin[a]; k < capBegin[a + 1]; ++k)
    if (has(settledCap[capAt[k]], a, b)) return capAt[k];
  for (uint32_t c : newPlaces)
    if (has(settledCap[c], a, b)) return c;
  return kNone;
}

// Puts the triangles of fan (indices into corners, one per place) into the cap triangles places, for v's
// move: the corners' lists of triangles follow, and the places join newPlaces.
void Settler::rewrite(uint32_t v, const std::vector<uint32_t>& places) {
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
}

// Whether an input vertex lies within rho of point i's place k: asked once, through the tree.
bool Settler::nearInputAt(uint32_t i, int k) {
  if (inputNearTo[i][k] < 0) inputNearTo[i][k] = inputNear.any(to[i][k]);
  return inputNearTo[i][k] == 1;
}

// Whether the new triangles (tris, of corners) with v at q cross a surface triangle at one of their
// corners: the exact test of the rounds, on them alone, so that a crossing costs this rewrite only and
// not another round.
bool Settler::newTrianglesCross(uint32_t v, const Vec3& q, const std::vector<Tri>& tris) {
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
}

// Whether triangle t (of corners) has an edge that is a chord kept whole: it would have four triangles.
bool Settler::takesChord(const Tri& t) const {
  for (int k = 0; k < 3; ++k)
    if (std::binary_search(chords.begin(), chords.end(), edgeKey(corners[t[k]], corners[t[(k + 1) % 3]])))
      return true;
  return false;
}

// Triangulates the polygon cornerAt (of corners, v at q) into fan: the triangulation with the largest
// smallest angle, or where that crosses the surface at its corners, the one with the largest smallest
// angle of those whose triangles each hold off it. No triangle takes a chord kept whole.
bool Settler::triangulateAnew(uint32_t v, const Vec3& q, const std::vector<std::pair<Vec3, Vec3>>& keepAtQ) {
  auto noChord = [&](const Tri& t) { return !takesChord(t); };
  if (!triangulatePolygon(cornerAt, n, keepAtQ, fan, noChord)) return false;
  if (!newTrianglesCross(v, q, fan)) return true;
  return triangulatePolygon(cornerAt, n, keepAtQ, fan,
                            [&](const Tri& t) { return noChord(t) && (one[0] = t, !newTrianglesCross(v, q, one)); });
}

// One ring more: the cap triangles across the region's edges (for the fan, across its far edges).
void Settler::grow() {
  const size_t before = region.size();
  for (size_t k = 0; k < before; ++k)
    for (int e = 0; e < 3; ++e) {
      const uint32_t x = settledCap[region[k]][e], y = settledCap[region[k]][(e + 1) % 3];
      const uint32_t across = capTriangleAt(y, x);
      if (across != kNone && std::count(region.begin(), region.end(), across) == 0) region.push_back(across);
    }
}

bool Settler::holdsQ(const Vec3& q) const {
  for (const uint32_t c : region) {
    const Tri& t = settledCap[c];
    if (strictlyIn(q, positions[t[0]], positions[t[1]], positions[t[2]])) return true;
  }
  return false;
}

// The region's polygon with v at q, triangulated anew where q's sides cross none of the others.
bool Settler::triangulateRegion(uint32_t v, const Vec3& q, uint32_t i,
                                const std::vector<std::pair<Vec3, Vec3>>& keepAtQ) {
  if (!regionPolygon(settledCap, region, v, sides, corners)) return false;
  const uint32_t first = corners[1], last = corners.back();
  for (const auto& [x, y] : sides)
    for (const uint32_t e : {first, last})
      if (x != v && y != v && x != e && y != e && meet(q, positions[e], positions[x], positions[y])) return false;
  cornerAt.clear();
  for (uint32_t c : corners) cornerAt.push_back(c == v ? q : positions[c]);
  return !nearInputAt(i, place) && triangulateAnew(v, q, keepAtQ);  // no input vertex near it, and one holds
}

// Where q lies beyond v's fan, in the cap (its border edges cross the fan's far edges, or it is out of
// the fan without crossing v's border edges): the fan grown by up to six rings of cap triangles across
// its sides, until one holds q strictly inside, is triangulated anew with v at q, if it is a polygon
// whose corners are all its vertices (no vertex inside) and stays simple so. Where q lies out of the cap
// and no new fan holds (keepAtQ: the old border edges at v, which only triangles at q may cover), the
// fan grown by one ring, then two, up to six, until one such region is triangulated anew so.
bool Settler::regrow(uint32_t v, uint32_t i, const Vec3& q, const std::vector<std::pair<Vec3, Vec3>>& keepAtQ) {
  if (banned[i] == kKeepFan) return false;
  region = capOf[i];
  grow();
  if (!keepAtQ.empty()) {
    // q out of the cap (the cap gains what keepAtQ bounds): each ring in turn.
    for (int layer = 1; !triangulateRegion(v, q, i, keepAtQ); ++layer) {
      if (layer == kRegionRings) return false;
      grow();
    }
  } else {
    for (int layer = 1; !holdsQ(q); ++layer) {
      if (layer == kRegionRings) return false;
      grow();
    }
    if (!triangulateRegion(v, q, i, keepAtQ)) return false;
  }
  rewrite(v, region);
  return true;
}

// Where v moves from p out of its fan to q over a border edge at v (the cap lies left of v a0 and right
// of v ak): the cap gains the quad a0 v ak q, which must hold no border vertex of v's solid, nor may a
// border edge cross q a0 or q ak.
bool Settler::quadHoldsNoBorder(uint32_t v, const Vec3& p, const Vec3& q, uint32_t a0, uint32_t ak, bool bow) {
  const Vec3 &A0 = positions[a0], &AK = positions[ak];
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
      if (x != v && y != v && x != end && y != end) empty &= !meet(q, positions[end], positions[x], positions[y]);
  }
  return empty;
}

// The fan at v (from p) would turn over at q: the polygon q a0 ... ak triangulated anew (it is simple:
// q's border edges cross none of its edges), or where that does not hold, a region around it.
bool Settler::fanAnew(uint32_t v, uint32_t i, const Vec3& p, const Vec3& q, uint32_t a0, uint32_t ak, bool inside) {
  if (banned[i] == kKeepFan) return false;
  const std::vector<uint32_t>& mine = capOf[i];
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
  // Where the cap grows, the surface triangles at q cross the plane along a0 p and ak p, now inside the
  // cap: only triangles at q may cover them (they meet those surface triangles in an edge).
  mustBeAtQ.clear();
  if (!inside) mustBeAtQ = {{positions[a0], p}, {positions[ak], p}};
  if (nearInputAt(i, place)) return false;  // an input vertex near it
  if (triangulateAnew(v, q, mustBeAtQ))
    rewrite(v, std::vector<uint32_t>(mine));  // a copy: rewrite changes mine
  else if (!regrow(v, i, q, mustBeAtQ))
    return false;
  return true;
}

// Moves point v (of slot i) to its place (to[i][place]) where the cap holds it there: true if it moved.
// A move that fails changes nothing.
bool Settler::moveTo(uint32_t v, uint32_t i) {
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
      const bool convex = turn(p, A0, AK) > 0.0;
      const bool overA0 = turn(p, A0, q) < 0.0;
      const bool overAK = turn(p, AK, q) > 0.0;
      if (!bow && !(convex ? overA0 || overAK : overA0 && overAK)) {
        if (!(rewritten = regrow(v, i, q))) return false;
      } else if (!quadHoldsNoBorder(v, p, q, a0, ak, bow)) {
        return false;
      }
    }
    if (!rewritten && !fits) {
      if (!fanAnew(v, i, p, q, a0, ak, inside)) return false;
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
}

void Settler::moveAll() {
  for (const uint32_t v : candidates) {
    const uint32_t i = slot[v];
    if (banned[i] == kStay) continue;
    for (place = 0; place < nPlaces[i] && !moveTo(v, i); ++place) {
    }
  }
}

void Settler::undoAll() {
  for (uint32_t v : moved) positions[v] = from[slot[v]], tilted[v] = 0, isMoved[v] = 0;
  moved.clear();
  inPlane.clear();
  if (!newPlaces.empty()) {
    for (uint32_t c : newPlaces) settledCap[c] = cap[c], rewrittenBy[c] = kNone;
    listCapTriangles();
    newPlaces.clear();
  }
}

// The cap and surface triangles at moved points against each other: true where none cross. A crossing
// at a new fan or region leaves that point's fan as it was (it moves only where the fan holds), any other
// crossing keeps its moved points where they were, and the moves are undone to start over.
bool Settler::checkRound() {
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
  if (crossing.empty()) return true;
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
  return false;
}

Settling Settler::result() {
  Settling r;
  for (uint32_t v : moved) {
    r.largestDistance = std::max(r.largestDistance, std::abs(toDist[slot[v]][placeTaken[slot[v]]]));
    settled.push_back(v);
  }
  std::vector<uint8_t> newFan(nPoints, 0);
  for (uint32_t c : newPlaces)
    if (!newFan[slot[rewrittenBy[c]]]) newFan[slot[rewrittenBy[c]]] = 1, ++r.newFans;
  if (r.newFans == 0) settledCap.clear();
  for (const uint32_t v : candidates)
    if (!isMoved[v])
      forEachInputCorner(slot[v], [&](uint32_t c) {
        if (std::abs(dist[c]) <= rho && glm::length(positions[c] - positions[v]) < rho &&
            std::find(r.stuckAt.begin(), r.stuckAt.end(), c) == r.stuckAt.end())
          r.stuckAt.push_back(c);
      });
  return r;
}

Settling Settler::run() {
  if (!findPoints()) return {};
  incidence(surface, surfaceBegin, surfaceAt);
  if (!findPlaces()) return {};
  planeBasis(n, axisU, axisW);
  // The cap as the moves leave it. A fan that a move would turn over is triangulated anew in its own
  // triangles' places: its far corners stay.
  settledCap = cap;
  capOf.resize(nPoints);
  rewrittenBy.assign(cap.size(), kNone);
  listCapTriangles();
  isMoved.assign(positions.size(), 0), banned.assign(nPoints, kFree);
  from.resize(nPoints);
  inputNearTo.assign(nPoints, {-1, -1});
  // Rounds until no moved point's triangles cross; after kRounds with crossings none moves (each round
  // bans at least one point).
  for (int round = 0;; ++round) {
    moveAll();
    if (moved.empty() || cap.empty() || checkRound()) break;
    if (round == kRounds - 1) break;
  }
  return result();
}

}  // namespace

Settling settleSplitPoints(Section& s, SectionCut& cut, const SettleSetup& setup, std::vector<Tri>& settledCap) {
  return Settler(s, cut, setup, settledCap).run();
}

}  // namespace cut::plane
