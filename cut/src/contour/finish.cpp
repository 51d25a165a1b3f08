// After the blade lifts: sample, insert, separate, close the gap (solid cuts), measure and assemble
// the parts (paper, sections 3.3.4 to 3.3.6 and 4.3).
#include "contour_state.h"

namespace cut::contour {

ContourCutResult State::finish() {
  if (finished) throw CutError("the contour cut is already finished");
  finished = true;
  const double t0 = nowMs();
  Track& outer = tracks[0];
  if (outer.points.size() < 2) throw CutError("a contour needs two points at least");
  const bool closed =
      outer.points.size() >= 3 && glm::length(outer.points.back() - outer.points.front()) <= params.closeDistance;
  if (params.solid && !closed)
    throw CutError("a solid cut needs a closed contour: its ends are " +
                   std::to_string(glm::length(outer.points.back() - outer.points.front())) + " mm apart (more than " +
                   std::to_string(params.closeDistance) + ")");
  report.closed = closed;
  for (int k = 0; k < nTracks; ++k) {
    Track& track = tracks[k];
    track.closed = closed;
    rewalkDirty(track);
    if (closed) storeWalk(track, uint32_t(track.points.size() - 1), walk(track, uint32_t(track.points.size() - 1)));
  }
  // Re-routed nodes that make the contour cross or touch itself (found by the triangulation, before
  // anything changes) give way to the contour as sampled.
  std::vector<Node> sampledNodes[2];
  std::vector<Gap> sampledGaps[2];
  const size_t nPositions = work.pos.size();
  const ContourCutReport unsampled = report;
  ContourCutReport sampledReport;
  double tReroute0 = 0;
  auto sampleAndReroute = [&] {
    const size_t rewalks = report.rewalks;
    report = unsampled;
    for (int k = 0; k < nTracks; ++k) rewalkDirty(tracks[k]);
    report.rewalks += rewalks - unsampled.rewalks;
    for (int k = 0; k < nTracks; ++k) sample(tracks[k]);
    for (int k = 0; k < nTracks; ++k) sampledNodes[k] = tracks[k].nodes, sampledGaps[k] = tracks[k].gaps;
    sampledReport = report;
    if (tReroute0 == 0) tReroute0 = nowMs();
    rerouted = 0;
    rerouteShortSegments();
  };
  sampleAndReroute();
  relocateRefinementVertices(sampleAndReroute);
  const double t1 = nowMs();
  // A re-routed contour that crosses or touches itself (found by the insertion, before the mesh
  // changes) is re-routed again from the contour as sampled, with the stretches at the place it failed
  // left as they are; after three tries, the contour as sampled is inserted.
  for (int attempt = 0;; ++attempt) {
    try {
      insert();
      break;
    } catch (const CutError&) {
      if (rerouted == 0 || insertApplied) throw;
      for (int k = 0; k < nTracks; ++k) tracks[k].nodes = sampledNodes[k], tracks[k].gaps = sampledGaps[k];
      work.pos.resize(nPositions);
      report = sampledReport;
      rerouted = 0;
      if (failedTriangle != kNone) frozenTriangles.insert(failedTriangle);
      if (failedVertex != kNone) frozenVertices.insert(failedVertex);
      failedTriangle = failedVertex = kNone;
      if (attempt < 3) rerouteShortSegments();
    }
  }
  const double t2 = nowMs();
  bool separated = true;
  for (int k = 0; k < nTracks; ++k) separated = separate(tracks[k]) && separated;
  if (params.solid && !separated)
    throw CutError(
        "the solid cut does not separate the bone: the outer or the inner contour does not cut a region "
        "off its surface");
  report.separated = separated;
  const double t3 = nowMs();

  // === The gap (4.3): the strip between the outer and the inner loop, facing out of the fragment.
  std::vector<Tri> strip;
  if (params.solid) {
    std::vector<uint32_t> loops[2];
    for (int k = 0; k < 2; ++k) {
      Track& track = tracks[k];
      for (const Node& n : track.nodes) loops[k].push_back(n.id);
      // Does the fragment's disk run the loop forwards (its half-edge nodes[0] -> nodes[1])?
      const uint32_t h = findHalfEdge(loops[k][0], loops[k][1], track.gaps[0].triangle);
      const bool fragmentSide =
          std::find(track.region.begin(), track.region.end(), engine::triangleOf(h)) != track.region.end();
      const bool forward = (work.tri[engine::triangleOf(h)][h % 3] == loops[k][0]) == fragmentSide;
      // p must run against the outer disk, q along the inner disk.
      if ((k == 0) == forward) std::reverse(loops[k].begin(), loops[k].end());
    }
    strip = closingStrip(loops[0], loops[1]);
    report.stripTriangles = strip.size();
    // The remainder is closed when the input was and the reversed strip covers, in the opposite
    // direction, each contour half-edge the fragment's removal leaves open.
    std::unordered_set<uint32_t> regionSet;
    for (int k = 0; k < 2; ++k) regionSet.insert(tracks[k].region.begin(), tracks[k].region.end());
    std::unordered_map<uint64_t, int> open;
    for (const Tri& t : strip)
      for (int i = 0; i < 3; ++i) ++open[directedKey(t[(i + 1) % 3], t[i])];  // reversed: t[0] t[2] t[1]
    bool closedRemainder = true;
    for (int k = 0; k < 2; ++k) {
      const Track& track = tracks[k];
      for (size_t i = 0; i < track.gaps.size(); ++i) {
        const uint32_t a = track.nodes[i].id, b = track.nodes[(i + 1) % track.nodes.size()].id;
        uint32_t h = findHalfEdge(a, b, track.gaps[i].triangle);
        if (regionSet.count(engine::triangleOf(h))) h = work.opp[h];
        if (h >= engine::kNonManifold || regionSet.count(engine::triangleOf(h))) {
          closedRemainder = false;
          continue;
        }
        const uint32_t x = work.tri[engine::triangleOf(h)][h % 3], y = work.tri[engine::triangleOf(h)][(h + 1) % 3];
        auto it = open.find(directedKey(y, x));
        if (it == open.end() || it->second != 1) closedRemainder = false;
      }
    }
    report.remainderClosed = closedRemainder && target.adjacency().isClosed();
  }
  const double t4 = nowMs();

  // === Measures of what the cut created (before the arrays move into the result).
  std::vector<uint32_t> changed = newTriangles;
  for (uint32_t t = work.nT0; t < work.tri.size(); ++t) changed.push_back(t);
  for (uint32_t t : work.modified) changed.push_back(t);
  std::sort(changed.begin(), changed.end());
  changed.erase(std::unique(changed.begin(), changed.end()), changed.end());
  {
    double shortest = 1e300, smallest = M_PI;
    std::unordered_set<uint64_t> counted;
    auto edge = [&](uint32_t u, uint32_t w) {
      if (!counted.insert(edgeKey(u, w)).second) return;
      const double l = glm::length(work.pos[u] - work.pos[w]);
      shortest = std::min(shortest, l);
      report.newEdgesShorterThanTau += l < tau;
    };
    for (uint32_t t : changed) {
      const Tri& tri = work.tri[t];
      smallest = std::min(smallest, engine::triangleMinAngle(work.pos[tri[0]], work.pos[tri[1]], work.pos[tri[2]]));
      for (int i = 0; i < 3; ++i)
        if (tri[i] >= work.nV0 || tri[(i + 1) % 3] >= work.nV0) edge(tri[i], tri[(i + 1) % 3]);
    }
    for (const Tri& tri : strip) {  // the strip's edges across the wall are new even between old vertices
      smallest = std::min(smallest, engine::triangleMinAngle(work.pos[tri[0]], work.pos[tri[1]], work.pos[tri[2]]));
      for (int i = 0; i < 3; ++i)
        if (!barrier.count(edgeKey(tri[i], tri[(i + 1) % 3])) || tri[i] >= work.nV0 || tri[(i + 1) % 3] >= work.nV0)
          edge(tri[i], tri[(i + 1) % 3]);
    }
    report.shortestNewEdge = shortest < 1e300 ? shortest : 0.0;
    report.smallestNewAngleDeg = smallest * 180.0 / M_PI;
    double dev = 0;
    for (int k = 0; k < nTracks; ++k) dev = std::max(dev, deviation(tracks[k]));
    report.hausdorff = dev;
  }
  const double t5 = nowMs();

  // === Assembly: the fragment (small) gets its own vertices; the remainder takes the working arrays.
  ContourCutResult result;
  for (int k = 0; k < nTracks; ++k) {
    std::vector<Vec3>& traced = k == 0 ? result.tracedContour : result.innerTracedContour;
    std::vector<Vec3>& vertex = k == 0 ? result.vertexContour : result.innerVertexContour;
    traced = tracks[k].points;
    for (const Node& n : tracks[k].nodes) vertex.push_back(work.pos[n.id]);
  }
  std::vector<uint32_t> region;
  if (separated)
    for (int k = 0; k < nTracks; ++k) region.insert(region.end(), tracks[k].region.begin(), tracks[k].region.end());
  {
    std::unordered_map<uint32_t, uint32_t> local;
    auto add = [&](Tri t, uint32_t parent) {
      for (uint32_t& v : t) {
        auto [it, inserted] = local.emplace(v, uint32_t(result.fragment.positions.size()));
        if (inserted) result.fragment.positions.push_back(work.pos[v]);
        v = it->second;
      }
      result.fragment.triangles.push_back(t);
      result.fragmentParent.push_back(parent);
    };
    for (uint32_t t : region) add(work.tri[t], work.origin(t));
    for (const Tri& t : strip) add(t, kStripTriangle);
  }
  // Remainder volume from the input's by local differences: the triangles that changed or left.
  {
    const TriMesh& mesh = target.mesh();
    std::unordered_set<uint32_t> regionSet(region.begin(), region.end());
    double v = report.inputVolume;
    for (uint32_t t : work.modified)
      v -= tetVolume(mesh.positions[mesh.triangles[t][0]], mesh.positions[mesh.triangles[t][1]],
                     mesh.positions[mesh.triangles[t][2]]);
    for (uint32_t t : region)
      if (t < work.nT0 && !work.modified.count(t))
        v -= tetVolume(mesh.positions[mesh.triangles[t][0]], mesh.positions[mesh.triangles[t][1]],
                       mesh.positions[mesh.triangles[t][2]]);
    for (uint32_t t : changed)
      if (!regionSet.count(t)) v += tetVolume(work.corner(t, 0), work.corner(t, 1), work.corner(t, 2));
    for (const Tri& t : strip) v -= tetVolume(work.pos[t[0]], work.pos[t[1]], work.pos[t[2]]);
    report.remainderVolume = v;
  }
  result.remainderParent = std::move(work.parent);
  result.remainder.positions = std::move(work.pos);
  result.remainder.triangles = std::move(work.tri);
  std::sort(region.begin(), region.end(), std::greater<>());
  for (uint32_t t : region) {
    result.remainder.triangles[t] = result.remainder.triangles.back();
    result.remainder.triangles.pop_back();
    result.remainderParent[t] = result.remainderParent.back();
    result.remainderParent.pop_back();
  }
  for (const Tri& t : strip) {
    result.remainder.triangles.push_back({t[0], t[2], t[1]});
    result.remainderParent.push_back(kStripTriangle);
  }
  report.fragmentVolume = engine::signedVolume(result.fragment);
  report.fragmentTriangles = result.fragment.nTriangles();
  report.remainderTriangles = result.remainder.nTriangles();
  {
    const engine::MeshAdjacency fragmentAdjacency(result.fragment);
    report.fragmentClosed = separated && fragmentAdjacency.isClosed() && fragmentAdjacency.isManifold();
  }
  // A solid cut gives two closed solids or none: no open part is ever returned (issue 8, no silent failure).
  if (params.solid && (!report.fragmentClosed || !report.remainderClosed))
    throw CutError(std::string("the solid cut would leave the ") + (report.fragmentClosed ? "remainder" : "fragment") +
                   " open (the outer and inner contours do not bound one plug of bone here); refused");
  const double t6 = nowMs();
  report.timingsMs = {{"project", tProject},       {"refine", tRefine},
                      {"intersect", tIntersect},   {"sample", t1 - t0},
                      {"reroute", t1 - tReroute0}, {"insert", t2 - t1},
                      {"separate", t3 - t2},       {"gap", t4 - t3},
                      {"measure", t5 - t4},        {"assemble", t6 - t5},
                      {"finish", t6 - t0},         {"cut", tProject + tRefine + tIntersect + (t6 - t0)}};
  result.report = report;
  return result;
}

}  // namespace cut::contour
