// Mesh repair: topology fixes on the TriMesh, then CGAL PMP (stitching, hole filling, self-intersection
// removal) on a Surface_mesh. The only translation unit of cut/ with those PMP headers; wrapping is in
// repair_wrap.cpp.
#include "cut/mesh_repair.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/repair_self_intersections.h>
#include <CGAL/Polygon_mesh_processing/stitch_borders.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <numeric>
#include <optional>

#include "engine/aabb_tree.h"
#include "engine/error.h"
#include "engine/mesh_measures.h"
#include "common/timing.h"
#include "engine/mesh_topology.h"

namespace cut {

namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using engine::Aabb;
using engine::Tri;
using engine::TriMesh;
using engine::Vec3;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;

using detail::nowMs;

std::string fmt(const char* format, double a = 0, double b = 0, double c = 0) {
  char line[320];
  std::snprintf(line, sizeof line, format, a, b, c);
  return line;
}

// Drops vertices no triangle uses, keeping the order of the rest.
void compact(TriMesh& m) {
  std::vector<uint32_t> index(m.nVertices(), engine::kBorder);
  std::vector<Vec3> positions;
  for (Tri& t : m.triangles)
    for (uint32_t& v : t) {
      if (index[v] == engine::kBorder) index[v] = uint32_t(positions.size()), positions.push_back(m.positions[v]);
      v = index[v];
    }
  m.positions = std::move(positions);
}

// Triangles whose corners map to three distinct representatives, remapped.
size_t remapAndDropRepeated(TriMesh& m, const std::vector<uint32_t>& root) {
  size_t w = 0;
  for (const Tri& t : m.triangles) {
    const Tri r{root[t[0]], root[t[1]], root[t[2]]};
    if (r[0] != r[1] && r[1] != r[2] && r[0] != r[2]) m.triangles[w++] = r;
  }
  const size_t removed = m.triangles.size() - w;
  m.triangles.resize(w);
  return removed;
}

size_t removeDuplicates(TriMesh& m) {
  std::vector<std::pair<Tri, uint32_t>> keys(m.nTriangles());
  for (uint32_t t = 0; t < m.nTriangles(); ++t) {
    Tri k = m.triangles[t];
    std::sort(k.begin(), k.end());
    keys[t] = {k, t};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<uint8_t> keep(m.nTriangles(), 1);
  size_t removed = 0;
  for (size_t i = 1; i < keys.size(); ++i)
    if (keys[i].first == keys[i - 1].first) keep[keys[i].second] = 0, ++removed;
  size_t w = 0;
  for (size_t t = 0; t < m.nTriangles(); ++t)
    if (keep[t]) m.triangles[w++] = m.triangles[t];
  m.triangles.resize(w);
  return removed;
}

// Removes every triangle on an edge of three or more triangles; the holes left are filled later.
size_t removeNonManifoldEdgeTriangles(TriMesh& m) {
  const engine::MeshAdjacency adjacency(m);
  if (adjacency.nNonManifoldEdges() == 0) return 0;
  size_t w = 0;
  for (uint32_t t = 0; t < m.nTriangles(); ++t) {
    bool onNonManifold = false;
    for (uint32_t i = 0; i < 3; ++i) onNonManifold |= adjacency.opposite(3 * t + i) == engine::kNonManifold;
    if (!onNonManifold) m.triangles[w++] = m.triangles[t];
  }
  const size_t removed = m.triangles.size() - w;
  m.triangles.resize(w);
  return removed;
}

// Components with few triangles or tiny volume next to the largest (checkMesh's TinyIslands rule).
std::pair<size_t, size_t> removeTinyIslands(TriMesh& m, const MeshCheckParams& params) {
  const engine::MeshAdjacency adjacency(m);
  const engine::Components components = engine::connectedComponents(m, adjacency);
  if (components.count < 2) return {0, 0};
  std::vector<size_t> nTriangles(components.count, 0);
  std::vector<double> volume(components.count, 0.0);
  std::vector<uint8_t> closed(components.count, 1);
  for (uint32_t t = 0; t < m.nTriangles(); ++t) {
    const uint32_t c = components.ofTriangle[t];
    ++nTriangles[c];
    const Tri& tri = m.triangles[t];
    volume[c] += glm::dot(m.positions[tri[0]], glm::cross(m.positions[tri[1]], m.positions[tri[2]])) / 6.0;
    for (uint32_t i = 0; i < 3; ++i)
      if (adjacency.opposite(3 * t + i) >= engine::kNonManifold) closed[c] = 0;
  }
  const uint32_t largest = uint32_t(std::max_element(nTriangles.begin(), nTriangles.end()) - nTriangles.begin());
  std::vector<uint8_t> tiny(components.count, 0);
  size_t nIslands = 0, nRemoved = 0;
  for (uint32_t c = 0; c < components.count; ++c) {
    if (c == largest) continue;
    const bool few = double(nTriangles[c]) < params.islandTriangleFraction * double(nTriangles[largest]);
    const bool small =
        closed[c] && closed[largest] && std::abs(volume[c]) < params.islandVolumeFraction * std::abs(volume[largest]);
    if (few || small) tiny[c] = 1, ++nIslands, nRemoved += nTriangles[c];
  }
  if (nIslands == 0) return {0, 0};
  size_t w = 0;
  for (uint32_t t = 0; t < m.nTriangles(); ++t)
    if (!tiny[components.ofTriangle[t]]) m.triangles[w++] = m.triangles[t];
  m.triangles.resize(w);
  return {nIslands, nRemoved};
}

std::optional<SurfaceMesh> toSurfaceMesh(const TriMesh& m) {
  SurfaceMesh sm;
  std::vector<SurfaceMesh::Vertex_index> v;
  v.reserve(m.nVertices());
  for (const Vec3& p : m.positions) v.push_back(sm.add_vertex(Point(p.x, p.y, p.z)));
  for (const Tri& t : m.triangles)
    if (sm.add_face(v[t[0]], v[t[1]], v[t[2]]) == SurfaceMesh::null_face()) return std::nullopt;
  return sm;
}

TriMesh fromSurfaceMesh(const SurfaceMesh& sm) {
  TriMesh m;
  std::vector<uint32_t> index(sm.number_of_vertices() + sm.number_of_removed_vertices(), 0);
  for (auto v : sm.vertices()) {
    index[v.idx()] = uint32_t(m.positions.size());
    const Point& p = sm.point(v);
    m.positions.push_back({p.x(), p.y(), p.z()});
  }
  for (auto f : sm.faces()) {
    Tri t{};
    int i = 0;
    for (auto v : CGAL::vertices_around_face(sm.halfedge(f), sm))
      if (i < 3) t[i++] = index[v.idx()];
    m.triangles.push_back(t);
  }
  return m;
}

// Vertices left at one position (the copies of a split non-manifold vertex) touch, which CGAL and the
// exact test count as an intersection: each copy moves 1 % of the way to the centroid of its own ring,
// into its own solid. Returns the largest move (mm).
double separateCoincidentCopies(TriMesh& m, size_t& moved) {
  std::vector<uint32_t> order(m.nVertices());
  std::iota(order.begin(), order.end(), 0u);
  auto key = [&](uint32_t v) {
    const Vec3& p = m.positions[v];
    return std::array<double, 3>{p.x + 0.0, p.y + 0.0, p.z + 0.0};
  };
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return key(a) < key(b); });
  std::vector<uint32_t> copies;
  for (size_t i = 0; i < order.size(); ++i) {
    const bool samePrev = i > 0 && key(order[i]) == key(order[i - 1]);
    const bool sameNext = i + 1 < order.size() && key(order[i]) == key(order[i + 1]);
    if (samePrev || sameNext) copies.push_back(order[i]);
  }
  moved = copies.size();
  if (copies.empty()) return 0.0;
  const engine::VertexRings rings = engine::vertexRings(m);
  std::vector<Vec3> target(copies.size());
  double largest = 0;
  for (size_t i = 0; i < copies.size(); ++i) {
    const uint32_t v = copies[i];
    Vec3 centroid(0.0);
    const uint32_t n = rings.offsets[v + 1] - rings.offsets[v];
    for (uint32_t k = rings.offsets[v]; k < rings.offsets[v + 1]; ++k) centroid += m.positions[rings.ring[k]];
    target[i] = n > 0 ? m.positions[v] + 0.01 * (centroid / double(n) - m.positions[v]) : m.positions[v];
    largest = std::max(largest, glm::length(target[i] - m.positions[v]));
  }
  for (size_t i = 0; i < copies.size(); ++i) m.positions[copies[i]] = target[i];
  return largest;
}

// The local repairs. Returns nothing when CGAL cannot take the mesh as a polygon mesh (then: wrap).
std::optional<TriMesh> repairLocally(const TriMesh& input, const RepairParams& params, double diagonal,
                                     RepairReport& report) {
  auto step = [&](const std::string& name, size_t count, const std::string& words) {
    report.steps.push_back({name, count, words});
  };
  TriMesh m = input;
  // Weld exactly coincident vertices (STL soups): count them before engine::weldVertices drops unused ones.
  {
    const MeshProblem* unwelded = report.before.find(MeshProblemKind::UnweldedVertices);
    const size_t merged = unwelded ? unwelded->count : 0;
    engine::weldVertices(m, 0.0);
    step("weld", merged, std::to_string(merged) + " coincident vertices merged");
  }
  // Collapse degenerate triangles by their shortest edge (needles vanish; caps become two triangles' worth).
  {
    size_t removed = 0, rounds = 0;
    for (; rounds < 5; ++rounds) {
      const std::vector<uint32_t> roots = degenerateCollapseRoots(m);
      bool any = false;
      for (uint32_t v = 0; v < roots.size() && !any; ++v) any = roots[v] != v;
      if (!any) break;
      removed += remapAndDropRepeated(m, roots);
    }
    compact(m);
    step("degenerate", removed, std::to_string(removed) + " triangles removed by collapsing degenerate triangles");
  }
  {
    const size_t removed = removeDuplicates(m);
    step("duplicates", removed, std::to_string(removed) + " duplicated triangles removed");
  }
  {
    const size_t removed = removeNonManifoldEdgeTriangles(m);
    compact(m);
    step("non_manifold_edges", removed,
         std::to_string(removed) + " triangles on non-manifold edges removed (their holes are filled below)");
  }
  {
    const size_t copies = engine::splitNonManifoldVertices(m);
    step("non_manifold_vertices", copies, std::to_string(copies) + " vertex copies made to split pinched vertices");
  }
  {
    const auto [islands, triangles] = removeTinyIslands(m, params.check);
    compact(m);
    step("tiny_islands", islands,
         std::to_string(islands) + " tiny islands removed (" + std::to_string(triangles) + " triangles)");
  }
  if (m.empty()) return std::nullopt;
  {
    const engine::OrientResult o = engine::orientOutward(m);
    step("orient", o.flipped,
         std::to_string(o.flipped) + " triangles flipped to face outward" + (o.orientable ? "" : " (not orientable)"));
    if (!o.orientable) return std::nullopt;
  }
  std::optional<SurfaceMesh> sm = toSurfaceMesh(m);
  if (!sm) return std::nullopt;
  {
    const size_t before = sm->number_of_halfedges();
    PMP::stitch_borders(*sm);
    sm->collect_garbage();
    const size_t stitched = (before - sm->number_of_halfedges()) / 2;
    step("stitch", stitched, std::to_string(stitched) + " border edges stitched");
  }
  {
    std::vector<SurfaceMesh::Halfedge_index> cycles;
    PMP::extract_boundary_cycles(*sm, std::back_inserter(cycles));
    size_t filled = 0, left = 0, added = 0;
    double widest = 0;
    for (SurfaceMesh::Halfedge_index h : cycles) {
      CGAL::Bbox_3 box;
      for (auto e : CGAL::halfedges_around_face(h, *sm)) box += sm->point(sm->source(e)).bbox();
      const double width = std::sqrt(CGAL::square(box.xmax() - box.xmin()) + CGAL::square(box.ymax() - box.ymin()) +
                                     CGAL::square(box.zmax() - box.zmin()));
      if (width > params.check.smallHoleFraction * diagonal) {
        ++left;
        continue;
      }
      std::vector<SurfaceMesh::Face_index> faces;
      std::vector<SurfaceMesh::Vertex_index> vertices;
      PMP::triangulate_and_refine_hole(*sm, h, std::back_inserter(faces), std::back_inserter(vertices));
      if (faces.empty()) {
        ++left;
        continue;
      }
      ++filled, added += faces.size(), widest = std::max(widest, width);
    }
    report.statedDistance = std::max(report.statedDistance, widest);
    step("fill_holes", filled,
         std::to_string(filled) + " small holes filled with " + std::to_string(added) + " triangles" +
             fmt(" (widest %.3g mm)", widest) + (left ? ", " + std::to_string(left) + " openings too large left" : ""));
  }
  m = fromSurfaceMesh(*sm);
  {
    // Open parts could not be judged before: once their holes are filled, turn them outward too.
    const engine::OrientResult o = engine::orientOutward(m);
    step("orient_filled", o.flipped,
         std::to_string(o.flipped) + " triangles of parts closed by filling flipped outward");
  }
  {
    size_t moved = 0;
    const double largest = separateCoincidentCopies(m, moved);
    report.statedDistance = std::max(report.statedDistance, largest);
    step("separate_copies", moved,
         std::to_string(moved) + fmt(" coincident vertex copies pulled apart (by up to %.3g mm)", largest));
  }
  {
    const size_t pairs = selfIntersectingPairs(m, params.check.maxIntersectionPairs).size();
    size_t after = 0;
    if (pairs > 0) {
      std::optional<SurfaceMesh> s = toSurfaceMesh(m);
      if (!s) return std::nullopt;
      try {
        PMP::experimental::remove_self_intersections(*s, CGAL::parameters::preserve_genus(false));
      } catch (const std::exception&) {
        return std::nullopt;
      }
      s->collect_garbage();
      const double volumeBefore = engine::signedVolume(m);
      m = fromSurfaceMesh(*s);
      after = selfIntersectingPairs(m, params.check.maxIntersectionPairs).size();
      // CGAL removes crossing regions and refills them; when that cuts away bone (a spike through the whole
      // body), more than 1 % of the volume goes: refuse, and let the wrap keep everything.
      if (std::abs(engine::signedVolume(m) - volumeBefore) > 0.01 * std::abs(volumeBefore)) {
        step("self_intersections", 0,
             std::to_string(pairs) +
                 " crossing triangle pairs; removing them would change "
                 "the volume by more than 1 %");
        return std::nullopt;
      }
      // Removal re-meshes the crossing region within its own size: state the region's width.
      if (const MeshProblem* crossing = report.before.find(MeshProblemKind::SelfIntersections))
        report.statedDistance = std::max(report.statedDistance, glm::length(crossing->bbox.size()));
    }
    step("self_intersections", pairs - std::min(pairs, after),
         std::to_string(pairs) + " crossing triangle pairs found, " + std::to_string(after) + " left after removal");
  }
  compact(m);
  return m;
}

// The promise: closed, manifold, consistently oriented outward, no self-intersection, nothing degenerate.
bool keepsThePromise(const MeshDiagnosis& d) {
  for (const MeshProblem& p : d.problems)
    if (p.kind != MeshProblemKind::TinyIslands) return false;
  return true;
}

std::string remaining(const MeshDiagnosis& d) {
  std::string s;
  for (const MeshProblem& p : d.problems) s += (s.empty() ? "" : ", ") + problemKindName(p.kind);
  return s;
}

}  // namespace

RepairResult repairMesh(const TriMesh& mesh, const RepairParams& params) {
  const double t0 = nowMs();
  mesh.validate();
  if (mesh.empty()) throw engine::GeometryError("nothing to repair: the mesh has no triangles");
  RepairResult result;
  RepairReport& report = result.report;
  report.before = checkMesh(mesh, params.check);
  report.timingsMs["check"] = nowMs() - t0;
  const double diagonal = glm::length(report.before.bbox.size());
  if (!(diagonal > 0) || !std::isfinite(diagonal))
    throw engine::GeometryError("nothing to repair: the mesh has no extent");

  if (report.before.clean() && !params.forceWrap) {
    // Nothing to do: the input is returned as it is (no step changes anything on a clean mesh).
    report.after = report.before;
    result.mesh = mesh;
    report.timingsMs["total"] = nowMs() - t0;
    return result;
  }
  std::optional<TriMesh> repaired;
  if (!params.forceWrap) {
    const double t1 = nowMs();
    try {
      repaired = repairLocally(mesh, params, diagonal, report);
    } catch (const engine::GeometryError&) {
      repaired.reset();
    } catch (const std::exception&) {  // a CGAL precondition on a hopeless configuration
      repaired.reset();
    }
    report.timingsMs["repair"] = nowMs() - t1;
    if (repaired) {
      const double t2 = nowMs();
      report.after = checkMesh(*repaired, params.check);
      report.timingsMs["verify"] = nowMs() - t2;
      if (!keepsThePromise(report.after)) repaired.reset();
    }
  }
  if (!repaired) {
    if (!params.allowWrap && !params.forceWrap)
      throw engine::GeometryError((report.after.problems.empty()
                                       ? std::string("the local repairs cannot make it a clean solid")
                                       : "the local repairs leave " + remaining(report.after)) +
                                  "; allow wrapping to get a closed mesh");
    report.wrapped = true;
    report.alpha = params.alpha > 0 ? params.alpha : diagonal / 100.0;
    report.offset = params.offset > 0 ? params.offset : report.alpha / 30.0;
    const double t1 = nowMs();
    TriMesh wrap = alphaWrap(mesh, report.alpha, report.offset);
    report.timingsMs["wrap"] = nowMs() - t1;
    report.steps.push_back({"wrap", wrap.nTriangles(),
                            fmt("wrapped with alpha %.4g mm and offset %.4g mm: ", report.alpha, report.offset) +
                                std::to_string(wrap.nTriangles()) + " triangles"});
    // Wrap vertices lie on the offset surface, so within offset of the input (1 % slack for rounding
    // and the wrap's own refinement).
    report.statedDistance = 1.01 * report.offset;
    const double t2 = nowMs();
    report.after = checkMesh(wrap, params.check);
    report.timingsMs["verify"] = nowMs() - t2;
    if (!keepsThePromise(report.after))
      throw engine::GeometryError("even the wrap is not a clean closed mesh (" + remaining(report.after) +
                                  "); try another --wrap ALPHA,OFFSET");
    repaired = std::move(wrap);
  }
  // Distances, vertex to surface, both ways.
  {
    const double t1 = nowMs();
    const engine::AabbTree inputTree(mesh), outputTree(*repaired);
    double out = 0, in = 0;
    for (const Vec3& p : repaired->positions)
      if (auto c = inputTree.closestPoint(p)) out = std::max(out, c->distance);
    std::vector<uint8_t> used(mesh.nVertices(), 0);
    for (const Tri& t : mesh.triangles)
      for (uint32_t v : t) used[v] = 1;
    for (uint32_t v = 0; v < mesh.nVertices(); ++v)
      if (used[v])
        if (auto c = outputTree.closestPoint(mesh.positions[v])) in = std::max(in, c->distance);
    report.outputToInput = out, report.inputToOutput = in;
    report.timingsMs["distance"] = nowMs() - t1;
  }
  result.mesh = std::move(*repaired);
  report.timingsMs["total"] = nowMs() - t0;
  return result;
}

}  // namespace cut
