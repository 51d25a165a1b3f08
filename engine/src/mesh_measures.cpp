#include "engine/mesh_measures.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <nlohmann/json.hpp>

#include "engine/mesh_topology.h"

namespace engine {

namespace {

// Neumaier's compensated sum: the parts of a cut must add up to the input's volume to 1e-9.
struct CompensatedSum {
  double sum = 0, carry = 0;
  void add(double x) {
    const double t = sum + x;
    carry += std::abs(sum) >= std::abs(x) ? (sum - t) + x : (x - t) + sum;
    sum = t;
  }
  double value() const { return sum + carry; }
};

// Angle at a between ab and ac, robust for tiny angles (atan2 of |cross| and dot).
double angleAt(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 u = b - a, v = c - a;
  return std::atan2(glm::length(glm::cross(u, v)), glm::dot(u, v));
}

}  // namespace

double signedVolume(const TriMesh& mesh) { return signedVolume(mesh, 0, mesh.nTriangles()); }

double signedVolume(const TriMesh& mesh, size_t first, size_t end) {
  // Tetrahedra from the origin: a fixed reference point, the same for every part of a cut, so the
  // parts' volumes add up (a per-part reference such as its centroid would break that).
  CompensatedSum s;
  for (size_t k = first; k < end; ++k) {
    const Tri& t = mesh.triangles[k];
    const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
    s.add(glm::dot(a, glm::cross(b, c)));
  }
  return s.value() / 6.0;
}

double triangleArea(const TriMesh& mesh, uint32_t t) {
  const Tri& tri = mesh.triangles[t];
  const Vec3 &a = mesh.positions[tri[0]], &b = mesh.positions[tri[1]], &c = mesh.positions[tri[2]];
  return 0.5 * glm::length(glm::cross(b - a, c - a));
}

double surfaceArea(const TriMesh& mesh) {
  CompensatedSum s;
  for (uint32_t t = 0; t < mesh.triangles.size(); ++t) s.add(triangleArea(mesh, t));
  return s.value();
}

static EdgeStats edgeStatsWith(const TriMesh& mesh, const MeshAdjacency& adjacency) {
  std::vector<double> lengths;
  lengths.reserve(adjacency.nEdges());
  for (uint32_t h = 0; h < adjacency.nHalfEdges(); ++h) {
    const uint32_t o = adjacency.opposite(h);
    const uint32_t a = mesh.triangles[h / 3][h % 3], b = mesh.triangles[h / 3][(h % 3 + 1) % 3];
    // Count each undirected edge once: borders always, manifold pairs from the lower half-edge,
    // non-manifold fans once per direction a < b (close enough for statistics).
    if (o == kBorder || (o < kNonManifold && h < o) || (o == kNonManifold && a < b))
      lengths.push_back(glm::length(mesh.positions[a] - mesh.positions[b]));
  }
  EdgeStats s;
  if (lengths.empty()) return s;
  auto mid = lengths.begin() + lengths.size() / 2;
  std::nth_element(lengths.begin(), mid, lengths.end());
  s.median = *mid;
  auto [lo, hi] = std::minmax_element(lengths.begin(), lengths.end());
  s.min = *lo;
  s.max = *hi;
  return s;
}

EdgeStats edgeStats(const TriMesh& mesh) { return edgeStatsWith(mesh, MeshAdjacency(mesh)); }

double triangleMinAngle(const Vec3& a, const Vec3& b, const Vec3& c) {
  // The smallest angle is the one opposite the shortest edge (law of sines): one atan2, not three.
  const double ab = glm::dot(b - a, b - a), bc = glm::dot(c - b, c - b), ca = glm::dot(a - c, a - c);
  if (bc <= ab && bc <= ca) return angleAt(a, b, c);
  return ca <= ab ? angleAt(b, c, a) : angleAt(c, a, b);
}

double triangleMinAngleTan(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double ab = glm::dot(b - a, b - a), bc = glm::dot(c - b, c - b), ca = glm::dot(a - c, a - c);
  const Vec3& at = bc <= ab && bc <= ca ? a : (ca <= ab ? b : c);  // opposite the shortest edge
  const Vec3& next = &at == &a ? b : (&at == &b ? c : a);
  const Vec3& last = &at == &a ? c : (&at == &b ? a : b);
  const Vec3 u = next - at, v = last - at;
  const double sine = glm::length(glm::cross(u, v)), cosine = glm::dot(u, v);
  if (cosine > 0) return sine / cosine;
  return sine > 0 ? std::numeric_limits<double>::infinity() : 0.0;  // 90 degrees or more only by rounding
}

double minAngleDeg(const TriMesh& mesh) {
  double best = 180.0;
  for (const Tri& t : mesh.triangles) {
    const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
    best = std::min(best, triangleMinAngle(a, b, c));
  }
  return mesh.triangles.empty() ? 0.0 : best * 180.0 / M_PI;
}

size_t nDegenerateTriangles(const TriMesh& mesh, double minArea) {
  size_t n = 0;
  for (uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    const Tri& tri = mesh.triangles[t];
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) {
      ++n;
      continue;
    }
    const Vec3 &a = mesh.positions[tri[0]], &b = mesh.positions[tri[1]], &c = mesh.positions[tri[2]];
    const double longest2 = std::max({glm::dot(b - a, b - a), glm::dot(c - b, c - b), glm::dot(a - c, a - c)});
    const double area = triangleArea(mesh, t);
    // Numerically collinear: the height over the longest edge is below 1e-10 of that edge.
    if (area <= minArea || area <= 0.5e-10 * longest2) ++n;
  }
  return n;
}

MeshInfo meshInfo(const TriMesh& mesh) {
  MeshInfo info;
  const MeshAdjacency adjacency(mesh);
  info.vertices = mesh.nVertices();
  info.triangles = mesh.nTriangles();
  info.components = connectedComponents(mesh, adjacency).count;
  info.boundaryEdges = adjacency.nBoundaryEdges();
  info.nonManifoldEdges = adjacency.nNonManifoldEdges();
  info.nonManifoldVertices = adjacency.nNonManifoldVertices();
  info.degenerateTriangles = nDegenerateTriangles(mesh);
  info.closed = adjacency.isClosed() && !mesh.empty();
  info.oriented = adjacency.isConsistentlyOriented() && adjacency.nNonManifoldEdges() == 0;
  info.volume = signedVolume(mesh);
  info.area = surfaceArea(mesh);
  info.edges = edgeStatsWith(mesh, adjacency);
  info.minAngleDeg = minAngleDeg(mesh);
  info.bbox = mesh.bounds();
  return info;
}

std::string toJson(const MeshInfo& info) {
  nlohmann::ordered_json j;
  j["vertices"] = info.vertices;
  j["triangles"] = info.triangles;
  j["components"] = info.components;
  j["boundary_edges"] = info.boundaryEdges;
  j["non_manifold_edges"] = info.nonManifoldEdges;
  j["non_manifold_vertices"] = info.nonManifoldVertices;
  j["degenerate_triangles"] = info.degenerateTriangles;
  j["closed"] = info.closed;
  j["oriented"] = info.oriented;
  j["volume"] = info.volume;
  j["area"] = info.area;
  j["min_edge"] = info.edges.min;
  j["median_edge"] = info.edges.median;
  j["max_edge"] = info.edges.max;
  j["min_angle_deg"] = info.minAngleDeg;
  j["bbox"] = {{"min", {info.bbox.lo.x, info.bbox.lo.y, info.bbox.lo.z}},
               {"max", {info.bbox.hi.x, info.bbox.hi.y, info.bbox.hi.z}},
               {"size", {info.bbox.size().x, info.bbox.size().y, info.bbox.size().z}}};
  return j.dump(2);
}

}  // namespace engine
