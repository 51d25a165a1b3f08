#pragma once
// Private to the contour cut: the working mesh, the traced contours and the state of one blade stroke
// (paper, sections 3.3 and 4.3). Each stage's methods are defined in the file of that stage, named
// beside each group of declarations below.

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <glm/geometric.hpp>
#include <numeric>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "../common/timing.h"
#include "cut/contour_cut.h"
#include "cut/contour_gap.h"
#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"

namespace cut::contour {

using engine::Tri;
using engine::TriMesh;
using engine::Vec3;

inline constexpr uint32_t kNone = 0xffffffffu;
// A walk may pass through a vertex that walks at most this many points before or after it passed (the
// contour lingering near the vertex); beyond, going through it again would make the contour touch itself.
inline constexpr uint32_t kNearWalks = 8;

using detail::nowMs;

inline uint64_t edgeKey(uint32_t a, uint32_t b) { return uint64_t(std::min(a, b)) << 32 | std::max(a, b); }

inline std::string at(const Vec3& p) {
  char s[96];
  std::snprintf(s, sizeof s, "(%.2f, %.2f, %.2f)", p.x, p.y, p.z);
  return s;
}

inline double tetVolume(const Vec3& a, const Vec3& b, const Vec3& c) { return glm::dot(a, glm::cross(b, c)) / 6.0; }

inline double pointSegmentDistance(const Vec3& p, const Vec3& a, const Vec3& b) {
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
inline double closestOnSegmentToSegment(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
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

// One triangle to re-triangulate with the contour points on its edges and inside it (3.3.5).
struct TriangleInsertion {
  std::array<uint32_t, 3> corners;                         // the triangle, counter-clockwise from outside
  std::array<std::vector<uint32_t>, 3> onEdge;             // points on edge corners[i] -> corners[i+1], in order
  std::vector<uint32_t> inside;                            // points strictly inside
  std::vector<std::pair<uint32_t, uint32_t>> constraints;  // contour segments to become edges
};
// Triangles over the given vertex ids covering the triangle, oriented like it, with every constraint an
// edge: the constrained Delaunay triangulation (common/cdt2.h) in the triangle's plane. Throws
// engine::GeometryError when constraints cross (the contour crosses itself) or two points coincide.
std::vector<Tri> triangulateWithContour(const std::vector<Vec3>& positions, const TriangleInsertion& insertion);

// The fine contour of a track: its traced points and the crossings between them, with the triangle (or
// edge) of each stretch; gaps.size() == nodes.size() when closed, one less when open.
struct FineContour {
  std::vector<Node> nodes;
  std::vector<Gap> gaps;
};
// Rotates a closed fine contour to start at a crossing (what lingers at a vertex is not split by the start).
void startAtCrossing(FineContour& fine);
// Merges nodes that coincide (the vertex or edge point kept); where the contour comes back to a vertex it
// passed, staying within tau of it, it stays there.
void mergeCoincidentNodes(FineContour& fine, bool closed, double tau);
// Douglas-Peucker with tolerance upsilon between the anchors (the crossings and vertices, always kept;
// the ends of an open contour): which nodes are kept. A closed contour keeps three at least (else
// CutError: too small for tau).
std::vector<uint8_t> douglasPeucker(const std::vector<Node>& fine, bool closed, double upsilon);

using Chord = std::pair<Vec3, Vec3>;
// Whether the contour through the points turns straight back between indices first and last (along an
// edge it would run over itself).
bool folds(const std::vector<Vec3>& points, size_t first, size_t last);
// Whether the traced contour (segments segs of the track, sampled five times each) stays within limit
// of the vertex contour when oldChords give way to newChords; around: the chords beyond them. A traced
// point neither serves within tau is not asked about. lone (or null): the one new node of a stretch.
bool tracedStaysNear(const Track& track, const std::vector<uint32_t>& segs, const std::vector<Chord>& around,
                     const std::vector<Chord>& oldChords, const std::vector<Chord>& newChords, double tau, double limit,
                     const Vec3* lone);

// The vertex contours as sampled, before the re-routing, and the report then (the insertion falls back
// to them).
struct SampledContours {
  std::vector<Node> nodes[2];
  std::vector<Gap> gaps[2];
  ContourCutReport report;
};

inline uint64_t directedKey(uint32_t a, uint32_t b) { return uint64_t(a) << 32 | b; }

// Traced segment s of the track (the last one of a closed track runs back to its start).
inline std::pair<const Vec3&, const Vec3&> tracedSegment(const Track& track, uint32_t s) {
  return {track.points[s], track.points[(s + 1) % track.points.size()]};
}

// One blade stroke: the working mesh, the outer (and for solid cuts the inner) track, the report.
struct State {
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

  struct Near {
    Vec3 p;
    std::array<uint32_t, 2> triangles;
  };

  // === Refinement vertices moved off the contour's way. Where the re-routed contour still has a short
  // stretch round a refinement vertex (3.3.2 puts midpoints 1 to 2 tau beside the contour), the vertex may
  // move within its input triangle (or along the input edge it lies on): the surface stays, as its fan's
  // triangles stay in their planes and keep their orientation. Moves onto the contour or away from it
  // are tried; one is kept when the short stretches round it become fewer. No fan triangle grows past
  // delta (unless it was larger already), no edge of the fan gets shorter than tau, no angle below
  // kSmallestFanAngle (or the fan's smallest, if smaller).
  static constexpr double kSmallestFanAngle = 15.0 * M_PI / 180;

  // === Insertion (3.3.5): constrained Delaunay of every affected triangle.
  std::unordered_map<uint64_t, uint32_t> directed;  // new triangles' half-edges, (from << 32 | to) -> half-edge
  std::vector<uint32_t> newTriangles;

  // === The cut region (3.3.6): two simultaneous breadth-first searches from the two sides of the
  // first contour edge; the first to finish is the smaller region. False when they meet.
  std::unordered_set<uint64_t> barrier;
  std::vector<uint32_t> stamp;
  uint32_t generation = 0;

  // Construction and the traced points (session.cpp)
  State(const CutTarget& t, const engine::AabbTree& tr, const ContourCutParams& p);
  Vec3 project(const Vec3& p, uint32_t& triangle) const;
  void addTo(Track& track, const Vec3& p, uint32_t triangle);
  void addPoint(const Vec3& raw);

  // Refinement, 3.3.2 (refine.cpp)
  void split(uint32_t t, int i);
  void refine(Track& track, uint32_t pi);

  // Intersection points, 3.3.3 (walk.cpp)
  double clampOnEdge(uint32_t x, uint32_t y, double s) const;
  SegmentWalk walk(const Track& track, uint32_t i);
  void storeWalk(Track& track, uint32_t i, SegmentWalk w);
  void rewalkDirty(Track& track);

  // Sampling, 3.3.4 (sample.cpp)
  bool isBorderVertex(uint32_t v, uint32_t f) const;
  // The traced points and the crossings of the walks between them, in order.
  FineContour fineContour(const Track& track) const;
  // Moves an open contour's end (in triangle t) onto the mesh border where it lies within tau of it.
  bool moveEndOntoBorder(Node& node, uint32_t t) const;
  void sample(Track& track);

  // Where a node lies and what a chord may be (node_geometry.cpp)
  void cornersAround(const Node& node, uint32_t before, uint32_t after, std::vector<uint32_t>& out) const;
  std::array<uint32_t, 2> trianglesAround(const Node& n, uint32_t before, uint32_t after) const;
  std::pair<uint32_t, uint32_t> gapsAround(const Track& track, size_t k) const;
  std::array<uint32_t, 2> nodeTriangles(const Track& track, size_t k, const Node& n) const;
  bool shareTriangle(const Node& o, const std::array<uint32_t, 2>& ot, const std::array<uint32_t, 2>& qt) const;
  bool inputEdge(const Node& x, const Node& y) const;
  bool chordEdgesOk(const Node& x, const Node& y, uint32_t t) const;
  static std::vector<uint32_t> tracedSegmentsAround(const Track& track, long lo, long hi);
  static double tracedDistanceTo(const Track& track, const std::vector<uint32_t>& segs, const Vec3& x);
  static bool tracedWithin(const Track& track, const std::vector<uint32_t>& segs, const Vec3& x, double r,
                           size_t* hint = nullptr);
  static double chordDeviationFrom(const Track& track, const std::vector<uint32_t>& segs, const Vec3& a, const Vec3& b,
                                   uint32_t near, double limit, double floor, double budget);
  bool oppositeCornersClear(uint32_t t, uint32_t u, uint32_t v, const Vec3& p) const;

  // Short stretches found and re-routed (short_stretches.cpp)
  void nodeCorners(const Track& track, size_t k, std::vector<uint32_t>& out) const;
  std::vector<uint8_t> badNodes(const Track& track) const;
  bool nodeIn(const Track& track, size_t k, const Node& n, uint32_t t) const;
  bool replacementOk(const Track& track, long lo, long hi, const std::vector<Node>& repl) const;
  bool clearOfOtherNodes(const Track& track, std::array<size_t, 3> mine, const Vec3& x,
                         const std::array<uint32_t, 2>& ct) const;
  bool onBorder(const Track& track, size_t k) const;
  size_t badCount(const Track& track) const;
  double shortDeficit(const Track& track) const;
  bool insideTriangle(uint32_t t, const Vec3& x) const;
  void rerouteShortSegments();

  // One stretch re-routed by dynamic programming (reroute_stretch.cpp)
  bool rerouteStretch(Track& track, size_t from, size_t count, const std::unordered_set<uint32_t>& usedVertices,
                      bool expand);

  // Nodes dropped or slid apart (drop_close_nodes.cpp)
  bool dropNode(Track& track, size_t k);
  bool slideApart(Track& track, size_t k, const Vec3& away);
  void dropCloseNeighbours(Track& track);

  // Incision ends (trim_incision_ends.cpp)
  bool endStep(Track& track, bool front, int which);
  void trimIncisionEnds(Track& track);

  // Samples inside a triangle moved apart (spread_inside_samples.cpp)
  bool moveInsideNode(Track& track, size_t k);
  void spreadInsideNodes(Track& track);

  // Refinement vertices moved off the contour (relocate_refinement_vertices.cpp)
  bool moveFreedom(uint32_t v, uint32_t f, Vec3& axis, bool& plane);
  bool moveAllowed(uint32_t v, uint32_t f, const Vec3& to);
  void moveVertex(uint32_t v, uint32_t f, const Vec3& to);
  size_t badNear(const std::vector<std::vector<uint8_t>>& bad, const Vec3& p, double radius) const;
  void relocateRefinementVertices(const std::function<void()>& sampleAndReroute);

  // Insertion, 3.3.5 (insert.cpp)
  static uint64_t directedKey(uint32_t a, uint32_t b);
  uint32_t findHalfEdge(uint32_t a, uint32_t b, uint32_t hint) const;
  std::optional<std::vector<Tri>> triangulateSimply(const TriangleInsertion& in) const;
  void flipShortEdges(std::vector<Tri>& tris, const TriangleInsertion& in, const Vec3& n) const;
  void insert();

  // The cut region, 3.3.6 (separate.cpp)
  bool separate(Track& track);

  // The gap of a solid cut, 4.3 (solid_gap.cpp)
  void trianglesNear(const Vec3& lo, const Vec3& hi, std::vector<uint32_t>& out) const;
  std::vector<Tri> closingStrip(const std::vector<uint32_t>& outerLoop, const std::vector<uint32_t>& inner);
  std::array<std::vector<uint32_t>, 2> gapLoops() const;
  bool remainderClosedBy(const std::vector<Tri>& strip) const;
  std::vector<Tri> closeGap();

  // Measures (measure.cpp)
  double deviation(const Track& track) const;
  std::vector<uint32_t> changedTriangles() const;
  void measure(const std::vector<uint32_t>& changed, const std::vector<Tri>& strip);

  // Assembly of the parts (assemble.cpp)
  double remainderVolume(const std::vector<uint32_t>& region, const std::vector<uint32_t>& changed,
                         const std::vector<Tri>& strip) const;
  ContourCutResult assemble(bool separated, const std::vector<Tri>& strip, const std::vector<uint32_t>& changed);

  // After the blade lifts (finish.cpp)
  void closeContours();
  void sampleAndReroute(const ContourCutReport& unsampled, SampledContours& sampled, double& tReroute0);
  void insertOrFallBack(const SampledContours& sampled, size_t nPositions);
  ContourCutResult finish();
};

}  // namespace cut::contour
