#pragma once
// The damaged corpus: real libcgal-demo meshes broken on purpose, in code (no stored files),
// one flaw each, the way segmentation exports break. Header-only: tests/CMakeLists.txt compiles only
// test_support.cpp and test_shapes.cpp from support/.

#include <algorithm>
#include <cstdint>
#include <deque>
#include <glm/geometric.hpp>
#include <string>
#include <vector>

#include "engine/mesh.h"
#include "engine/mesh_io.h"
#include "engine/mesh_topology.h"
#include "test_support.h"

namespace test {

inline engine::TriMesh loadCgalMesh(const std::string& name) {
  return engine::readMesh(cgalDataDir() + "/meshes/" + name + ".off");
}

inline engine::TriMesh reversed(engine::TriMesh m) {
  for (engine::Tri& t : m.triangles) std::swap(t[1], t[2]);
  return m;
}

// a followed by b (b's indices shifted).
inline engine::TriMesh appended(engine::TriMesh a, const engine::TriMesh& b) {
  const uint32_t base = uint32_t(a.nVertices());
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  for (engine::Tri t : b.triangles) a.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  return a;
}

inline engine::TriMesh translated(engine::TriMesh m, const engine::Vec3& d) {
  for (engine::Vec3& p : m.positions) p += d;
  return m;
}

// Removes a patch of about n triangles grown breadth-first from triangle seed: one hole.
inline engine::TriMesh punchHole(engine::TriMesh m, uint32_t seed, size_t n) {
  const engine::MeshAdjacency adj(m);
  std::vector<uint8_t> removed(m.nTriangles(), 0);
  std::deque<uint32_t> queue{seed};
  removed[seed] = 1;
  size_t count = 1;
  while (!queue.empty() && count < n) {
    const uint32_t t = queue.front();
    queue.pop_front();
    for (uint32_t i = 0; i < 3 && count < n; ++i) {
      const uint32_t o = adj.opposite(3 * t + i);
      if (o >= engine::kNonManifold || removed[o / 3]) continue;
      removed[o / 3] = 1, ++count;
      queue.push_back(o / 3);
    }
  }
  std::vector<engine::Tri> kept;
  for (size_t t = 0; t < m.nTriangles(); ++t)
    if (!removed[t]) kept.push_back(m.triangles[t]);
  m.triangles = kept;
  return m;
}

// Appends a copy of every stride-th triangle (same corners, same order).
inline engine::TriMesh duplicateTriangles(engine::TriMesh m, size_t stride) {
  const size_t n = m.nTriangles();
  for (size_t t = 0; t < n; t += stride) m.triangles.push_back(m.triangles[t]);
  return m;
}

// Two components: the mesh and, beside it (1.5 widths along x), a reversed copy facing inward.
inline engine::TriMesh withFlippedComponent(const engine::TriMesh& m) {
  const engine::Aabb b = m.bounds();
  return appended(m, reversed(translated(m, {1.5 * b.size().x, 0, 0})));
}

// The mesh and its mirror image through the plane x = max x, sharing the extreme vertex: two solids
// touching at one point (a non-manifold vertex). With shareEdge, a neighbour of that vertex is first
// moved onto the plane too, so the solids share an edge (an edge of four triangles).
inline engine::TriMesh mirroredTwin(engine::TriMesh m, bool shareEdge) {
  uint32_t a = 0;
  for (uint32_t v = 0; v < m.nVertices(); ++v)
    if (m.positions[v].x > m.positions[a].x) a = v;
  const double xMax = m.positions[a].x;
  std::vector<uint32_t> onPlane{a};
  if (shareEdge) {
    for (const engine::Tri& t : m.triangles)
      for (int i = 0; i < 3; ++i)
        if (t[i] == a && onPlane.size() == 1) onPlane.push_back(t[(i + 1) % 3]);
    m.positions[onPlane[1]].x = xMax;
  }
  engine::TriMesh mirror = m;
  for (engine::Vec3& p : mirror.positions) p.x = 2.0 * xMax - p.x;  // exact for the vertices on the plane
  mirror = reversed(mirror);
  engine::TriMesh both = appended(m, mirror);
  const uint32_t base = uint32_t(m.nVertices());
  for (engine::Tri& t : both.triangles)
    for (uint32_t& v : t)
      for (uint32_t s : onPlane)
        if (v == base + s) v = s;  // share the index, so the vertices are welded, not merely coincident
  return both;
}

// Pulls vertex v (the first corner of triangle 0) across the body to just outside a far triangle: the
// spike's triangles pierce the surface.
inline engine::TriMesh spikeThroughSurface(engine::TriMesh m) {
  const uint32_t v = m.triangles[0][0];
  uint32_t far = 0;
  double best = 0;
  for (uint32_t t = 0; t < m.nTriangles(); ++t) {
    const engine::Tri& tri = m.triangles[t];
    const double d = glm::length(m.positions[tri[0]] - m.positions[v]);
    if (d > best) best = d, far = t;
  }
  const engine::Tri& f = m.triangles[far];
  const engine::Vec3 a = m.positions[f[0]], b = m.positions[f[1]], c = m.positions[f[2]];
  const engine::Vec3 n = glm::normalize(glm::cross(b - a, c - a));
  m.positions[v] = (a + b + c) / 3.0 + 0.5 * glm::length(b - a) * n;
  return m;
}

// A local fold: vertex v (first corner of triangle t) jumps past its neighbour (the second corner) to
// 2.5 times the edge, so its fan folds over the surface next to it.
inline engine::TriMesh foldVertex(engine::TriMesh m, uint32_t t) {
  const uint32_t v = m.triangles[t][0], n = m.triangles[t][1];
  m.positions[v] += 2.5 * (m.positions[n] - m.positions[v]);
  return m;
}

// A copy moved by a third of the width along x: two solids overlapping (pairs of crossing triangles).
inline engine::TriMesh overlappingCopy(const engine::TriMesh& m) {
  return appended(m, translated(m, {m.bounds().size().x / 3.0, 0, 0}));
}

// Splits `count` edges at their midpoint and fills the slit with a needle triangle of zero area: the mesh
// stays closed and oriented, each needle is degenerate (three collinear corners).
inline engine::TriMesh withNeedles(engine::TriMesh m, size_t count) {
  const size_t n = m.nTriangles();
  std::vector<uint8_t> touched(m.nVertices(), 0);
  size_t made = 0;
  for (size_t t = 0; t < n && made < count; t += n / count) {
    const engine::Tri tri = m.triangles[t];
    const uint32_t a = tri[0], b = tri[1], c = tri[2];
    if (touched[a] || touched[b]) continue;
    touched[a] = touched[b] = 1;
    // The rounded midpoint is collinear with a and b to within 1e-16 relative: degenerate numerically.
    const uint32_t mid = uint32_t(m.positions.size());
    m.positions.push_back(0.5 * (m.positions[a] + m.positions[b]));
    m.triangles[t] = {a, mid, c};
    m.triangles.push_back({mid, b, c});
    m.triangles.push_back({a, b, mid});  // a->b meets the neighbour's b->a; b->mid and mid->a the halves
    ++made;
  }
  return m;
}

// Every triangle with its own three vertices, as an STL file holds them.
inline engine::TriMesh unweldedSoup(const engine::TriMesh& m) {
  engine::TriMesh s;
  for (const engine::Tri& t : m.triangles) {
    const uint32_t base = uint32_t(s.positions.size());
    for (uint32_t v : t) s.positions.push_back(m.positions[v]);
    s.triangles.push_back({base, base + 1, base + 2});
  }
  return s;
}

// Reverses every stride-th triangle: a patchwork of orientations within one component.
inline engine::TriMesh flipSomeTriangles(engine::TriMesh m, size_t stride) {
  for (size_t t = 0; t < m.nTriangles(); t += stride) std::swap(m.triangles[t][1], m.triangles[t][2]);
  return m;
}

// The mesh and a copy scaled to 5 % (about 1e-4 of the volume), placed beside it: a speck.
inline engine::TriMesh withTinyIsland(const engine::TriMesh& m) {
  engine::TriMesh speck = m;
  const engine::Aabb b = m.bounds();
  for (engine::Vec3& p : speck.positions) p = b.hi + 0.05 * (p - b.lo) + 0.1 * b.size();
  return appended(m, speck);
}

struct DamagedMesh {
  std::string name;  // "elephant-hole", ...
  engine::TriMesh mesh;
  engine::TriMesh clean;     // what it was made from
  bool needsWrap;            // local repairs cannot give a clean solid (overlaps, open surfaces)
  double alphaFraction = 0;  // wrap alpha as a fraction of the bbox diagonal; 0 = repair's default (1/100)
};

// The corpus, one flaw per entry, from small real meshes (test time stays low).
inline std::vector<DamagedMesh> damagedCorpus() {
  const engine::TriMesh elephant = loadCgalMesh("elephant"), fandisk = loadCgalMesh("fandisk");
  std::vector<DamagedMesh> c;
  c.push_back({"elephant-hole", punchHole(elephant, 100, 12), elephant, false});
  c.push_back({"fandisk-two-holes", punchHole(punchHole(fandisk, 10, 8), 3000, 8), fandisk, false});
  c.push_back({"elephant-duplicates", duplicateTriangles(elephant, 100), elephant, false});
  c.push_back({"elephant-flipped-twin", withFlippedComponent(elephant), elephant, false});
  c.push_back({"elephant-holed-reversed-twin", withFlippedComponent(punchHole(elephant, 100, 12)), elephant, false});
  c.push_back({"elephant-vertex-twins", mirroredTwin(elephant, false), elephant, false});
  c.push_back({"elephant-edge-twins", mirroredTwin(elephant, true), elephant, false});
  c.push_back({"elephant-needles", withNeedles(elephant, 5), elephant, false});
  c.push_back({"elephant-soup", unweldedSoup(elephant), elephant, false});
  c.push_back({"fandisk-flips", flipSomeTriangles(fandisk, 300), fandisk, false});
  c.push_back({"elephant-speck", withTinyIsland(elephant), elephant, false});
  // CGAL can remove the crossing, but only by cutting away a third of the body: repair refuses that and wraps.
  c.push_back({"elephant-spike", spikeThroughSurface(elephant), elephant, true});
  c.push_back({"elephant-fold", foldVertex(elephant, 2000), elephant, false});
  c.push_back({"elephant-overlap", overlappingCopy(elephant), elephant, true});
  // A coarser wrap (1/40): at the default 1/100 the thin open cap takes ~20 s and 170k triangles.
  c.push_back({"mushroom-open", loadCgalMesh("mushroom"), loadCgalMesh("mushroom"), true, 1.0 / 40});
  return c;
}

}  // namespace test
