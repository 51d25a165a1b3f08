// Mesh diagnosis. The only CGAL it needs is the exact kernel and box intersection, for self-intersections.
#include "cut/mesh_check.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <numeric>

#include "common/timing.h"
#include "common/union_find.h"
#include "engine/mesh_topology.h"

namespace cut {

namespace {

using engine::Aabb;
using engine::Tri;
using engine::TriMesh;
using engine::Vec3;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;

using detail::nowMs;

Point toPoint(const Vec3& p) { return {p.x, p.y, p.z}; }

// For each vertex the smallest index at exactly the same position (-0 == +0).
std::vector<uint32_t> coincidentRoots(const TriMesh& mesh) {
  std::vector<uint32_t> order(mesh.nVertices()), root(mesh.nVertices());
  std::iota(order.begin(), order.end(), 0u);
  auto key = [&](uint32_t v) {
    const Vec3& p = mesh.positions[v];
    return std::array<double, 3>{p.x + 0.0, p.y + 0.0, p.z + 0.0};
  };
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    const auto ka = key(a), kb = key(b);
    return ka != kb ? ka < kb : a < b;
  });
  for (size_t i = 0; i < order.size(); ++i)
    root[order[i]] = (i > 0 && key(order[i]) == key(order[i - 1])) ? root[order[i - 1]] : order[i];
  return root;
}

bool isCollinear(const TriMesh& mesh, const Tri& t) {
  return t[0] == t[1] || t[1] == t[2] || t[0] == t[2] ||
         CGAL::collinear(toPoint(mesh.positions[t[0]]), toPoint(mesh.positions[t[1]]), toPoint(mesh.positions[t[2]]));
}

void extendByTriangle(Aabb& box, const TriMesh& mesh, const Tri& t) {
  for (uint32_t v : t) box.extend(mesh.positions[v]);
}

std::string fmt(const char* format, double a = 0, double b = 0) {
  char line[256];
  std::snprintf(line, sizeof line, format, a, b);
  return line;
}

std::string plural(size_t n, const std::string& one, const std::string& many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

struct StopCounting {};

}  // namespace

std::string problemKindName(MeshProblemKind kind) {
  switch (kind) {
    case MeshProblemKind::Empty:
      return "empty";
    case MeshProblemKind::SmallHoles:
      return "small_holes";
    case MeshProblemKind::LargeOpenings:
      return "large_openings";
    case MeshProblemKind::NonManifoldEdges:
      return "non_manifold_edges";
    case MeshProblemKind::NonManifoldVertices:
      return "non_manifold_vertices";
    case MeshProblemKind::InconsistentOrientation:
      return "inconsistent_orientation";
    case MeshProblemKind::InwardComponents:
      return "inward_components";
    case MeshProblemKind::DuplicateTriangles:
      return "duplicate_triangles";
    case MeshProblemKind::DegenerateTriangles:
      return "degenerate_triangles";
    case MeshProblemKind::UnweldedVertices:
      return "unwelded_vertices";
    case MeshProblemKind::TinyIslands:
      return "tiny_islands";
    case MeshProblemKind::SelfIntersections:
      return "self_intersections";
  }
  return "unknown";
}

std::string toolName(MeshTool tool) {
  switch (tool) {
    case MeshTool::PlaneCutSolid:
      return "plane_cut_solid";
    case MeshTool::PlaneCutSurface:
      return "plane_cut_surface";
    case MeshTool::ContourCut:
      return "contour_cut";
    case MeshTool::Haptics:
      return "haptics";
    case MeshTool::Printing3d:
      return "printing_3d";
  }
  return "unknown";
}

bool isDegenerateTriangle(const TriMesh& mesh, const Tri& t) {
  if (isCollinear(mesh, t)) return true;
  const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
  const double longest = std::max({glm::dot(b - a, b - a), glm::dot(c - b, c - b), glm::dot(a - c, a - c)});
  return glm::length(glm::cross(b - a, c - a)) <= 1e-12 * longest;
}

const MeshProblem* MeshDiagnosis::find(MeshProblemKind kind) const {
  for (const MeshProblem& p : problems)
    if (p.kind == kind) return &p;
  return nullptr;
}

std::vector<MeshProblemKind> MeshDiagnosis::kinds() const {
  std::vector<MeshProblemKind> k;
  for (const MeshProblem& p : problems) k.push_back(p.kind);
  return k;
}

std::vector<uint32_t> degenerateCollapseRoots(const TriMesh& mesh) {
  detail::UnionFind roots(coincidentRoots(mesh));
  for (const Tri& t : mesh.triangles) {
    if (!isDegenerateTriangle(mesh, t)) continue;
    int shortest = 0;
    double best = 1e300;
    for (int i = 0; i < 3; ++i) {
      const Vec3 e = mesh.positions[t[(i + 1) % 3]] - mesh.positions[t[i]];
      if (glm::dot(e, e) < best) best = glm::dot(e, e), shortest = i;
    }
    roots.unite(t[shortest], t[(shortest + 1) % 3]);
  }
  return std::move(roots).roots();
}

std::vector<std::pair<uint32_t, uint32_t>> selfIntersectingPairs(const TriMesh& mesh, size_t maxPairs) {
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  if (mesh.empty() || maxPairs == 0) return pairs;
  const std::vector<uint32_t> root = degenerateCollapseRoots(mesh);
  using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, uint32_t, CGAL::Box_intersection_d::ID_EXPLICIT>;
  std::vector<Box> boxes;
  boxes.reserve(mesh.nTriangles());
  for (uint32_t t = 0; t < mesh.nTriangles(); ++t) {
    const Tri& tri = mesh.triangles[t];
    if (isDegenerateTriangle(mesh, {root[tri[0]], root[tri[1]], root[tri[2]]})) continue;
    CGAL::Bbox_3 b = toPoint(mesh.positions[tri[0]]).bbox() + toPoint(mesh.positions[tri[1]]).bbox() +
                     toPoint(mesh.positions[tri[2]]).bbox();
    boxes.emplace_back(b, t);
  }
  auto corner = [&](uint32_t t, int i) { return toPoint(mesh.positions[mesh.triangles[t][i]]); };
  auto callback = [&](const Box& a, const Box& b) {
    const uint32_t s = a.info(), t = b.info();
    Tri rs, rt;
    for (int i = 0; i < 3; ++i) rs[i] = root[mesh.triangles[s][i]], rt[i] = root[mesh.triangles[t][i]];
    int shared = 0, is = -1, it = -1;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (rs[i] == rt[j]) ++shared, is = i, it = j;
    bool hit = false;
    if (shared >= 3) {
      return;  // the same triangle twice: a duplicate, not an intersection
    } else if (shared == 2) {
      // The third corners p, q: the triangles overlap when coplanar with p and q on the same side of the edge.
      int ps = 0, qt = 0;
      for (int i = 0; i < 3; ++i) {
        if (std::find(rt.begin(), rt.end(), rs[i]) == rt.end()) ps = i;
        if (std::find(rs.begin(), rs.end(), rt[i]) == rs.end()) qt = i;
      }
      const Point u = corner(s, (ps + 1) % 3), v = corner(s, (ps + 2) % 3), p = corner(s, ps), q = corner(t, qt);
      hit = CGAL::coplanar(u, v, p, q) && CGAL::coplanar_orientation(u, v, p, q) == CGAL::POSITIVE;
    } else if (shared == 1) {
      const Kernel::Triangle_3 ts(corner(s, 0), corner(s, 1), corner(s, 2)),
          tt(corner(t, 0), corner(t, 1), corner(t, 2));
      const Kernel::Segment_3 oppS(corner(s, (is + 1) % 3), corner(s, (is + 2) % 3));
      const Kernel::Segment_3 oppT(corner(t, (it + 1) % 3), corner(t, (it + 2) % 3));
      hit = CGAL::do_intersect(ts, oppT) || CGAL::do_intersect(tt, oppS);
    } else {
      hit = CGAL::do_intersect(Kernel::Triangle_3(corner(s, 0), corner(s, 1), corner(s, 2)),
                               Kernel::Triangle_3(corner(t, 0), corner(t, 1), corner(t, 2)));
    }
    if (!hit) return;
    pairs.emplace_back(std::min(s, t), std::max(s, t));
    if (pairs.size() >= maxPairs) throw StopCounting{};
  };
  try {
    CGAL::box_self_intersection_d<CGAL::Sequential_tag>(boxes.begin(), boxes.end(), callback);
  } catch (const StopCounting&) {
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

MeshDiagnosis checkMesh(const TriMesh& mesh, const MeshCheckParams& params) {
  const double t0 = nowMs();
  MeshDiagnosis d;
  d.vertices = mesh.nVertices();
  d.triangles = mesh.nTriangles();
  auto add = [&](MeshProblemKind kind, size_t count, const Aabb& box, const std::string& words, bool atLeast = false) {
    d.problems.push_back({kind, count, atLeast, box, words});
  };
  auto verdicts = [&](const std::vector<std::pair<MeshTool, std::string>>& reasons) {
    for (MeshTool tool : {MeshTool::PlaneCutSolid, MeshTool::PlaneCutSurface, MeshTool::ContourCut, MeshTool::Haptics,
                          MeshTool::Printing3d}) {
      std::string why;
      for (const auto& [t, r] : reasons)
        if (t == tool) why += (why.empty() ? "" : "; ") + r;
      d.tools.push_back({tool, why.empty(), why});
    }
  };
  if (mesh.empty()) {
    add(MeshProblemKind::Empty, 0, {}, "the mesh has no triangles: there is nothing to cut, feel or print");
    std::vector<std::pair<MeshTool, std::string>> all;
    for (MeshTool t : {MeshTool::PlaneCutSolid, MeshTool::PlaneCutSurface, MeshTool::ContourCut, MeshTool::Haptics,
                       MeshTool::Printing3d})
      all.push_back({t, "the mesh is empty"});
    verdicts(all);
    d.ms = nowMs() - t0;
    return d;
  }
  // Only the positions triangles use count (a file may carry unused vertices).
  std::vector<uint8_t> used(mesh.nVertices(), 0);
  for (const Tri& t : mesh.triangles)
    for (uint32_t v : t) used[v] = 1;
  for (size_t v = 0; v < mesh.nVertices(); ++v)
    if (used[v]) d.bbox.extend(mesh.positions[v]);
  const double diagonal = glm::length(d.bbox.size());

  // Unwelded vertices: the analysis below sees them merged.
  const std::vector<uint32_t> root = coincidentRoots(mesh);
  {
    size_t n = 0;
    Aabb box;
    for (size_t v = 0; v < mesh.nVertices(); ++v)
      if (used[v] && root[v] != v) ++n, box.extend(mesh.positions[v]);
    if (n > 0)
      add(MeshProblemKind::UnweldedVertices, n, box,
          plural(n, "vertex lies", "vertices lie") +
              " exactly on another vertex without being joined to it (typical of STL): the surface has seams "
              "that open where they should be closed; welding them joins the triangles");
  }

  // Degenerate and duplicate triangles; the analysis mesh has neither repeated corners nor duplicates.
  TriMesh analysis;
  analysis.positions = mesh.positions;
  analysis.triangles.reserve(mesh.nTriangles());
  {
    size_t nDegenerate = 0;
    Aabb degenerateBox;
    for (const Tri& t : mesh.triangles) {
      const Tri r{root[t[0]], root[t[1]], root[t[2]]};
      if (isDegenerateTriangle(mesh, r)) ++nDegenerate, extendByTriangle(degenerateBox, mesh, t);
      if (r[0] != r[1] && r[1] != r[2] && r[0] != r[2]) analysis.triangles.push_back(r);
    }
    if (nDegenerate > 0)
      add(MeshProblemKind::DegenerateTriangles, nDegenerate, degenerateBox,
          plural(nDegenerate, "triangle has", "triangles have") +
              " no area (a repeated corner or three corners on a line): they have no normal and upset cuts and "
              "slicers");
    std::vector<uint32_t> order(analysis.nTriangles());
    std::iota(order.begin(), order.end(), 0u);
    auto sortedKey = [&](uint32_t t) {
      Tri k = analysis.triangles[t];
      std::sort(k.begin(), k.end());
      return k;
    };
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
      const Tri ka = sortedKey(a), kb = sortedKey(b);
      return ka != kb ? ka < kb : a < b;
    });
    std::vector<uint8_t> keep(analysis.nTriangles(), 1);
    size_t nDuplicate = 0;
    Aabb duplicateBox;
    for (size_t i = 1; i < order.size(); ++i)
      if (sortedKey(order[i]) == sortedKey(order[i - 1])) {
        keep[order[i]] = 0, ++nDuplicate;
        extendByTriangle(duplicateBox, analysis, analysis.triangles[order[i]]);
      }
    if (nDuplicate > 0) {
      add(MeshProblemKind::DuplicateTriangles, nDuplicate, duplicateBox,
          plural(nDuplicate, "triangle repeats", "triangles repeat") +
              " another on the same three vertices: a double layer that makes edges non-manifold");
      size_t w = 0;
      for (size_t t = 0; t < analysis.nTriangles(); ++t)
        if (keep[t]) analysis.triangles[w++] = analysis.triangles[t];
      analysis.triangles.resize(w);
    }
  }

  const engine::MeshAdjacency adjacency(analysis);
  const engine::Components components = engine::connectedComponents(analysis, adjacency);
  d.components = components.count;
  // Border loops: small holes and large openings.
  {
    const auto loops = engine::boundaryLoops(analysis, adjacency);
    size_t nSmall = 0, nLarge = 0, edgesSmall = 0, edgesLarge = 0;
    double widestSmall = 0, widestLarge = 0;
    Aabb smallBox, largeBox;
    for (const auto& loop : loops) {
      Aabb box;
      for (uint32_t v : loop) box.extend(analysis.positions[v]);
      const double width = glm::length(box.size());
      if (width <= params.smallHoleFraction * diagonal) {
        ++nSmall, edgesSmall += loop.size(), widestSmall = std::max(widestSmall, width), smallBox.extend(box);
      } else {
        ++nLarge, edgesLarge += loop.size(), widestLarge = std::max(widestLarge, width), largeBox.extend(box);
      }
    }
    if (nSmall > 0)
      add(MeshProblemKind::SmallHoles, nSmall, smallBox,
          plural(nSmall, "small hole", "small holes") + " (" + plural(edgesSmall, "border edge", "border edges") +
              fmt(", up to %.3g mm across): the surface does not enclose a solid; repair can fill them", widestSmall));
    if (nLarge > 0)
      add(MeshProblemKind::LargeOpenings, nLarge, largeBox,
          plural(nLarge, "large opening", "large openings") + " (" + plural(edgesLarge, "border edge", "border edges") +
              fmt(", up to %.3g mm across): this is an open surface, not a solid; only wrapping can close it",
                  widestLarge));
  }
  // Non-manifold edges and vertices.
  if (adjacency.nNonManifoldEdges() > 0) {
    Aabb box;
    for (uint32_t h = 0; h < adjacency.nHalfEdges(); ++h)
      if (adjacency.opposite(h) == engine::kNonManifold) extendByTriangle(box, analysis, analysis.triangles[h / 3]);
    const size_t n = adjacency.nNonManifoldEdges();
    add(MeshProblemKind::NonManifoldEdges, n, box,
        plural(n, "edge is", "edges are") +
            " shared by three or more triangles (fins, glued parts): inside and outside are not defined there");
  }
  if (adjacency.nNonManifoldVertices() > 0) {
    TriMesh split = analysis;
    engine::splitNonManifoldVertices(split);
    Aabb box;
    for (size_t v = analysis.nVertices(); v < split.nVertices(); ++v) box.extend(split.positions[v]);
    const size_t n = adjacency.nNonManifoldVertices();
    add(MeshProblemKind::NonManifoldVertices, n, box,
        plural(n, "vertex joins", "vertices join") +
            " parts that touch only at that point: a cut or a printer treats them as one pinched solid");
  }
  // Orientation: inconsistent edges, per component.
  std::vector<uint8_t> componentConsistent(components.count, 1), componentClosed(components.count, 1);
  {
    size_t n = 0;
    Aabb box;
    for (uint32_t h = 0; h < adjacency.nHalfEdges(); ++h) {
      const uint32_t o = adjacency.opposite(h);
      const uint32_t c = components.ofTriangle[h / 3];
      if (o >= engine::kNonManifold) {
        componentClosed[c] = 0;
        continue;
      }
      if (analysis.triangles[h / 3][h % 3] == analysis.triangles[o / 3][o % 3]) {
        componentConsistent[c] = 0;
        if (h < o) ++n, extendByTriangle(box, analysis, analysis.triangles[h / 3]);
      }
    }
    if (n > 0)
      add(MeshProblemKind::InconsistentOrientation, n, box,
          plural(n, "edge joins", "edges join") +
              " triangles facing opposite ways: the surface's outside flips there, so volumes and cuts are wrong");
  }
  // Inward-facing closed components: those orientOutward turns over as a whole.
  std::vector<size_t> componentTriangles(components.count, 0);
  std::vector<double> componentVolume(components.count, 0.0);
  for (size_t t = 0; t < analysis.nTriangles(); ++t) {
    const uint32_t c = components.ofTriangle[t];
    ++componentTriangles[c];
    const Tri& tri = analysis.triangles[t];
    componentVolume[c] +=
        glm::dot(analysis.positions[tri[0]], glm::cross(analysis.positions[tri[1]], analysis.positions[tri[2]])) / 6.0;
  }
  {
    TriMesh oriented = analysis;
    engine::orientOutward(oriented);
    std::vector<size_t> flipped(components.count, 0);
    for (size_t t = 0; t < analysis.nTriangles(); ++t)
      if (oriented.triangles[t] != analysis.triangles[t]) ++flipped[components.ofTriangle[t]];
    size_t n = 0;
    Aabb box;
    for (uint32_t c = 0; c < components.count; ++c)
      if (componentClosed[c] && componentConsistent[c] && flipped[c] == componentTriangles[c]) {
        ++n;
        for (size_t t = 0; t < analysis.nTriangles(); ++t)
          if (components.ofTriangle[t] == c) extendByTriangle(box, analysis, analysis.triangles[t]);
      }
    if (n > 0)
      add(MeshProblemKind::InwardComponents, n, box,
          plural(n, "closed part faces", "closed parts face") +
              " inward (negative volume, and not a cavity inside another part): normals point into the bone");
  }
  // Tiny islands, next to the largest component.
  if (components.count > 1) {
    uint32_t largest = 0;
    for (uint32_t c = 1; c < components.count; ++c)
      if (componentTriangles[c] > componentTriangles[largest]) largest = c;
    std::vector<uint8_t> tiny(components.count, 0);
    size_t n = 0, nTriangles = 0;
    for (uint32_t c = 0; c < components.count; ++c) {
      if (c == largest) continue;
      const bool few =
          double(componentTriangles[c]) < params.islandTriangleFraction * double(componentTriangles[largest]);
      const bool small =
          componentClosed[c] && componentClosed[largest] &&
          std::abs(componentVolume[c]) < params.islandVolumeFraction * std::abs(componentVolume[largest]);
      if (few || small) tiny[c] = 1, ++n, nTriangles += componentTriangles[c];
    }
    if (n > 0) {
      Aabb box;
      for (size_t t = 0; t < analysis.nTriangles(); ++t)
        if (tiny[components.ofTriangle[t]]) extendByTriangle(box, analysis, analysis.triangles[t]);
      add(MeshProblemKind::TinyIslands, n, box,
          plural(n, "tiny island", "tiny islands") + " (" + plural(nTriangles, "triangle", "triangles") +
              ") float apart from the main part: segmentation specks that repair removes");
    }
  }
  // Self-intersections, exactly.
  size_t nIntersections = 0;
  if (params.selfIntersections) {
    const auto pairs = selfIntersectingPairs(mesh, params.maxIntersectionPairs);
    nIntersections = pairs.size();
    if (!pairs.empty()) {
      Aabb box;
      for (const auto& [s, t] : pairs)
        extendByTriangle(box, mesh, mesh.triangles[s]), extendByTriangle(box, mesh, mesh.triangles[t]);
      const bool capped = pairs.size() >= params.maxIntersectionPairs;
      add(MeshProblemKind::SelfIntersections, pairs.size(), box,
          (capped ? "at least " : "") + plural(pairs.size(), "pair", "pairs") +
              " of triangles cross each other: the surface passes through itself, so inside and outside are "
              "ambiguous there",
          capped);
    }
  }
  std::sort(d.problems.begin(), d.problems.end(),
            [](const MeshProblem& a, const MeshProblem& b) { return int(a.kind) < int(b.kind); });

  // What each tool needs (the preconditions cut/, haptic/ and a slicer check).
  std::vector<std::pair<MeshTool, std::string>> reasons;
  const bool unwelded = d.has(MeshProblemKind::UnweldedVertices);
  const bool open = adjacency.nBoundaryEdges() > 0 || unwelded;
  const bool inconsistent = d.has(MeshProblemKind::InconsistentOrientation);
  const bool inward = d.has(MeshProblemKind::InwardComponents);
  for (MeshTool t : {MeshTool::PlaneCutSolid, MeshTool::PlaneCutSurface, MeshTool::ContourCut, MeshTool::Haptics,
                     MeshTool::Printing3d}) {
    if (adjacency.nNonManifoldEdges() > 0) reasons.push_back({t, "it has non-manifold edges"});
    if (d.has(MeshProblemKind::DuplicateTriangles)) reasons.push_back({t, "it has duplicated triangles"});
    if (inconsistent) reasons.push_back({t, "its orientation is inconsistent"});
    if (unwelded && (t == MeshTool::PlaneCutSurface || t == MeshTool::ContourCut))
      reasons.push_back({t, "its vertices are not welded"});
  }
  for (MeshTool t : {MeshTool::PlaneCutSolid, MeshTool::Haptics, MeshTool::Printing3d}) {
    if (open) reasons.push_back({t, "it is not closed"});
    if (inward) reasons.push_back({t, "parts of it face inward"});
  }
  if (nIntersections > 0) {
    reasons.push_back({MeshTool::PlaneCutSolid, "it intersects itself (the cap may cross the surface)"});
    reasons.push_back({MeshTool::Printing3d, "it intersects itself"});
  }
  if (adjacency.nNonManifoldVertices() > 0) reasons.push_back({MeshTool::Printing3d, "it has non-manifold vertices"});
  verdicts(reasons);
  d.ms = nowMs() - t0;
  return d;
}

}  // namespace cut
