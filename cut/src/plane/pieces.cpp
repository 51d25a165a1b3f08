// The last step of section 3.2, "separate the mesh into two regions", made into pieces: one per search
// (section 3.3.6's region search, separate.cpp), and one per component the plane does not reach. The
// largest, and any other that is a large part of the input, stay marks on the input (MarkedPiece) until
// their mesh is first asked for; the others are copied here, vertices renumbered in order of first use.

#include "plane/one_cut.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <memory>

#include "engine/mesh_measures.h"
#include "common/timing.h"
#include "engine/mesh_topology.h"

namespace cut::plane {

using detail::nowMs;

uint32_t OneCut::globalId(uint32_t l) const { return l < s.nInput ? s.globalOf[l] : nv + (l - s.nInput); }

const Vec3& OneCut::positionOf(uint32_t g) const {
  return g < nv ? mesh.positions[g] : s.positions[s.nInput + g - nv];
}

uint32_t OneCut::newPiece(bool above) {
  deferredOf.emplace_back();
  pieces.emplace_back().side = above ? Side::Above : Side::Below;
  pieces.back().storage = std::make_shared<PlaneCutPiece::Storage>();
  sectionElements.emplace_back();
  pieceTriangles.push_back(0);
  return uint32_t(pieces.size() - 1);
}

uint32_t OneCut::pieceOf(uint32_t group) {
  Floods& floods = *searches;
  const uint32_t search = searchOfGroup[group];
  uint32_t& p = search == Floods::kFree ? pieceOfGroup[group] : pieceOfSearch[floods.find(search)];
  if (p == Floods::kFree) p = newPiece(groupSide[group] > 0);
  return p;
}

// An element as a triangle of input ids (new vertices from nv on) and its parent.
Tri OneCut::sectionTriangle(uint32_t e, uint32_t& from) const {
  const SectionCut& sc = *cutSection;
  const bool local = e < nLocal;
  const uint32_t c = e - capBase < nCap ? e - capBase : e - capBase - nCap;
  const Tri t = local ? sc.tris[e] : capFor(c, e - capBase < nCap ? 1 : -1);
  from = local ? sc.parent[e] : kCapTriangle;
  return Tri{globalId(t[0]), globalId(t[1]), globalId(t[2])};
}

// Copies of triangles into piece p, its vertices numbered in order of first use: every add to one piece
// comes between two calls of startPiece (one piece at a time).
void OneCut::startPiece() { newId.begin(nv + (s.positions.size() - s.nInput)); }

void OneCut::add(uint32_t p, Tri t, uint32_t from) {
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
}

// Piece p as marks on the input (see MarkedPiece).
MarkedPiece OneCut::marked(uint32_t p, bool keepFree) const {
  const SectionCut& sc = *cutSection;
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
}

// Piece p left as marks, compacted when its mesh is asked for.
void OneCut::defer(uint32_t p, MarkedPiece&& m) {
  const auto d = deferredOf[p] = std::make_shared<MarkedPiece>(std::move(m));
  PlaneCutPiece::Storage& storage = *pieces[p].storage;
  storage.made.store(false);
  storage.make = [d](PlaneCutPiece::Storage& into) { d->compact(into); };
}

void OneCut::buildPieces() {
  const std::vector<Vec3>& positions = s.positions;
  Floods& floods = *searches;
  pieceOfSearch.assign(nFar, Floods::kFree);
  pieceOfGroup.assign(groupSide.size(), Floods::kFree);
  for (uint32_t e = 0; e < farBase; ++e) sectionElements[pieceOf(groupOf[e])].push_back(e);
  for (uint32_t e = farBase; e < nElements; ++e) pieceOf(groupOf[e]);
  largestPiece = largest == Floods::kFree ? Floods::kFree : pieceOfSearch[floods.find(largest)];
  searchRoot.resize(nFar);  // found once: find() compresses paths
  for (uint32_t f = 0; f < nFar; ++f) searchRoot[f] = floods.find(f);
  // Components the plane does not reach: a solid is a piece of its own; a cavity (capped cuts) goes
  // into the piece around it, below, and is a piece of its own only when none holds it.
  for (uint32_t c = 0; c < target.components().count; ++c)
    if (!touched[c]) (capped && target.componentVolume(c) < 0 ? untouchedCavity : untouchedSolid).push_back(c);
  firstUntouched = uint32_t(pieces.size());
  for (uint32_t c : untouchedSolid) newPiece(componentSide[c] > 0);
  newPositions = std::make_shared<const std::vector<Vec3>>(positions.begin() + s.nInput, positions.end());
  markBox.resize(pieces.size());  // of the pieces left as marks but the largest
  // The other pieces with their volumes (the largest's is the input's less theirs: the pieces
  // partition the solid), so that no pass goes over the largest piece. One that is a large part of the
  // input is left as marks, like the largest.
  size_t othersFar = 0;
  for (uint32_t f = 0; f < nFar; ++f)
    if (searchRoot[f] == f && pieceOfSearch[f] != largestPiece) othersFar += floods.size(f);
  for (uint32_t p = 0; p < pieces.size(); ++p) {
    if (p == largestPiece) continue;
    buildPiece(p);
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
  tBuilt = nowMs();
}

// Piece p (not the largest): copied, or left as marks when it is a large part of the input.
void OneCut::buildPiece(uint32_t p) {
  const SectionCut& sc = *cutSection;
  Floods& floods = *searches;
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
      return;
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

}  // namespace cut::plane
