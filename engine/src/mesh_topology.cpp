#include "engine/mesh_topology.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include <glm/geometric.hpp>

namespace engine {

namespace {

uint32_t fromVertex(const TriMesh& m, uint32_t h) { return m.triangles[h / 3][h % 3]; }
uint32_t toVertex(const TriMesh& m, uint32_t h) { return m.triangles[h / 3][(h % 3 + 1) % 3]; }

// Counting sort of the half-edges by a key vertex: bucket v holds items[offsets[v] .. offsets[v+1]).
void bucketBy(size_t nVertices, size_t nItems, const auto& keyOf, std::vector<uint32_t>& offsets,
              std::vector<uint32_t>& items) {
  offsets.assign(nVertices + 1, 0);
  for (size_t i = 0; i < nItems; ++i) ++offsets[keyOf(i) + 1];
  for (size_t v = 0; v < nVertices; ++v) offsets[v + 1] += offsets[v];
  items.resize(nItems);
  std::vector<uint32_t> fill(offsets.begin(), offsets.end() - 1);
  for (size_t i = 0; i < nItems; ++i) items[fill[keyOf(i)]++] = uint32_t(i);
}

// Groups the triangles at vertex v into fans joined through manifold edges at v. local gets the
// incident triangles (outgoing[offsets[v] .. offsets[v + 1]) in order), group[i] the root index of
// local[i]'s fan. Returns the number of fans.
template <class Opposite>
size_t fansAtVertex(uint32_t v, const std::vector<uint32_t>& offsets, const std::vector<uint32_t>& outgoing,
                    const Opposite& opposite, std::vector<uint32_t>& local, std::vector<uint32_t>& group) {
  local.clear();
  for (uint32_t k = offsets[v]; k < offsets[v + 1]; ++k) local.push_back(triangleOf(outgoing[k]));
  group.resize(local.size());
  std::iota(group.begin(), group.end(), 0u);
  size_t fans = local.size();
  for (uint32_t k = offsets[v]; k < offsets[v + 1]; ++k)
    for (uint32_t h : {outgoing[k], prevHalfEdge(outgoing[k])}) {  // the two edges of this triangle at v
      const uint32_t o = opposite(h);
      if (o >= kNonManifold) continue;
      const auto it = std::find(local.begin(), local.end(), triangleOf(o));
      if (it == local.end()) continue;
      uint32_t a = k - offsets[v], b = uint32_t(it - local.begin());
      while (group[a] != a) a = group[a];
      while (group[b] != b) b = group[b];
      if (a != b) group[std::max(a, b)] = std::min(a, b), --fans;
    }
  for (uint32_t i = 0; i < group.size(); ++i)  // flatten to roots
    while (group[i] != group[group[i]]) group[i] = group[group[i]];
  return fans;
}

struct UnionFind {
  std::vector<uint32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace

MeshAdjacency::MeshAdjacency(const TriMesh& mesh) {
  const size_t nh = mesh.triangles.size() * 3;
  const size_t nv = mesh.positions.size();
  opposite_.assign(nh, kBorder);
  std::vector<uint32_t> offsets, byMin;
  bucketBy(nv, nh, [&](size_t h) { return std::min(fromVertex(mesh, h), toVertex(mesh, h)); }, offsets, byMin);

  for (size_t v = 0; v < nv; ++v) {
    auto first = byMin.begin() + offsets[v], last = byMin.begin() + offsets[v + 1];
    // Group the half-edges leaving the bucket by their larger endpoint.
    std::sort(first, last, [&](uint32_t a, uint32_t b) {
      uint32_t ka = std::max(fromVertex(mesh, a), toVertex(mesh, a)), kb = std::max(fromVertex(mesh, b), toVertex(mesh, b));
      return ka != kb ? ka < kb : a < b;
    });
    for (auto it = first; it != last;) {
      const uint32_t key = std::max(fromVertex(mesh, *it), toVertex(mesh, *it));
      auto end = it;
      while (end != last && std::max(fromVertex(mesh, *end), toVertex(mesh, *end)) == key) ++end;
      const size_t n = size_t(end - it);
      ++nEdges_;
      if (n == 1) {
        ++nBoundary_;
      } else if (n == 2) {
        opposite_[it[0]] = it[1];
        opposite_[it[1]] = it[0];
        if (fromVertex(mesh, it[0]) == fromVertex(mesh, it[1])) ++nInconsistent_;
      } else {
        ++nNonManifold_;
        for (auto k = it; k != end; ++k) opposite_[*k] = kNonManifold;
      }
      it = end;
    }
  }

  // A vertex is manifold when its incident triangles are one group through the manifold edges at it.
  std::vector<uint32_t> vOffsets, outgoing;
  bucketBy(nv, nh, [&](size_t h) { return fromVertex(mesh, h); }, vOffsets, outgoing);
  std::vector<uint32_t> local, group;
  for (uint32_t v = 0; v < nv; ++v)
    if (vOffsets[v + 1] - vOffsets[v] > 1 &&
        fansAtVertex(v, vOffsets, outgoing, [&](uint32_t h) { return opposite_[h]; }, local, group) > 1)
      ++nNonManifoldVertices_;

}

VertexRings vertexRings(const TriMesh& mesh) {
  const size_t nv = mesh.positions.size(), nh = mesh.triangles.size() * 3;
  // Each half-edge a->b puts b in a's ring and a in b's ring; rings are sorted and deduplicated.
  std::vector<uint32_t> outOffsets, outgoing, inOffsets, incoming;
  bucketBy(nv, nh, [&](size_t h) { return fromVertex(mesh, h); }, outOffsets, outgoing);
  bucketBy(nv, nh, [&](size_t h) { return toVertex(mesh, h); }, inOffsets, incoming);
  VertexRings r;
  r.offsets.resize(nv + 1);
  r.ring.reserve(nh);
  std::vector<uint32_t> scratch;
  for (size_t v = 0; v < nv; ++v) {
    scratch.clear();
    for (uint32_t k = outOffsets[v]; k < outOffsets[v + 1]; ++k) scratch.push_back(toVertex(mesh, outgoing[k]));
    for (uint32_t k = inOffsets[v]; k < inOffsets[v + 1]; ++k) scratch.push_back(fromVertex(mesh, incoming[k]));
    std::sort(scratch.begin(), scratch.end());
    scratch.erase(std::unique(scratch.begin(), scratch.end()), scratch.end());
    r.offsets[v] = uint32_t(r.ring.size());
    r.ring.insert(r.ring.end(), scratch.begin(), scratch.end());
  }
  r.offsets[nv] = uint32_t(r.ring.size());
  return r;
}

std::vector<std::vector<uint32_t>> boundaryLoops(const TriMesh& mesh, const MeshAdjacency& adjacency) {
  const size_t nh = adjacency.nHalfEdges(), nv = mesh.positions.size();
  std::vector<uint32_t> offsets, border;
  std::vector<uint32_t> borderHalfEdges;
  for (uint32_t h = 0; h < nh; ++h)
    if (adjacency.opposite(h) == kBorder) borderHalfEdges.push_back(h);
  bucketBy(nv, borderHalfEdges.size(), [&](size_t i) { return fromVertex(mesh, borderHalfEdges[i]); }, offsets,
           border);
  std::vector<uint32_t> cursor(offsets.begin(), offsets.end() - 1);
  std::vector<char> used(borderHalfEdges.size(), 0);
  std::vector<std::vector<uint32_t>> loops;
  for (size_t i = 0; i < borderHalfEdges.size(); ++i) {
    if (used[i]) continue;
    std::vector<uint32_t> loop;
    size_t cur = i;
    while (!used[cur]) {
      used[cur] = 1;
      const uint32_t h = borderHalfEdges[cur];
      loop.push_back(fromVertex(mesh, h));
      const uint32_t b = toVertex(mesh, h);
      // Next unused border half-edge leaving b (at a non-manifold border vertex, any of them).
      size_t next = cur;
      while (cursor[b] < offsets[b + 1] && used[border[cursor[b]]]) ++cursor[b];
      if (cursor[b] < offsets[b + 1]) next = border[cursor[b]];
      if (next == cur) break;
      cur = next;
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

Components connectedComponents(const TriMesh& mesh, const MeshAdjacency& adjacency) {
  const size_t nt = mesh.triangles.size();
  UnionFind uf(nt);
  for (uint32_t h = 0; h < adjacency.nHalfEdges(); ++h) {
    const uint32_t o = adjacency.opposite(h);
    if (o < kNonManifold) uf.unite(triangleOf(h), triangleOf(o));
  }
  if (adjacency.nNonManifoldEdges() > 0) {
    // Triangles around an edge of 3+ triangles are connected too: group them by the undirected edge.
    std::unordered_map<uint64_t, uint32_t> firstOnEdge;
    for (uint32_t h = 0; h < adjacency.nHalfEdges(); ++h) {
      if (adjacency.opposite(h) != kNonManifold) continue;
      uint64_t a = fromVertex(mesh, h), b = toVertex(mesh, h);
      const uint64_t key = std::min(a, b) << 32 | std::max(a, b);
      auto [it, inserted] = firstOnEdge.emplace(key, triangleOf(h));
      if (!inserted) uf.unite(it->second, triangleOf(h));
    }
  }
  Components c;
  c.ofTriangle.resize(nt);
  std::vector<uint32_t> idOfRoot(nt, 0xffffffffu);
  for (uint32_t t = 0; t < nt; ++t) {
    const uint32_t r = uf.find(t);
    if (idOfRoot[r] == 0xffffffffu) idOfRoot[r] = c.count++;
    c.ofTriangle[t] = idOfRoot[r];
  }
  return c;
}

size_t weldVertices(TriMesh& mesh, double tolerance) {
  const size_t nv = mesh.positions.size();
  std::vector<uint32_t> remap(nv);
  std::vector<uint32_t> order(nv);
  std::iota(order.begin(), order.end(), 0u);
  if (tolerance <= 0.0) {
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
      const Vec3 &p = mesh.positions[a], &q = mesh.positions[b];
      if (p.x != q.x) return p.x < q.x;
      if (p.y != q.y) return p.y < q.y;
      if (p.z != q.z) return p.z < q.z;
      return a < b;
    });
    for (size_t i = 0; i < nv; ++i)
      remap[order[i]] = (i > 0 && mesh.positions[order[i]] == mesh.positions[order[i - 1]]) ? remap[order[i - 1]]
                                                                                            : order[i];
  } else {
    // Grid of cell size tolerance: a vertex merges with the first earlier vertex within tolerance
    // in its cell or the 26 around it.
    std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
    auto cellKey = [](int64_t x, int64_t y, int64_t z) {
      return uint64_t(x & 0x1fffff) | uint64_t(y & 0x1fffff) << 21 | uint64_t(z & 0x1fffff) << 42;
    };
    for (uint32_t v = 0; v < nv; ++v) {
      const Vec3& p = mesh.positions[v];
      const int64_t cx = int64_t(std::floor(p.x / tolerance)), cy = int64_t(std::floor(p.y / tolerance)),
                    cz = int64_t(std::floor(p.z / tolerance));
      remap[v] = v;
      bool merged = false;
      for (int dx = -1; dx <= 1 && !merged; ++dx)
        for (int dy = -1; dy <= 1 && !merged; ++dy)
          for (int dz = -1; dz <= 1 && !merged; ++dz) {
            auto it = grid.find(cellKey(cx + dx, cy + dy, cz + dz));
            if (it == grid.end()) continue;
            for (uint32_t u : it->second) {
              const Vec3 d = mesh.positions[u] - p;
              if (d.x * d.x + d.y * d.y + d.z * d.z <= tolerance * tolerance) {
                remap[v] = u;
                merged = true;
                break;
              }
            }
          }
      if (!merged) grid[cellKey(cx, cy, cz)].push_back(v);
    }
  }
  // Compact: keep representatives that a surviving triangle uses.
  std::vector<Tri> tris;
  tris.reserve(mesh.triangles.size());
  for (const Tri& t : mesh.triangles) {
    Tri r{remap[t[0]], remap[t[1]], remap[t[2]]};
    if (r[0] != r[1] && r[1] != r[2] && r[0] != r[2]) tris.push_back(r);
  }
  std::vector<uint32_t> newIndex(nv, 0xffffffffu);
  std::vector<Vec3> positions;
  positions.reserve(nv);
  for (Tri& t : tris)
    for (uint32_t& v : t) {
      if (newIndex[v] == 0xffffffffu) {
        newIndex[v] = uint32_t(positions.size());
        positions.push_back(mesh.positions[v]);
      }
      v = newIndex[v];
    }
  const size_t removed = nv - positions.size();
  mesh.positions = std::move(positions);
  mesh.triangles = std::move(tris);
  return removed;
}

size_t splitNonManifoldVertices(TriMesh& mesh) {
  const MeshAdjacency adjacency(mesh);
  if (adjacency.nNonManifoldVertices() == 0) return 0;
  const size_t nv = mesh.positions.size(), nh = mesh.triangles.size() * 3;
  std::vector<uint32_t> offsets, outgoing;
  bucketBy(nv, nh, [&](size_t h) { return fromVertex(mesh, h); }, offsets, outgoing);
  size_t added = 0;
  std::vector<uint32_t> local, group;
  for (uint32_t v = 0; v < nv; ++v) {
    if (offsets[v + 1] - offsets[v] < 2 ||
        fansAtVertex(v, offsets, outgoing, [&](uint32_t h) { return adjacency.opposite(h); }, local, group) < 2)
      continue;
    // Every fan but the one holding the first triangle moves to a new copy of v.
    std::vector<std::pair<uint32_t, uint32_t>> copyOfRoot;
    for (uint32_t i = 0; i < local.size(); ++i) {
      const uint32_t r = group[i];
      if (r == group[0]) continue;
      auto it = std::find_if(copyOfRoot.begin(), copyOfRoot.end(), [&](auto& p) { return p.first == r; });
      if (it == copyOfRoot.end()) {
        copyOfRoot.emplace_back(r, uint32_t(mesh.positions.size()));
        mesh.positions.push_back(mesh.positions[v]);
        ++added;
        it = copyOfRoot.end() - 1;
      }
      for (uint32_t& w : mesh.triangles[local[i]])
        if (w == v) w = it->second;
    }
  }
  return added;
}

OrientResult orientOutward(TriMesh& mesh) {
  OrientResult result;
  const MeshAdjacency adjacency(mesh);
  const size_t nt = mesh.triangles.size();
  std::vector<int8_t> flip(nt, -1);  // -1 unvisited, 0 keep, 1 flip
  std::vector<uint32_t> queue;
  std::vector<uint32_t> componentOf(nt, 0);
  std::vector<bool> componentClosed;
  uint32_t nComponents = 0;
  for (uint32_t seed = 0; seed < nt; ++seed) {
    if (flip[seed] >= 0) continue;
    const uint32_t comp = nComponents++;
    bool closed = true;
    flip[seed] = 0;
    queue.assign(1, seed);
    for (size_t qi = 0; qi < queue.size(); ++qi) {
      const uint32_t t = queue[qi];
      componentOf[t] = comp;
      for (uint32_t i = 0; i < 3; ++i) {
        const uint32_t h = 3 * t + i, o = adjacency.opposite(h);
        if (o >= kNonManifold) {
          closed = false;
          if (o == kNonManifold) result.orientable = false;
          continue;
        }
        const uint32_t n = triangleOf(o);
        // Same direction on the shared edge means the two disagree, after their own flips.
        const bool sameDirection = fromVertex(mesh, h) == fromVertex(mesh, o);
        const int8_t want = int8_t(flip[t] ^ (sameDirection ? 1 : 0));
        if (flip[n] < 0) {
          flip[n] = want;
          queue.push_back(n);
        } else if (flip[n] != want) {
          result.orientable = false;
        }
      }
    }
    componentClosed.push_back(closed);
  }
  // Volume of each component as it will be after the flips.
  std::vector<double> volume(nComponents, 0.0);
  const Vec3 c = mesh.bounds().center();
  auto corner = [&](uint32_t t, int i) { return mesh.positions[mesh.triangles[t][i]]; };
  for (uint32_t t = 0; t < nt; ++t) {
    const Vec3 a = corner(t, 0) - c, b = corner(t, 1) - c, d = corner(t, 2) - c;
    volume[componentOf[t]] += (flip[t] == 1 ? -1.0 : 1.0) * glm::dot(a, glm::cross(b, d));
  }
  // A closed component nested inside an odd number of others bounds a cavity (an air pocket in
  // bone) and must face inward: negative volume. Nesting by ray parity from one of its vertices.
  std::vector<int> wantedSign(nComponents, 1);
  std::vector<uint32_t> firstTriangle(nComponents, 0xffffffffu);
  for (uint32_t t = nt; t-- > 0;) firstTriangle[componentOf[t]] = t;
  size_t nClosed = 0;
  for (uint32_t k = 0; k < nComponents; ++k) nClosed += componentClosed[k];
  if (nClosed > 1 && nClosed <= 256) {
    const Vec3 dir(0.5773502691896258, 0.5774502691896258, 0.5772502691896258);
    std::vector<uint32_t> crossings(nComponents);
    for (uint32_t k = 0; k < nComponents; ++k) {
      if (!componentClosed[k]) continue;
      const Vec3 p = corner(firstTriangle[k], 0);
      std::fill(crossings.begin(), crossings.end(), 0u);
      for (uint32_t t = 0; t < nt; ++t) {
        const uint32_t other = componentOf[t];
        if (other == k || !componentClosed[other]) continue;
        const Vec3 a = corner(t, 0), e1 = corner(t, 1) - a, e2 = corner(t, 2) - a, pv = glm::cross(dir, e2);
        const double det = glm::dot(e1, pv);
        if (det == 0.0) continue;
        const Vec3 tv = p - a, qv = glm::cross(tv, e1);
        const double u = glm::dot(tv, pv) / det, v = glm::dot(dir, qv) / det, s = glm::dot(e2, qv) / det;
        if (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && s > 0.0) ++crossings[other];
      }
      int depth = 0;
      for (uint32_t other = 0; other < nComponents; ++other) depth += crossings[other] & 1;
      wantedSign[k] = depth % 2 ? -1 : 1;
    }
  }
  for (uint32_t t = 0; t < nt; ++t) {
    const uint32_t comp = componentOf[t];
    const bool turn = componentClosed[comp] && volume[comp] * wantedSign[comp] < 0.0;
    if ((flip[t] == 1) != turn) {
      std::swap(mesh.triangles[t][1], mesh.triangles[t][2]);
      ++result.flipped;
    }
  }
  return result;
}

TriMesh trianglesAround(const TriMesh& mesh, const Vec3& centre, double radius) {
  TriMesh piece;
  std::unordered_map<uint32_t, uint32_t> index;
  for (const Tri& t : mesh.triangles) {
    const Vec3 c = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
    if (glm::length(c - centre) > radius) continue;
    Tri out;
    for (int i = 0; i < 3; ++i) {
      auto [it, fresh] = index.try_emplace(t[i], uint32_t(piece.positions.size()));
      if (fresh) piece.positions.push_back(mesh.positions[t[i]]);
      out[i] = it->second;
    }
    piece.triangles.push_back(out);
  }
  return piece;
}

}  // namespace engine
