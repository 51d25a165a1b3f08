// The contour (blade) cut's promises on every cut: closed contours traced on real closed meshes (the CT
// skull, the phantom, libcgal-demo meshes), open contours from border to border on real open meshes,
// solid cuts through the bone wall of the phantom and the CT skull, and each refusal.
#include "cut/contour_cut.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <map>
#include <optional>
#include <random>
#include <set>

#include "cut/contour_gap.h"
#include "engine/aabb_tree.h"
#include "engine/default_data.h"
#include "engine/mesh_io.h"
#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"
#include "engine/phantom.h"
#include "test_support.h"

using namespace engine;
using cut::ContourCutParams;
using cut::ContourCutResult;

namespace {

struct NamedMesh {
  std::string name;
  TriMesh mesh;
  double tau;
};

double diagonal(const TriMesh& m) { return glm::length(m.bounds().size()); }

const std::vector<NamedMesh>& closedMeshes() {
  static const std::vector<NamedMesh> meshes = [] {
    std::vector<NamedMesh> out;
    out.push_back({"skull (CT)", defaultSkullMesh(), 0.25});
    out.push_back({"phantom", skullPhantom({2.0}), 0.25});
    for (const char* name : {"bunny00", "femur", "elephant", "fandisk", "sphere966", "knot1"}) {
      const std::string path = test::cgalDataDir() + "/meshes/" + name + ".off";
      TriMesh m = readMesh(path);
      const double d = diagonal(m);
      out.push_back({name, std::move(m), 2e-3 * d});
    }
    return out;
  }();
  return meshes;
}

// Area-weighted normal of the triangles within radius of p.
Vec3 normalNear(const TriMesh& m, const AabbTree& tree, const Vec3& p, double radius) {
  Vec3 n(0.0);
  tree.visit(
      [&](const Vec3& lo, const Vec3& hi) {
        return glm::all(glm::lessThanEqual(lo, p + radius)) && glm::all(glm::greaterThanEqual(hi, p - radius));
      },
      [&](uint32_t t) {
        const Vec3 a = m.positions[m.triangles[t][0]], b = m.positions[m.triangles[t][1]],
                   c = m.positions[m.triangles[t][2]];
        if (glm::length((a + b + c) / 3.0 - p) < radius) n += glm::cross(b - a, c - a);
      });
  return glm::length(n) > 0 ? glm::normalize(n) : Vec3(0, 0, 1);
}

// A blade path: a circle of radius r in the tangent plane at the surface point nearest to centre,
// projected point by point onto the surface, every `spacing` mm (a traced path, closed: the last point
// comes back next to the first).
std::vector<Vec3> circleOnSurface(const TriMesh& m, const AabbTree& tree, const Vec3& centre, double r, double spacing,
                                  Vec3* normalOut = nullptr) {
  const Vec3 c = tree.closestPoint(centre)->point;
  const Vec3 n = normalNear(m, tree, c, r);
  const Vec3 helper = std::abs(n.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  const Vec3 u = glm::normalize(glm::cross(n, helper)), v = glm::cross(n, u);
  const int count = std::max(12, int(std::ceil(2 * M_PI * r / spacing)));
  std::vector<Vec3> points;
  for (int i = 0; i < count; ++i) {
    const double a = 2 * M_PI * i / count;
    points.push_back(tree.closestPoint(c + r * (std::cos(a) * u + std::sin(a) * v))->point);
  }
  if (normalOut) *normalOut = n;
  return points;
}

// Whether a traced path is continuous, like a blade's: no jump longer than maxStep (a projection that
// jumps to another part of a strongly curved surface is no blade path).
bool continuous(const std::vector<Vec3>& path, double maxStep) {
  for (size_t i = 0; i < path.size(); ++i)
    if (glm::length(path[(i + 1) % path.size()] - path[i]) > maxStep) return false;
  return true;
}

double distanceToPolyline(const Vec3& p, const std::vector<Vec3>& line, bool closed) {
  double best = 1e300;
  const size_t n = line.size(), segments = closed ? n : n - 1;
  for (size_t i = 0; i < segments; ++i) {
    const Vec3 a = line[i], b = line[(i + 1) % n], ab = b - a;
    const double l2 = glm::dot(ab, ab);
    const double t = l2 > 0 ? std::clamp(glm::dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, glm::length(p - (a + t * ab)));
  }
  if (n == 1) best = glm::length(p - line[0]);
  return best;
}

using PosKey = std::array<double, 3>;
PosKey key(const Vec3& p) { return {p.x, p.y, p.z}; }
using PosEdge = std::pair<PosKey, PosKey>;
PosEdge edgeOf(const Vec3& a, const Vec3& b) {
  PosKey x = key(a), y = key(b);
  return x < y ? PosEdge{x, y} : PosEdge{y, x};
}

// Undirected edges of a mesh by position, with the number of triangles on each.
std::map<PosEdge, int> edgeUses(const TriMesh& m) {
  std::map<PosEdge, int> uses;
  for (const Tri& t : m.triangles)
    for (int i = 0; i < 3; ++i) ++uses[edgeOf(m.positions[t[i]], m.positions[t[(i + 1) % 3]])];
  return uses;
}

std::set<PosEdge> contourEdges(const std::vector<Vec3>& contour, bool closed) {
  std::set<PosEdge> edges;
  const size_t n = contour.size();
  for (size_t i = 0; i + (closed ? 0 : 1) < n; ++i) edges.insert(edgeOf(contour[i], contour[(i + 1) % n]));
  return edges;
}

double sumAbsTets(const TriMesh& m) {
  double s = 0;
  for (const Tri& t : m.triangles)
    s += std::abs(glm::dot(m.positions[t[0]], glm::cross(m.positions[t[1]], m.positions[t[2]]))) / 6.0;
  return s;
}

struct PromiseStats {
  size_t cuts = 0, shortEdges = 0, newEdges = 0;
  double worstDeviationOverTau = 0, shortestOverTau = 1e300;
};

// Every promise of DESIGN.md for one contour cut. expectSeparated: whether the contour must cut the
// mesh in two.
void expectPromises(const TriMesh& input, const ContourCutResult& r, double tau, bool expectSeparated,
                    PromiseStats* stats = nullptr) {
  const cut::ContourCutReport& rep = r.report;
  EXPECT_DOUBLE_EQ(rep.tau, tau);
  EXPECT_DOUBLE_EQ(rep.upsilon, tau);
  EXPECT_DOUBLE_EQ(rep.delta, 5 * tau * tau);
  ASSERT_EQ(rep.separated, expectSeparated);
  EXPECT_EQ(r.fragmentParent.size(), r.fragment.nTriangles());
  EXPECT_EQ(r.remainderParent.size(), r.remainder.nTriangles());
  // The remainder keeps the input's vertex numbering.
  ASSERT_GE(r.remainder.nVertices(), input.nVertices());
  for (size_t v = 0; v < input.nVertices(); v += 97) EXPECT_EQ(r.remainder.positions[v], input.positions[v]);
  // Deviation: every vertex-contour point within tau of the traced contour, and back (sampled), and
  // the report's Hausdorff figure within tau too.
  const bool closed = rep.closed;
  const std::vector<std::pair<const std::vector<Vec3>*, const std::vector<Vec3>*>> pairs = {
      {&r.vertexContour, &r.tracedContour}, {&r.innerVertexContour, &r.innerTracedContour}};
  double worst = 0;
  for (const auto& [vertex, traced] : pairs) {
    if (vertex->empty()) continue;
    for (const Vec3& p : *vertex) worst = std::max(worst, distanceToPolyline(p, *traced, closed));
    for (const Vec3& p : *traced) worst = std::max(worst, distanceToPolyline(p, *vertex, closed));
  }
  EXPECT_LE(worst, tau * (1 + 1e-9));
  EXPECT_LE(rep.hausdorff, tau * (1 + 1e-9));
  // Every contour segment is an edge: of the remainder, and of the fragment when separated.
  const auto remainderEdges = edgeUses(r.remainder);
  const auto fragmentEdges = edgeUses(r.fragment);
  std::set<PosEdge> contour = contourEdges(r.vertexContour, closed);
  if (!r.innerVertexContour.empty()) {
    const auto inner = contourEdges(r.innerVertexContour, closed);
    contour.insert(inner.begin(), inner.end());
  }
  for (const PosEdge& e : contour) {
    EXPECT_TRUE(remainderEdges.count(e)) << "a contour segment is not an edge of the remainder";
    if (expectSeparated) {
      EXPECT_TRUE(fragmentEdges.count(e)) << "a contour segment is not an edge of the fragment";
    }
  }
  // Topology of the parts.
  const MeshAdjacency inputAdjacency(input);
  const MeshAdjacency ra(r.remainder);
  EXPECT_TRUE(ra.isManifold());
  EXPECT_TRUE(ra.isConsistentlyOriented());
  EXPECT_EQ(ra.nNonManifoldEdges(), 0u);
  if (expectSeparated) {
    const MeshAdjacency fa(r.fragment);
    EXPECT_TRUE(fa.isManifold());
    EXPECT_TRUE(fa.isConsistentlyOriented());
    EXPECT_LE(r.fragment.nTriangles(), r.remainder.nTriangles() + 2 * rep.stripTriangles);
    if (rep.solid) {
      EXPECT_TRUE(fa.isClosed());
      EXPECT_TRUE(ra.isClosed());
      EXPECT_TRUE(rep.fragmentClosed);
      EXPECT_TRUE(rep.remainderClosed);
      EXPECT_GT(signedVolume(r.fragment), 0.0);
    } else {
      // Surface cut: the contour is the shared border; other border edges are the input's.
      std::set<PosEdge> fragmentBorder, remainderBorder;
      for (const auto& [e, n] : fragmentEdges)
        if (n == 1) fragmentBorder.insert(e);
      for (const auto& [e, n] : remainderEdges)
        if (n == 1) remainderBorder.insert(e);
      for (const PosEdge& e : contour) {
        EXPECT_TRUE(fragmentBorder.count(e));
        EXPECT_TRUE(remainderBorder.count(e));
      }
      size_t shared = 0;
      for (const PosEdge& e : fragmentBorder) shared += remainderBorder.count(e);
      EXPECT_EQ(shared, contour.size());
      if (inputAdjacency.isClosed()) {
        EXPECT_EQ(fragmentBorder.size(), contour.size());
        EXPECT_EQ(remainderBorder.size(), contour.size());
      }
    }
  } else {
    EXPECT_TRUE(r.fragment.empty());
    EXPECT_EQ(ra.isClosed(), inputAdjacency.isClosed());
  }
  // Volumes add up (signed volumes: meaningful for open parts too, as their sum is the input's).
  const double v0 = signedVolume(input), scale = std::max(std::abs(v0), sumAbsTets(input));
  const double vf = signedVolume(r.fragment), vr = signedVolume(r.remainder);
  EXPECT_NEAR(vf + vr, v0, 1e-9 * scale);
  EXPECT_NEAR(rep.fragmentVolume, vf, 1e-9 * scale);
  EXPECT_NEAR(rep.remainderVolume, vr, 1e-9 * scale);
  if (!rep.solid) {
    EXPECT_NEAR(surfaceArea(r.fragment) + surfaceArea(r.remainder), surfaceArea(input), 1e-9 * surfaceArea(input));
  }
  // New edges: those with a vertex the input does not have. The report counts those shorter than tau.
  std::set<PosKey> inputPositions;
  for (const Vec3& p : input.positions) inputPositions.insert(key(p));
  size_t shortCount = 0, newCount = 0;
  double shortest = 1e300;
  std::set<PosEdge> counted;
  for (const TriMesh* part : {&r.fragment, &r.remainder})
    for (const auto& [e, n] : edgeUses(*part)) {
      if (inputPositions.count(e.first) && inputPositions.count(e.second)) continue;
      if (!counted.insert(e).second) continue;
      const double l =
          glm::length(Vec3(e.first[0], e.first[1], e.first[2]) - Vec3(e.second[0], e.second[1], e.second[2]));
      ++newCount;
      shortest = std::min(shortest, l);
      shortCount += l < tau;
    }
  EXPECT_EQ(shortCount, rep.newEdgesShorterThanTau);
  if (newCount > 0) {
    EXPECT_NEAR(shortest, rep.shortestNewEdge, 1e-12 * (1 + shortest));
  }
  if (stats) {
    ++stats->cuts;
    stats->shortEdges += shortCount;
    stats->newEdges += newCount;
    stats->worstDeviationOverTau = std::max(stats->worstDeviationOverTau, worst / tau);
    if (newCount) stats->shortestOverTau = std::min(stats->shortestOverTau, shortest / tau);
  }
}

void print(const std::string& what, const PromiseStats& s) {
  std::printf("  %-28s %zu cuts, worst deviation %.3f tau, shortest new edge %.3f tau, %zu of %zu new edges < tau\n",
              what.c_str(), s.cuts, s.worstDeviationOverTau, s.shortestOverTau, s.shortEdges, s.newEdges);
}

}  // namespace

TEST(ContourCut, ClosedContoursOnRealClosedMeshesKeepEveryPromise) {
  for (const NamedMesh& m : closedMeshes()) {
    SCOPED_TRACE(m.name);
    const AabbTree tree(m.mesh);
    const cut::CutTarget target(m.mesh);
    const Aabb box = m.mesh.bounds();
    std::mt19937 rng(7);
    std::uniform_int_distribution<size_t> pick(0, m.mesh.nVertices() - 1);
    PromiseStats stats;
    size_t refused = 0;
    for (int i = 0, tries = 0; i < 4 && tries < 40; ++tries) {
      SCOPED_TRACE(i);
      const Vec3 centre = m.mesh.positions[pick(rng)];
      // why: a radius well inside the mesh's size, traced every tau/2 like a blade path
      const double r =
          (m.name == "skull (CT)" || m.name == "phantom") ? 6.0 + 4.0 * i : (0.02 + 0.01 * i) * glm::length(box.size());
      const std::vector<Vec3> path = circleOnSurface(m.mesh, tree, centre, r, 0.5 * m.tau);
      if (!continuous(path, 2 * m.tau)) continue;
      ++i;
      ContourCutParams params;
      params.tau = m.tau;
      params.maxOffSurface = r;
      params.closeDistance = 2 * m.tau;
      try {
        const ContourCutResult result = cut::cutByContour(target, tree, path, params);
        EXPECT_TRUE(result.report.closed);
        expectPromises(m.mesh, result, m.tau, true, &stats);
      } catch (const cut::CutError& e) {
        // why: a projected circle can fold on itself where the surface is strongly curved (a thin limb);
        // then the cut must say so, and only that way.
        ++refused;
        const std::string what = e.what();
        std::printf("    refused: %s\n", what.c_str());
        EXPECT_TRUE(what.find("crosses itself") != std::string::npos ||
                    what.find("touches itself") != std::string::npos)
            << what;
      }
    }
    print(m.name + " (" + std::to_string(refused) + " refused)", stats);
    if (m.name == "skull (CT)" || m.name == "phantom" || m.name == "sphere966") {
      EXPECT_EQ(refused, 0u);
    }
    EXPECT_GE(stats.cuts, 2u);
    // New edges shorter than tau: none. Re-routed where a route within tau allows it, crossings of an edge
    // the contour runs along left out, refinement vertices beside the contour moved out of its way, and
    // nodes the insertion would join though not consecutive (round a vertex the contour passes) dropped
    // or slid apart.
    EXPECT_EQ(stats.shortEdges, 0u) << stats.shortEdges << " of " << stats.newEdges;
  }
}

TEST(ContourCut, SparseContourPointsAreJoinedAcrossManyTriangles) {
  // why: points 4 mm apart on a skull meshed at about 2 mm: every segment crosses several triangles,
  // which the walk must follow edge by edge (3.3.3).
  const NamedMesh& m = closedMeshes()[0];
  const AabbTree tree(m.mesh);
  const Vec3 top(m.mesh.bounds().center().x, m.mesh.bounds().center().y, m.mesh.bounds().hi.z + 10);
  const std::vector<Vec3> path = circleOnSurface(m.mesh, tree, top, 25.0, 4.0);
  ContourCutParams params;
  params.tau = 0.25;
  params.closeDistance = 5.0;
  params.maxOffSurface = 10.0;
  const ContourCutResult r = cut::cutByContour(m.mesh, path, params);
  expectPromises(m.mesh, r, params.tau, true);
  EXPECT_GT(r.report.intersectionPoints + r.report.snappedToVertex, 4 * path.size());
  EXPECT_EQ(r.report.newEdgesShorterThanTau, 0u) << "shortest " << r.report.shortestNewEdge;
}

TEST(ContourCut, OpenContoursFromBorderToBorderOnRealOpenMeshes) {
  // Height fields and masks of libcgal-demo: a straight line across the mesh, dropped vertically onto
  // it, from border to border, separates it.
  PromiseStats stats;
  size_t separated = 0;
  for (const char* name : {"three_peaks", "horizons", "mesh_with_border", "nefertiti", "lion-head"}) {
    SCOPED_TRACE(name);
    const TriMesh mesh = readMesh(test::cgalDataDir() + "/meshes/" + name + ".off");
    const AabbTree tree(mesh);
    const Aabb box = mesh.bounds();
    const Vec3 size = box.size();
    const int up = size.x <= size.y && size.x <= size.z ? 0 : (size.y <= size.z ? 1 : 2);
    const int along = (up + 1) % 3;
    const double tau = 2e-3 * glm::length(size);
    Vec3 down(0.0);
    down[up] = -1;
    std::vector<Vec3> path;
    auto rayAt = [&](double s) {
      Vec3 o = box.center();
      o[along] = box.lo[along] + s * size[along];
      o[up] = box.hi[up] + 1;
      const auto hit = tree.rayCast(o, down);
      return hit ? std::optional<Vec3>(o + hit->t * down) : std::nullopt;
    };
    // Where the line leaves the mesh, to 1e-4 tau by bisection: the blade runs off the border there.
    auto border = [&](double inside, double outside) {
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (inside + outside);
        (rayAt(mid) ? inside : outside) = mid;
      }
      return *rayAt(inside);
    };
    const double step = 0.5 * tau / size[along];
    double previous = -1;
    for (double s = 0; s <= 1.0; s += step) {
      const auto p = rayAt(s);
      if (!p) {
        if (!path.empty()) {
          path.push_back(border(previous, s));
          break;
        }
        previous = s;
        continue;
      }
      if (path.empty() && previous >= 0) path.push_back(border(s, previous));
      path.push_back(*p);
      previous = s;
    }
    ContourCutParams params;
    params.tau = tau;
    params.maxOffSurface = 0.05 * glm::length(size);
    params.closeDistance = 0;
    try {
      const ContourCutResult r = cut::cutByContour(mesh, path, params);
      std::printf("  %s: %zu traced points, separated %d, fragment %zu triangles, %zu new edges < tau\n", name,
                  path.size(), int(r.report.separated), r.report.fragmentTriangles, r.report.newEdgesShorterThanTau);
      expectPromises(mesh, r, tau, r.report.separated, &stats);
      separated += r.report.separated;
    } catch (const cut::CutError& e) {
      // why: horizons has vertical cliffs where two dropped points lie one above the other, a segment the
      // walk over the surface cannot follow; it must be refused with a reason, never a wrong cut.
      std::printf("  %s: refused: %s\n", name, e.what());
      EXPECT_NE(std::string(e.what()).find("contour"), std::string::npos);
    }
  }
  print("open meshes", stats);
  EXPECT_GE(separated, 3u);  // three_peaks, mesh_with_border, nefertiti
  // None: short stretches are re-routed, a refinement vertex may move past delta where its triangle
  // holds no traced point, and incision ends may go.
  EXPECT_EQ(stats.shortEdges, 0u) << stats.shortEdges << " of " << stats.newEdges;
}

TEST(ContourCut, ContoursOnAnOpenHalfTubeSeparateFromBorderToBorderOnly) {
  // cylinder.off is half a tube (radius 1, length 3 along x, z >= 0): its border is the two half rims
  // and the two straight edges at z = 0.
  const TriMesh mesh = readMesh(test::cgalDataDir() + "/meshes/cylinder.off");
  const AabbTree tree(mesh);
  const double tau = 0.02;
  ContourCutParams params;
  params.tau = tau;
  params.closeDistance = 0;
  params.maxOffSurface = 1e300;
  auto onTube = [&](double x, double angle) {  // angle 0 and pi: the straight edges; pi/2: the top
    return tree.closestPoint(Vec3(x, 3 * std::cos(angle), 3 * std::sin(angle)))->point;
  };
  // Across: half a ring at x = 1.37 from one straight edge to the other separates the two ends.
  std::vector<Vec3> across, along, partway;
  for (int i = 0; i <= 400; ++i) across.push_back(onTube(1.37, M_PI * i / 400));
  const ContourCutResult r = cut::cutByContour(mesh, across, params);
  expectPromises(mesh, r, tau, true);
  EXPECT_EQ(r.report.newEdgesShorterThanTau, 0u);
  // Along the top from rim to rim: separates the two quarter tubes.
  for (int i = 0; i <= 400; ++i) along.push_back(onTube(3.0 * i / 400, 1.3));
  const ContourCutResult alongCut = cut::cutByContour(mesh, along, params);
  expectPromises(mesh, alongCut, tau, true);
  EXPECT_EQ(alongCut.report.newEdgesShorterThanTau, 0u);
  // From a rim to half way: an incision the user can continue, not a cut.
  for (int i = 0; i <= 200; ++i) partway.push_back(onTube(1.5 * i / 200, 1.3));
  const ContourCutResult incision = cut::cutByContour(mesh, partway, params);
  EXPECT_FALSE(incision.report.separated);
  expectPromises(mesh, incision, tau, false);
  EXPECT_EQ(incision.report.newEdgesShorterThanTau, 0u);
}

TEST(ContourCut, AnOpenContourOnAClosedMeshIsKeptAsAnIncision) {
  const NamedMesh& m = closedMeshes()[1];  // phantom
  const AabbTree tree(m.mesh);
  std::vector<Vec3> path = circleOnSurface(m.mesh, tree, m.mesh.bounds().center() + Vec3(0, 0, 200), 12.0, 0.1);
  path.resize(path.size() / 2);  // half a circle: ends 24 mm apart
  const ContourCutResult r = cut::cutByContour(m.mesh, path, {0.25});
  EXPECT_FALSE(r.report.closed);
  expectPromises(m.mesh, r, 0.25, false);
  EXPECT_GT(r.vertexContour.size(), 10u);
  // None: the incision's ends, a crossing within tau of the vertex after it and a sample within tau of
  // the vertex before it, are left out
  EXPECT_EQ(r.report.newEdgesShorterThanTau, 0u);
}

TEST(ContourCut, AContourInsideOneTriangleCutsAPolygonOutOfIt) {
  // why: a tetrahedron with 10 mm faces and tau = 3.2 mm: delta = 51 mm^2 exceeds each face's area
  // (43 mm^2), so nothing is refined and the whole contour lies in one triangle; it must still give a
  // closed vertex contour of three points at least, all inside that face.
  const double s = 10.0;
  TriMesh tet;
  tet.positions = {{0, 0, 0},
                   {s, 0, 0},
                   {s / 2, s * std::sqrt(3.0) / 2, 0},
                   {s / 2, s * std::sqrt(3.0) / 6, s * std::sqrt(2.0 / 3)}};
  tet.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}};
  ASSERT_GT(signedVolume(tet), 0);
  const Vec3 centre(s / 2, s * std::sqrt(3.0) / 6, 0);  // centroid of the bottom face
  std::vector<Vec3> path;
  for (int i = 0; i < 40; ++i)
    path.push_back(centre + 1.6 * Vec3(std::cos(2 * M_PI * i / 40), std::sin(2 * M_PI * i / 40), 0.0));
  ContourCutParams params;
  params.tau = 0.6;  // delta = 1.8: refined until the small circle crosses triangles
  params.closeDistance = 0.5;
  const ContourCutResult refined = cut::cutByContour(tet, path, params);
  expectPromises(tet, refined, params.tau, true);
  EXPECT_GT(refined.report.refinementSplits, 0u);
  EXPECT_EQ(refined.report.newEdgesShorterThanTau, 0u);
  params.tau = 3.2;
  const ContourCutResult r = cut::cutByContour(tet, path, params);
  EXPECT_EQ(r.report.refinementSplits, 0u);
  EXPECT_EQ(r.report.intersectionPoints, 0u);
  EXPECT_GE(r.vertexContour.size(), 3u);
  PromiseStats stats;
  expectPromises(tet, r, params.tau, true, &stats);
  print("tetrahedron face", stats);
  // why none: the contour, 10 mm round with tau = 3.2 mm, is three samples inside the face, two of their
  // chords 0.71 tau; a sample inside a triangle moves off the traced contour (within tau of it, tau from
  // the face's corners) until every chord is tau long
  EXPECT_EQ(r.report.newEdgesShorterThanTau, 0u);
  for (uint32_t p : r.fragmentParent) EXPECT_EQ(p, 0u);  // all of it from the bottom face
}

TEST(ContourCut, RefinementStopsAtDeltaAroundTheContour) {
  // Every triangle of the remainder that holds a traced point has area at most delta, or came from
  // the contour's own insertion (which only makes triangles smaller).
  const NamedMesh& m = closedMeshes()[1];
  const AabbTree tree(m.mesh);
  const std::vector<Vec3> path = circleOnSurface(m.mesh, tree, m.mesh.bounds().center() + Vec3(200, 0, 0), 8.0, 0.1);
  const ContourCutResult r = cut::cutByContour(m.mesh, path, {0.25});
  expectPromises(m.mesh, r, 0.25, true);
  EXPECT_GT(r.report.refinementSplits, 0u);
  EXPECT_EQ(r.report.newEdgesShorterThanTau, 0u);
  const AabbTree cutTree(r.remainder);
  const AabbTree fragmentTree(r.fragment);
  for (const Vec3& p : r.tracedContour) {
    const auto a = cutTree.closestPoint(p), b = fragmentTree.closestPoint(p);
    const auto& best = a->distance <= b->distance ? a : b;
    const TriMesh& mesh = a->distance <= b->distance ? r.remainder : r.fragment;
    EXPECT_LE(triangleArea(mesh, best->triangle), 5 * 0.25 * 0.25 * (1 + 1e-9));
  }
}

TEST(ContourCut, ACrossingContourIsRefusedWithAReason) {
  const NamedMesh& m = closedMeshes()[1];
  const AabbTree tree(m.mesh);
  const Vec3 c = tree.closestPoint(m.mesh.bounds().center() + Vec3(0, 0, 200))->point;
  std::vector<Vec3> eight;  // a figure of eight: crosses itself at c
  for (int i = 0; i <= 400; ++i) {
    const double a = 2 * M_PI * i / 400;
    eight.push_back(tree.closestPoint(c + Vec3(10 * std::sin(a), 5 * std::sin(2 * a), 0))->point);
  }
  try {
    cut::cutByContour(m.mesh, eight, {0.25});
    ADD_FAILURE() << "a self-crossing contour was accepted";
  } catch (const cut::CutError& e) {
    const std::string what = e.what();
    EXPECT_TRUE(what.find("crosses itself") != std::string::npos || what.find("touches itself") != std::string::npos)
        << what;
  }
}

TEST(ContourCut, APointOffTheSurfaceIsRefusedAndTheSessionGoesOn) {
  const NamedMesh& m = closedMeshes()[1];
  const AabbTree tree(m.mesh);
  const cut::CutTarget target(m.mesh);
  const std::vector<Vec3> path = circleOnSurface(m.mesh, tree, m.mesh.bounds().center() + Vec3(0, 200, 0), 8.0, 0.1);
  cut::ContourCutSession session(target, tree, {0.25});
  for (size_t i = 0; i < path.size(); ++i) {
    session.addPoint(path[i]);
    if (i == path.size() / 2) {
      try {
        session.addPoint(path[i] + Vec3(0, 30, 0));
        ADD_FAILURE() << "a point 30 mm off the surface was accepted";
      } catch (const cut::CutError& e) {
        EXPECT_NE(std::string(e.what()).find("leaves the surface"), std::string::npos) << e.what();
      }
    }
  }
  EXPECT_EQ(session.nPoints(), path.size());
  const ContourCutResult r = session.finish();
  expectPromises(m.mesh, r, 0.25, true);
  EXPECT_EQ(r.report.newEdgesShorterThanTau, 0u);
  // The one-shot gives the same cut.
  const ContourCutResult one = cut::cutByContour(target, tree, path, {0.25});
  EXPECT_EQ(one.fragment, r.fragment);
  EXPECT_THROW(cut::cutByContour(m.mesh, {path[0]}, {0.25}), cut::CutError);
}

TEST(ContourCut, SolidCutsThroughTheBoneWallGiveTwoClosedParts) {
  struct Case {
    const NamedMesh* mesh;
    Vec3 from;
    double radius;
  };
  const NamedMesh& skull = closedMeshes()[0];
  const NamedMesh& phantom = closedMeshes()[1];
  const Vec3 sc = skull.mesh.bounds().center(), pc = phantom.mesh.bounds().center();
  // why: the top of each cranial vault (the phantom's is 4-8 mm thick), and two points off it
  const std::vector<Case> cases = {{&phantom, pc + Vec3(0, 0, 200), 9.5},
                                   {&phantom, pc + Vec3(100, 0, 100), 6.0},
                                   {&phantom, pc + Vec3(0, -150, 80), 12.0},
                                   {&skull, sc + Vec3(0, 0, 200), 9.5},
                                   {&skull, sc + Vec3(40, 10, 200), 7.0}};
  PromiseStats stats;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.mesh->name + " at " + std::to_string(c.from.x) + "," + std::to_string(c.from.y));
    const AabbTree tree(c.mesh->mesh);
    Vec3 n;
    const std::vector<Vec3> path = circleOnSurface(c.mesh->mesh, tree, c.from, c.radius, 0.1, &n);
    ContourCutParams params;
    params.tau = 0.25;
    params.solid = true;
    params.direction = -n;
    params.maxOffSurface = 5;
    const ContourCutResult r = cut::cutByContour(c.mesh->mesh, path, params);
    expectPromises(c.mesh->mesh, r, params.tau, true, &stats);
    // why: the plug is a disc of the wall: its volume is its area times a thickness of 1 to 12 mm
    const double disc = M_PI * c.radius * c.radius;
    EXPECT_GT(r.report.fragmentVolume, 1.0 * disc);
    // (the CT skull, 3.9 mm voxels upsampled, blurs the diploe: its vault reads 12 to 20 mm thick)
    EXPECT_LT(r.report.fragmentVolume, (c.mesh == &skull ? 20.0 : 12.0) * disc);
    EXPECT_GT(r.report.stripTriangles, r.vertexContour.size());
    std::printf("  %s r=%.1f: plug %.0f mm^3 (%.2f mm thick), strip %zu, fragment %zu, shortest new edge %.3f\n",
                c.mesh->name.c_str(), c.radius, r.report.fragmentVolume, r.report.fragmentVolume / disc,
                r.report.stripTriangles, r.report.fragmentTriangles, r.report.shortestNewEdge);
  }
  print("solid cuts", stats);
  // why none: the thin corners the re-routing leaves are round refinement vertices, which move out of
  // the contour's way
  EXPECT_EQ(stats.shortEdges, 0u) << stats.shortEdges << " of " << stats.newEdges;
}

TEST(ContourCut, SolidCutsAreRefusedWhenTheyCannotCloseThePart) {
  const NamedMesh& m = closedMeshes()[1];
  const AabbTree tree(m.mesh);
  Vec3 n;
  std::vector<Vec3> path = circleOnSurface(m.mesh, tree, m.mesh.bounds().center() + Vec3(0, 0, 200), 9.0, 0.1, &n);
  ContourCutParams params;
  params.solid = true;
  params.direction = -n;
  std::vector<Vec3> half(path.begin(), path.begin() + path.size() / 2);
  EXPECT_THROW(cut::cutByContour(m.mesh, half, params), cut::CutError);  // open
  params.direction = n;                                                  // out of the bone
  EXPECT_THROW(cut::cutByContour(m.mesh, path, params), cut::CutError);
  TriMesh open = m.mesh;
  open.triangles.pop_back();
  params.direction = -n;
  EXPECT_THROW(cut::cutByContour(open, path, params), cut::CutError);
}

TEST(ContourGap, TheMinimumAreaStripBetweenTwoSquaresIsTheirFrustum) {
  // why: a unit square above a 3x3 square: the least-area strip joins corner to corner, 8 triangles,
  // the area of the frustum's four trapezoids.
  std::vector<Vec3> pos = {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}, {-1, -1, 0}, {2, -1, 0}, {2, 2, 0}, {-1, 2, 0}};
  const std::vector<uint32_t> p = {0, 1, 2, 3}, q = {4, 5, 6, 7};
  const std::vector<Tri> strip = cut::minimumAreaStrip(pos, p, q);
  EXPECT_EQ(strip.size(), 8u);
  double area = 0;
  for (const Tri& t : strip) area += 0.5 * glm::length(glm::cross(pos[t[1]] - pos[t[0]], pos[t[2]] - pos[t[0]]));
  EXPECT_NEAR(area, 4 * 0.5 * (1 + 3) * std::sqrt(1 + 1), 1e-12);
  // Each loop edge once, in the documented direction: p forwards, q backwards.
  std::set<std::pair<uint32_t, uint32_t>> directed;
  for (const Tri& t : strip)
    for (int i = 0; i < 3; ++i) directed.insert({t[i], t[(i + 1) % 3]});
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(directed.count({p[i], p[(i + 1) % 4]}));
    EXPECT_TRUE(directed.count({q[(i + 1) % 4], q[i]}));
  }
}

TEST(ContourCut, CrossingsNearAThinCornerAreReroutedSoThatNoNewEdgeIsShorterThanTau) {
  // why: a flat fan round B = (0, 0, 0) whose wedge along +x is 10 degrees wide, and a straight cut
  // along x = 1.3 tau: it crosses the wedge's two edges 0.23 tau apart, and B lies 1.3 tau from it, so
  // neither the crossings (a 0.23 tau edge) nor B (beyond tau) will do. Sliding the crossings along
  // their edges (one near B, one farther, across the wedge) gives edges of tau at least within tau.
  const double tau = 1.0, R = 12.0, half = 5.0 * M_PI / 180;
  TriMesh fan;
  fan.positions.push_back({0, 0, 0});
  const std::vector<double> angles = {-half, half, 0.5 * M_PI, M_PI, 1.5 * M_PI};
  for (double a : angles) fan.positions.push_back({R * std::cos(a), R * std::sin(a), 0});
  for (uint32_t i = 0; i < angles.size(); ++i)
    fan.triangles.push_back({0, 1 + i, 1 + (i + 1) % uint32_t(angles.size())});
  ASSERT_GT(surfaceArea(fan), 0);
  std::vector<Vec3> path;  // traced every tau/2, never inside the wedge (its width there is 0.23 tau)
  for (double y = -5.25; y <= 5.25; y += 0.5) path.push_back({1.3 * tau, y, 0});
  ContourCutParams params;
  params.tau = tau;
  params.closeDistance = 0;
  const ContourCutResult r = cut::cutByContour(fan, path, params);
  expectPromises(fan, r, tau, false);
  EXPECT_EQ(r.report.newEdgesShorterThanTau, 0u) << "shortest " << r.report.shortestNewEdge;
  EXPECT_GE(r.report.shortestNewEdge, tau);
}
