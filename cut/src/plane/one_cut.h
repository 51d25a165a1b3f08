#pragma once
// Private to the planar cut: one cut of a target by a plane, the stages of section 3.2 in order. The
// stages' shared data is this struct's; each stage is a member function in the file named for it:
// find_section.cpp (the input checks and the section), attempts.cpp (the attempts at its cut, which
// attempt.h splits into the paper's steps), separate.cpp (the region search), measure.cpp (the report's
// measures, with settling), pieces.cpp and cavities.cpp (the output pieces). plane_cut.cpp runs them.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cut/plane_cut.h"
#include "cut/section_cap.h"
#include "plane/attempt.h"
#include "plane/copy_region.h"
#include "plane/id_map.h"
#include "plane/marked_piece.h"
#include "plane/near_input.h"
#include "plane/section.h"
#include "plane/separate.h"
#include "run_both.h"

namespace cut::plane {

struct OneCut {
  // Checks the input (CutError where the cut cannot be made). alsoReleased: input vertices within rho of
  // the plane cut as above or below from the first attempt; toRelease: where settling names the input
  // vertices on the plane whose release may free a split point near them (Settling::stuckAt).
  OneCut(const CutTarget& target, const Plane& plane, const PlaneCutParams& params,
         const std::vector<uint32_t>& alsoReleased, std::vector<uint32_t>& toRelease);
  PlaneCutResult run();  // the stages in order; once

  // === The stages.
  void findSection();
  void searchBeside();   // on a second thread, while cutTheSection runs
  void cutTheSection();  // the attempts
  std::optional<SectionCut> runAttempt(bool releaseAll, Retry& retry);
  void settleAndMeasure();  // on a second thread, while groupElements and buildPieces run
  void groupElements();
  void buildPieces();
  void buildPiece(uint32_t p);
  void placeCavities();

  // === Helpers of the stages.
  double distanceOf(uint32_t v) const { return glm::dot(n, mesh.positions[v]) - offset; }
  Tri capFor(uint32_t c, int8_t sd) const;  // cap triangle c as the part on side sd has it
  uint32_t globalId(uint32_t l) const;      // local vertex -> input ids, new vertices from nv on
  const Vec3& positionOf(uint32_t g) const;
  uint32_t newPiece(bool above);
  uint32_t pieceOf(uint32_t group);
  Tri sectionTriangle(uint32_t e, uint32_t& from) const;
  void startPiece();
  void add(uint32_t p, Tri t, uint32_t from);
  MarkedPiece marked(uint32_t p, bool keepFree) const;
  void defer(uint32_t p, MarkedPiece&& m);
  static IdMap& regionIds();  // this thread's, lent to the searches beside while the attempts run
  static IdMap& pieceIds();

  // === The input.
  const double t0;
  const CutTarget& target;
  const TriMesh& mesh;
  const engine::MeshAdjacency& adjacency;
  const std::vector<uint32_t>& alsoReleased;
  std::vector<uint32_t>& toRelease;
  Vec3 n;  // unit normal
  double offset = 0, rho = 0;
  bool capped = false;
  uint32_t nv = 0, nt = 0;

  // === The section (findSection).
  Section s;
  InputVerticesNear inputNear;
  std::vector<uint8_t> touched;        // per component: the plane reaches it
  std::vector<int8_t> componentSide;  // per component the plane does not reach: its side
  double tFound = 0;

  // === The searches beside the attempts (searchBeside).
  struct FarUse {
    uint32_t triangle;  // the far triangle
    uint64_t edge;      // the edge it shares with the section triangle, in local ids
    bool forward;       // the far triangle runs it from its smaller vertex to its larger
    int8_t side;
  };
  const CutTarget::Patches& patches;
  const std::shared_ptr<Ownership> ownership;
  std::vector<uint32_t>& patchOwner;
  std::vector<FarUse> farUses;
  std::vector<uint32_t> classOf;  // per far use: 2 solid + (above)
  uint32_t nFar = 0;
  std::optional<Floods> searches;  // made on the second thread
  std::vector<RegionCopy> copies;
  IdMap& copyId;
  std::atomic<bool> failed{false};  // the attempts threw: the searches beside stop
  double besideMs = 0.0;

  // === The attempts (cutTheSection).
  PlaneCutResult result;
  PlaneCutReport& report;
  std::map<std::string, double>& timings;
  std::optional<SectionCut> cutSection;
  // Per local input vertex: not snapped to the plane. The clean vertices from the start; nReleased counts
  // the others, released where the cap crossed the surface.
  std::vector<uint8_t> released;
  size_t nClean = 0, nReleased = 0;
  size_t attempts = 0;
  double tLast = 0;
  std::optional<SectionCapper> capper;
  std::vector<uint8_t> changed;  // per local input vertex: at a vertex released since the last attempt
  bool leftAsItWas = false;      // the last attempt had a crossing that no release changes
  double tCut = 0;

  // === Settling and the measures (settleAndMeasure).
  double measureMs = 0.0, settleMs = 0.0;
  std::atomic<bool> settled{false};  // the split points have settled (separate waits where it reads them)
  std::vector<Tri> settledCap;       // the cap as settling left it, where it triangulated a fan anew (else empty)
  std::optional<BandVertices> band;

  // === The groups of section elements (groupElements): local elements, the cap once per side, far uses.
  uint32_t nLocal = 0, nCap = 0, capBase = 0, farBase = 0, nElements = 0;
  bool insideOut = false;  // the input has negative volume: the caps face the other way
  std::vector<uint32_t> groupOf;
  std::vector<int8_t> groupSide;
  std::vector<uint32_t> searchOfGroup;  // per group: one of its far uses
  uint32_t largest = 0;                 // the search still running: the largest piece's, or kFree
  double tFlood = 0;

  // === The pieces (buildPieces, placeCavities).
  std::vector<PlaneCutPiece> pieces;
  std::vector<size_t> pieceTriangles;               // per piece, without compacting the largest
  std::vector<uint32_t> pieceOfSearch;              // per search (a root)
  std::vector<uint32_t> pieceOfGroup;               // per group without a search
  std::vector<std::vector<uint32_t>> sectionElements;  // per piece: local and cap elements
  std::vector<std::shared_ptr<MarkedPiece>> deferredOf;  // per piece left as marks: the marks
  IdMap& newId;
  uint32_t largestPiece = 0;
  std::vector<uint32_t> searchRoot;  // per search, found once: find() compresses paths
  std::vector<uint32_t> untouchedSolid, untouchedCavity;
  uint32_t firstUntouched = 0;
  std::shared_ptr<const std::vector<Vec3>> newPositions;
  std::vector<Aabb> markBox;  // of the pieces left as marks but the largest
  double tBuilt = 0;

  // Last: destroyed first, so that it waits for its thread before the data it reads goes.
  std::optional<detail::Beside> measuring;
};

}  // namespace cut::plane
