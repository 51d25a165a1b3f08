// Not the paper's steps, but what a solid needs: a piece of negative volume (the inside of a bone's inner
// table, an air cell) that no longer touches its solid after the cut goes into the smallest positive piece
// on its side that encloses it, so that every piece is a solid. A box that holds the cavity's decides
// where one piece's does, the parity of a ray where several do.

#include "plane/one_cut.h"

#include <glm/vector_relational.hpp>
#include <span>

#include "plane/solids.h"

namespace cut::plane {

// A piece of negative volume (the inside of a bone's inner table, an air cell) that no
// longer touches its solid after the cut belongs to the smallest positive piece on its side that
// encloses it, so every piece is a solid. When one positive piece on its side has a box holding the
// cavity's box, that is the one (a valid solid nests every cavity in a solid); when several do, the
// parity of a ray through each (O(#T) of the candidate) decides. The largest piece's box is taken as
// that of the components the plane reaches (it holds the piece's); a cavity the plane does not reach
// goes into it without a copy (its patches are marked kKept).
void OneCut::placeCavities() {
  if (!capped) return;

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

}  // namespace cut::plane
