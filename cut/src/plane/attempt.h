#pragma once
// Private to the planar cut: one attempt at the cut of the section, the paper's section 3.2 (label, split,
// border) and 4.2 (cap), with our additions between them (chords, flat ears, cap flips, releases).
// The stages pass the structs below; each is a function of its own (label.cpp, split.cpp, border.cpp,
// cap.cpp, and the additions' files).

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <utility>
#include <vector>

#include "cut/section_cap.h"
#include "plane/near_input.h"
#include "plane/section.h"

namespace cut::plane {

// What every attempt at the cut of one section shares.
struct AttemptSetup {
  const CutTarget& target;
  const InputVerticesNear& inputNear;
  Vec3 n;  // unit normal of the plane
  double rho = 0;
  bool capped = false;
};

// Which vertices an attempt does not snap to the plane although they lie within rho of it.
struct Releases {
  // Per local input vertex: 1 released (cut as above or below), 2 released, and the edges the last
  // attempt collapsed on it split at new vertices again.
  const std::vector<uint8_t>& released;
  size_t nReleased = 0;     // of those, the ones released where the cap crossed the surface
  bool releaseAll = false;  // the last attempt: every vertex within rho and off the plane
  // Per local input vertex (null: all): whose triangles may differ from the last attempt's, so that
  // only the pairs of cap and surface triangles that changed are tested again.
  const std::vector<uint8_t>* changed = nullptr;
};

// What a failed attempt asks of the next one.
struct Retry {
  std::vector<uint32_t> vertices;  // local input vertices to release (or to split again, released 2)
  bool leftAsItWas = false;        // a crossing released none of them: the next attempt tests every pair
};

// The labels of an attempt: per local input vertex above (+1), below (-1) or on the plane (0), and
// whether an edge was collapsed on it (split at it, not at a new vertex: it is then on the border).
struct Labels {
  std::vector<int8_t> side;
  std::vector<uint8_t> collapsed;
  uint32_t nInput = 0;
  bool onPlane(uint32_t v) const { return v >= nInput || side[v] == 0 || collapsed[v]; }
};

// What splitting the section left the later stages besides its elements (in SectionCut).
struct SplitSection {
  std::vector<std::pair<uint32_t, uint32_t>> newFrom;  // per new vertex, the edge it splits
  // (element, section triangle) of the elements wholly within rho of the plane
  std::vector<std::pair<uint32_t, uint32_t>> flatElements;
  uint32_t nSplit = 0;  // [nInput, nSplit): the split points
  size_t straddling = 0, collapsedEdges = 0;
};

// Every use of an edge between two vertices on the plane, and per such edge its uses by each side.
struct BandUse {
  int8_t side;
  uint32_t from, to, element;  // as the element runs the edge; the element
};
struct EdgeUse {
  uint64_t key = 0;
  int above = 0, below = 0;
  uint32_t from = 0, to = 0;  // as the above element runs it
  uint32_t parent = 0;        // the input triangle of the above element
};
struct BandEdges {
  std::vector<std::pair<uint64_t, BandUse>> uses;  // sorted by edge
  std::vector<EdgeUse> edges;                      // in key order
  const EdgeUse* at(uint32_t a, uint32_t b) const;
  bool has(uint32_t a, uint32_t b) const { return at(a, b) != nullptr; }
  bool isBorder(uint32_t a, uint32_t b) const {
    const EdgeUse* e = at(a, b);
    return e && e->above == 1 && e->below == 1;
  }
};

// The border: the edges between an above and a below element, as the above side runs them.
struct Border {
  std::vector<std::pair<uint32_t, uint32_t>> edges;
  std::vector<uint32_t> component;  // per edge, the input component it belongs to
  std::vector<uint32_t> vertices;
  std::vector<uint8_t> isBorder;  // per vertex
  bool saddle = false;            // a vertex carries two passages of the border
  bool on(uint32_t v) const { return v < isBorder.size() && isBorder[v]; }
};

// === The stages, in the order an attempt runs them.

// Section 3.2's first step (label.cpp): each section vertex above, below or on the plane; released
// vertices (or all, releaseAll) off the plane go to their side. Adds the vertices releaseAll released to
// releasedVertices.
Labels labelVertices(const Section& s, double rho, const Releases& releases, size_t& releasedVertices);

// Section 3.2's second step (split.cpp): each edge from above to below split once, each straddling
// triangle into two or three; the elements into out (tris, side, parent, isNew), the new vertices onto
// s.positions. Sets labels.collapsed where an edge is split at a released vertex (collapsed_edges.cpp).
SplitSection splitSection(Section& s, const TriMesh& mesh, double rho, const Releases& releases, Labels& labels,
                          SectionCut& out);

// Where an edge a b split at point is to be split at one of its ends rather than at a new vertex
// (collapsed_edges.cpp, not the paper's): that end, or kNoVertex.
constexpr uint32_t kNoVertex = 0xffffffffu;
uint32_t collapseEnd(const Section& s, double rho, const Releases& releases, uint32_t a, uint32_t b,
                     const Vec3& point);

// Border loops (border.cpp): the edges between vertices on the plane with their uses by each side, and
// the border among them. A capped cut throws CutError where a border does not close.
BandEdges findBandEdges(const SectionCut& out, const Labels& labels, size_t nPositions);
Border findBorder(const BandEdges& band, const engine::Components& components, const std::vector<Vec3>& positions,
                  bool capped);
// The border's loops (connected groups of border edges: a pinch joins two into one) and its largest
// distance from the plane, into report.
void measureBorder(const Border& border, const Section& s, PlaneCutReport& report);

// Chooses the vertices a failed attempt releases (release.cpp, not the paper's), one per crossing.
class VertexRelease {
 public:
  VertexRelease(Section& s, Labels& labels, const Releases& releases, double rho, Retry& retry)
      : s_(s), labels_(labels), releases_(releases), rho_(rho), retry_(retry) {}
  // Where a vertex an edge collapsed on is one of vertices, names it for the next attempt to split its
  // edges at new vertices again (released 2), rather than release another: true then.
  bool uncollapse(std::initializer_list<uint32_t> vertices);
  // Of vertices, the releasable one to release, or kNoVertex: the one with the fewest new vertices within
  // rho its release would make, then one of the first nFirst, then the one furthest from the plane.
  uint32_t choose(std::initializer_list<uint32_t> vertices, size_t nFirst);
  // Names v for the next attempt to release, and labels it on its side now, so that the choices after it
  // in this attempt count the edges its release makes cross.
  void release(uint32_t v);

 private:
  bool releasable(uint32_t v) const;
  int nearSplitsOf(uint32_t v);
  Section& s_;
  Labels& labels_;
  const Releases& releases_;
  double rho_;
  Retry& retry_;
};

// Section 4.2 (cap.cpp): the cap of the border, one triangulation for both sides (out.cap, capIsNew as
// the capper tells). Where the border's loops cross, each solid is capped on its own (out.borderSolid);
// where that fails because the border folds within rho, names vertices to release in retry and returns
// false (CutError where there is none).
bool capBorder(const AttemptSetup& setup, const Section& s, const Border& border, SectionCapper& capper,
               VertexRelease& releaser, Retry& retry, SectionCut& out, std::vector<uint8_t>& capIsNew);

// Chords (chords.cpp, not the paper's): edges inside one side between two border vertices. The cap does
// without them where it can (out.chords, kept whole); the others are split at their midpoint, or, where a
// flat ear of the border is at one and allowEars, the ear goes to the other side (flatEars) instead.
struct ChordStage {
  const BandEdges& band;
  const Border& border;
  const SplitSection& split;
  bool allowEars = false;
};
size_t keepChords(const AttemptSetup& setup, const ChordStage& in, Section& s, SectionCapper& capper,
                  std::vector<uint8_t>& capIsNew, std::vector<std::pair<uint32_t, uint32_t>>& newFrom,
                  std::vector<uint32_t>& flatEars, SectionCut& out, PlaneCutDiagnostics& diagnostics);

// Flat elements (flat_elements.cpp, not the paper's): groups of elements wholly within rho of the plane
// that only border edges join to their side, and whether the cap covers one (then it goes to the other
// side); the flat ears of the border at the chord a b.
using FlatGroup = std::vector<std::pair<uint32_t, uint32_t>>;  // as SplitSection::flatElements
std::vector<FlatGroup> loneGroups(const SplitSection& split, const BandEdges& band, size_t nElements);
bool coveredByCap(const FlatGroup& group, const SectionCut& out, const std::vector<Vec3>& positions, const Vec3& n);
bool flatEarsAt(uint32_t a, uint32_t b, const SplitSection& split, const SectionCut& out, const BandEdges& band,
                std::vector<uint32_t>& flatEars);

// The cap against the surface next to it (cap_crossings.cpp, not the paper's): where a cap triangle
// crosses a surface triangle, cap flips or regions (cap_flips.h) hold it off, else a vertex is released
// (false, retry filled; CutError where there is none). Sets out.nearBorder and out.tilted.
struct CrossingStage {
  const BandEdges& band;
  const Border& border;
  const SplitSection& split;
  const Labels& labels;
};
bool holdCapOffSurface(const AttemptSetup& setup, const Releases& releases, const CrossingStage& in, Section& s,
                       SectionCapper& capper, std::vector<uint8_t>& capIsNew, VertexRelease& releaser, Retry& retry,
                       SectionCut& out, PlaneCutDiagnostics& diagnostics);

// One attempt at the cut of the section (attempt.cpp): the stages above. Returns nothing where vertices
// are to be released (retry) and the attempt made again. capper keeps the last attempt's cap. restarts:
// how often this attempt began again with flat elements moved to the other side.
std::optional<SectionCut> attempt(Section& s, const AttemptSetup& setup, const Releases& releases,
                                  SectionCapper& capper, Retry& retry, PlaneCutReport& report, int restarts = 0);

}  // namespace cut::plane
