// The blade stroke: the working copy of the mesh, each traced point projected (and, for solid cuts,
// cast along the blade to the inner surface, 4.3), refined around and walked to (3.3.2, 3.3.3).
#include "contour_state.h"

namespace cut::contour {

State::State(const CutTarget& t, const engine::AabbTree& tr, const ContourCutParams& p)
    : target(t), tree(tr), params(p) {
  const TriMesh& mesh = t.mesh();
  if (!(p.tau > 0) || !std::isfinite(p.tau)) throw CutError("tau must be a positive number of mm");
  if (mesh.empty()) throw CutError("the mesh is empty");
  const engine::MeshAdjacency& adjacency = t.adjacency();
  if (adjacency.nNonManifoldEdges() > 0)
    throw CutError("the mesh has " + std::to_string(adjacency.nNonManifoldEdges()) +
                   " non-manifold edges; repair it first (skullcut repair)");
  if (!adjacency.isConsistentlyOriented())
    throw CutError("the mesh is not consistently oriented; repair it first (skullcut repair)");
  if (p.solid) {
    if (!adjacency.isClosed()) throw CutError("a solid cut needs a closed mesh");
    const double l = glm::length(p.direction);
    if (!(l > 0) || !std::isfinite(l)) throw CutError("a solid cut needs a non-zero blade direction");
    direction = p.direction / l;
    nTracks = 2;
  }
  tau = p.tau;
  delta = 5.0 * tau * tau;
  // Room to grow, so that the cut never copies the whole mesh to append a vertex or a triangle.
  const size_t extraV = mesh.nVertices() / 16 + 4096, extraT = mesh.nTriangles() / 16 + 8192;
  work.pos.reserve(mesh.nVertices() + extraV);
  work.pos.assign(mesh.positions.begin(), mesh.positions.end());
  work.tri.reserve(mesh.nTriangles() + extraT);
  work.tri.assign(mesh.triangles.begin(), mesh.triangles.end());
  work.opp.reserve(3 * (mesh.nTriangles() + extraT));
  work.parent.reserve(mesh.nTriangles() + extraT);
  work.parent.resize(mesh.nTriangles());
  std::iota(work.parent.begin(), work.parent.end(), 0u);
  stamp.assign(work.tri.capacity(), 0);  // the searches' marks, allocated before the blade lifts
  work.nT0 = uint32_t(mesh.nTriangles());
  work.nV0 = uint32_t(mesh.nVertices());
  work.opp.resize(adjacency.nHalfEdges());  // within the reserved capacity
  for (size_t h = 0; h < work.opp.size(); ++h) work.opp[h] = adjacency.opposite(uint32_t(h));
  report.tau = tau;
  report.upsilon = tau;
  report.delta = delta;
  report.solid = p.solid;
  report.inputVolume = t.volume();
}

Vec3 State::project(const Vec3& p, uint32_t& triangle) const {
  const auto c = tree.closestPoint(p, params.maxOffSurface);
  if (!c)
    throw CutError("the contour leaves the surface: " + at(p) + " is farther than " +
                   std::to_string(params.maxOffSurface) + " mm from it");
  triangle = work.locate(c->triangle, c->point);
  return c->point;
}

void State::addTo(Track& track, const Vec3& p, uint32_t triangle) {
  const uint32_t pi = uint32_t(track.points.size());
  track.points.push_back(p);
  track.triangle.push_back(triangle);
  track.pointsIn[triangle].push_back(pi);
  double t0 = nowMs();
  refine(track, pi);
  double t1 = nowMs();
  tRefine += t1 - t0;
  try {
    rewalkDirty(track);
    if (pi > 0) storeWalk(track, pi - 1, walk(track, pi - 1));
  } catch (...) {
    auto& in = track.pointsIn[track.triangle[pi]];
    in.erase(std::remove(in.begin(), in.end(), pi), in.end());
    track.points.pop_back();
    track.triangle.pop_back();
    if (track.walks.size() > (pi > 0 ? pi - 1 : 0)) track.walks.resize(pi > 0 ? pi - 1 : 0);
    tIntersect += nowMs() - t1;
    throw;
  }
  tIntersect += nowMs() - t1;
}

void State::addPoint(const Vec3& raw) {
  if (finished) throw CutError("the contour cut is already finished");
  if (!std::isfinite(raw.x) || !std::isfinite(raw.y) || !std::isfinite(raw.z))
    throw CutError("a contour point is not a finite number");
  const double t0 = nowMs();
  uint32_t outerTri = 0, innerTri = 0;
  const Vec3 outer = project(raw, outerTri);
  Vec3 inner{0.0};
  if (params.solid) {
    const Vec3 n = work.normal(outerTri);
    if (glm::dot(n, direction) >= 0)
      throw CutError("the blade direction points out of the bone at " + at(outer) + "; reverse --direction");
    const auto hit = tree.rayCast(outer, direction, 1e-6 * std::max(1.0, glm::length(outer)));
    if (!hit) throw CutError("the blade direction finds no inner surface beyond " + at(outer));
    const TriMesh& mesh = target.mesh();
    const Tri& ht = mesh.triangles[hit->triangle];
    inner =
        (1 - hit->u - hit->v) * mesh.positions[ht[0]] + hit->u * mesh.positions[ht[1]] + hit->v * mesh.positions[ht[2]];
    innerTri = work.locate(hit->triangle, inner);
    if (glm::dot(work.normal(innerTri), direction) <= 0)
      throw CutError("the blade direction does not leave the bone wall beyond " + at(outer));
  }
  tProject += nowMs() - t0;
  addTo(tracks[0], outer, outerTri);
  if (params.solid) {
    try {
      addTo(tracks[1], inner, innerTri);
    } catch (...) {
      // keep the two tracks in step: forget the outer point too
      Track& t = tracks[0];
      const uint32_t pi = uint32_t(t.points.size() - 1);
      auto& in = t.pointsIn[t.triangle[pi]];
      in.erase(std::remove(in.begin(), in.end(), pi), in.end());
      t.points.pop_back();
      t.triangle.pop_back();
      if (pi > 0) t.walks.resize(pi - 1);
      throw;
    }
  }
}

}  // namespace cut::contour

namespace cut {

using contour::nowMs;
using engine::Tri;
using engine::TriMesh;
using engine::Vec3;

struct ContourCutSession::Impl : contour::State {
  using State::State;
};

ContourCutSession::ContourCutSession(const CutTarget& target, const engine::AabbTree& tree,
                                     const ContourCutParams& params)
    : impl_(std::make_unique<Impl>(target, tree, params)) {}
ContourCutSession::~ContourCutSession() = default;

void ContourCutSession::addPoint(const Vec3& p) { impl_->addPoint(p); }
size_t ContourCutSession::nPoints() const { return impl_->tracks[0].points.size(); }
ContourCutResult ContourCutSession::finish() { return impl_->finish(); }

ContourCutResult cutByContour(const CutTarget& target, const engine::AabbTree& tree, const std::vector<Vec3>& polyline,
                              const ContourCutParams& params) {
  ContourCutSession session(target, tree, params);
  for (const Vec3& p : polyline) session.addPoint(p);
  return session.finish();
}

ContourCutResult cutByContour(const TriMesh& mesh, const std::vector<Vec3>& polyline, const ContourCutParams& params) {
  const double t0 = nowMs();
  const CutTarget target(mesh);
  const engine::AabbTree tree(mesh);
  const double prepare = nowMs() - t0;
  ContourCutResult result = cutByContour(target, tree, polyline, params);
  result.report.timingsMs["prepare"] = prepare;
  result.report.timingsMs["cut"] += prepare;
  return result;
}

void compactMesh(TriMesh& mesh) {
  std::vector<uint32_t> id(mesh.nVertices(), contour::kNone);
  for (const Tri& t : mesh.triangles)
    for (uint32_t v : t) id[v] = 0;
  uint32_t next = 0;
  for (uint32_t v = 0; v < id.size(); ++v) {
    if (id[v] == contour::kNone) continue;
    id[v] = next;
    mesh.positions[next++] = mesh.positions[v];  // next <= v
  }
  mesh.positions.resize(next);
  for (Tri& t : mesh.triangles)
    for (uint32_t& v : t) v = id[v];
}

}  // namespace cut
