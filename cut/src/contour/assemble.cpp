// Assembly: the fragment (the smaller region, with the gap strip of a solid cut) gets its own compact
// vertex array; the remainder takes the working arrays, keeping the input's vertex numbering. The
// remainder's volume comes from the input's by local differences, so assembling is not O(#T).
#include "contour_state.h"

namespace cut::contour {

// The remainder's signed volume: the input's, less the triangles that changed or left, plus the
// changed ones that stay, less the strip (the remainder gets it reversed).
double State::remainderVolume(const std::vector<uint32_t>& region, const std::vector<uint32_t>& changed,
                              const std::vector<Tri>& strip) const {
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
  return v;
}

ContourCutResult State::assemble(bool separated, const std::vector<Tri>& strip, const std::vector<uint32_t>& changed) {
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
  report.remainderVolume = remainderVolume(region, changed, strip);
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
  // A solid cut gives two closed solids or none: no open part is ever returned.
  if (params.solid && (!report.fragmentClosed || !report.remainderClosed))
    throw CutError(std::string("the solid cut would leave the ") + (report.fragmentClosed ? "remainder" : "fragment") +
                   " open (the outer and inner contours do not bound one plug of bone here); refused");
  return result;
}

}  // namespace cut::contour
