#include "engine/isosurface.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <thread>

#include <glm/geometric.hpp>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "engine/error.h"

namespace engine {

namespace {

// === The case table ======================================================================
// Corner c of a cell sits at (c & 1, c >> 1 & 1, c >> 2 & 1). Edge 4 a + k runs along axis a from
// its base corner; k picks the base corner's two other coordinates. A vertex slot below 12 is an
// edge; slot 12 + n is the centre of loop n of the case.

struct CaseEntry {
  uint8_t nTriangles = 0;
  uint8_t nCenters = 0;
  uint16_t cutEdges = 0;  // bit mask of the edges whose corners differ
  std::array<std::array<uint8_t, 3>, 16> triangles{};
  std::array<uint16_t, 4> centerEdges{};  // bit mask of the edges of each centre's loop
};

constexpr int cornerBit(int c, int axis) { return (c >> axis) & 1; }

struct CubeGeometry {
  std::array<std::array<int, 2>, 12> edgeCorners{};
  std::array<std::array<int, 4>, 6> faceCorners{};  // cyclic order
  std::array<int, 6> faceAxis{}, faceSide{};
  std::array<uint8_t, 12> edgeFaces{};  // bit mask of the two faces holding each edge

  CubeGeometry() {
    for (int a = 0; a < 3; ++a)
      for (int k = 0; k < 4; ++k) {
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        const int base = (k & 1) << b | (k >> 1) << c;
        edgeCorners[4 * a + k] = {base, base | 1 << a};
      }
    for (int a = 0; a < 3; ++a)
      for (int s = 0; s < 2; ++s) {
        const int f = 2 * a + s, b = (a + 1) % 3, c = (a + 2) % 3;
        faceAxis[f] = a;
        faceSide[f] = s;
        const int rim[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
        for (int i = 0; i < 4; ++i) faceCorners[f][i] = s << a | rim[i][0] << b | rim[i][1] << c;
      }
    for (int e = 0; e < 12; ++e)
      for (int f = 0; f < 6; ++f) {
        const int a = faceAxis[f];
        if (cornerBit(edgeCorners[e][0], a) == faceSide[f] && cornerBit(edgeCorners[e][1], a) == faceSide[f])
          edgeFaces[e] |= uint8_t(1 << f);
      }
  }
  int edgeBetween(int c0, int c1) const {
    for (int e = 0; e < 12; ++e)
      if ((edgeCorners[e][0] == c0 && edgeCorners[e][1] == c1) || (edgeCorners[e][0] == c1 && edgeCorners[e][1] == c0))
        return e;
    return -1;
  }
  Vec3 corner(int c) const { return Vec3(c & 1, c >> 1 & 1, c >> 2 & 1); }
  Vec3 midpoint(int e) const { return 0.5 * (corner(edgeCorners[e][0]) + corner(edgeCorners[e][1])); }
};

// Builds the contour loops of one case from the face rule, oriented with the inside on the left seen
// from outside the cube, and triangulates them. Returns false if the rule gave an inconsistent loop
// (it cannot; the check guards the generator).
bool buildCase(const CubeGeometry& g, int mask, bool flipAll, CaseEntry& out) {
  auto inside = [&](int c) { return (mask >> c & 1) != 0; };
  std::array<int, 12> next;
  next.fill(-1);
  int nIn[12] = {};
  auto addSegment = [&](int p, int q, const Vec3& insidePoint, int face) {
    const Vec3 n = Vec3(0.0);
    Vec3 normal = n;
    normal[g.faceAxis[face]] = g.faceSide[face] ? 1.0 : -1.0;
    const Vec3 P = g.midpoint(p), Q = g.midpoint(q);
    if (glm::dot(glm::cross(normal, Q - P), insidePoint - P) < 0.0) std::swap(p, q);
    if (next[p] != -1) return false;
    next[p] = q;
    ++nIn[q];
    return true;
  };
  for (int f = 0; f < 6; ++f) {
    const auto& q = g.faceCorners[f];
    int cut[4], nCut = 0;
    for (int i = 0; i < 4; ++i)
      if (inside(q[i]) != inside(q[(i + 1) % 4])) cut[nCut++] = i;  // rim edge q[i] -> q[i+1]
    if (nCut == 2) {
      const int e0 = g.edgeBetween(q[cut[0]], q[cut[0] + 1 == 4 ? 0 : cut[0] + 1]);
      const int e1 = g.edgeBetween(q[cut[1]], q[(cut[1] + 1) % 4]);
      const int in0 = inside(g.edgeCorners[e0][0]) ? g.edgeCorners[e0][0] : g.edgeCorners[e0][1];
      if (!addSegment(e0, e1, g.corner(in0), f)) return false;
    } else if (nCut == 4) {
      // Ambiguous face: cut off each inside corner on its own.
      for (int i = 0; i < 4; ++i) {
        if (!inside(q[i])) continue;
        const int ePrev = g.edgeBetween(q[(i + 3) % 4], q[i]), eNext = g.edgeBetween(q[i], q[(i + 1) % 4]);
        if (!addSegment(ePrev, eNext, g.corner(q[i]), f)) return false;
      }
    }
  }
  for (int e = 0; e < 12; ++e)
    if ((next[e] != -1) != (nIn[e] == 1)) return false;
  out = CaseEntry{};
  for (int e = 0; e < 12; ++e)
    if (inside(g.edgeCorners[e][0]) != inside(g.edgeCorners[e][1])) out.cutEdges |= uint16_t(1 << e);
  bool used[12] = {};
  for (int start = 0; start < 12; ++start) {
    if (next[start] == -1 || used[start]) continue;
    int loop[12], n = 0;
    for (int e = start; !used[e]; e = next[e]) {
      used[e] = true;
      loop[n++] = e;
    }
    auto shareFace = [&](int a, int b) { return (g.edgeFaces[loop[a]] & g.edgeFaces[loop[b]]) != 0; };
    int apex = -1;
    for (int a = 0; a < n && apex < 0; ++a) {
      bool ok = true;
      for (int j = 2; j + 1 < n && ok; ++j) ok = !shareFace(a, (a + j) % n);
      if (ok) apex = a;
    }
    auto emit = [&](uint8_t x, uint8_t y, uint8_t z) {
      out.triangles[out.nTriangles++] = flipAll ? std::array<uint8_t, 3>{x, z, y} : std::array<uint8_t, 3>{x, y, z};
    };
    if (apex >= 0) {
      for (int j = 1; j + 1 < n; ++j)
        emit(uint8_t(loop[apex]), uint8_t(loop[(apex + j) % n]), uint8_t(loop[(apex + j + 1) % n]));
    } else {
      const uint8_t centre = uint8_t(12 + out.nCenters);
      uint16_t edges = 0;
      for (int j = 0; j < n; ++j) edges |= uint16_t(1 << loop[j]);
      out.centerEdges[out.nCenters++] = edges;
      for (int j = 0; j < n; ++j) emit(centre, uint8_t(loop[j]), uint8_t(loop[(j + 1) % n]));
    }
  }
  return true;
}

struct CaseTable {
  CubeGeometry geometry;
  std::array<CaseEntry, 256> cases;
  CaseTable() {
    // Orientation: case 1 (corner 0 inside) must face away from corner 0; decide the global sign once.
    CaseEntry probe;
    buildCase(geometry, 1, false, probe);
    const auto& t = probe.triangles[0];
    const Vec3 a = geometry.midpoint(t[0]), b = geometry.midpoint(t[1]), c = geometry.midpoint(t[2]);
    const bool flip = glm::dot(glm::cross(b - a, c - a), Vec3(1.0)) < 0.0;
    for (int m = 0; m < 256; ++m)
      if (!buildCase(geometry, m, flip, cases[m])) throw std::logic_error("inconsistent marching cubes case");
  }
};

const CaseTable& caseTable() {
  static const CaseTable table;
  return table;
}

// === Extraction ==========================================================================

constexpr uint32_t kUnset = 0xffffffffu;

// The padded grid: one layer of outside samples around the volume, as bits, 64 per word along x.
struct BitGrid {
  int nx, ny, nz, words;  // padded dimensions
  std::vector<uint64_t> bits;
  const uint64_t* row(int j, int k) const { return bits.data() + (size_t(k) * ny + j) * words; }
  static bool bit(const uint64_t* r, int i) { return (r[i >> 6] >> (i & 63)) & 1; }
};

// Inside bits of one unpadded row: bit i of out is src[i] >= iso. Four samples a compare with SSE2
// (every x86-64 has it), a scalar loop elsewhere and for the tail.
void classifyRow(const float* src, int n, float iso, uint64_t* out) {
  const int words = (n + 63) / 64;
  for (int w = 0; w < words; ++w) out[w] = 0;
  int i = 0;
#if defined(__SSE2__)
  const __m128 threshold = _mm_set1_ps(iso);
  for (; i + 4 <= n; i += 4) {
    const uint64_t bits = uint64_t(_mm_movemask_ps(_mm_cmpge_ps(_mm_loadu_ps(src + i), threshold)));
    out[i >> 6] |= bits << (i & 63);
  }
#endif
  for (; i < n; ++i) out[i >> 6] |= uint64_t(src[i] >= iso) << (i & 63);
}

BitGrid classify(const Volume& v, float iso, int threads) {
  BitGrid g{v.nx + 2, v.ny + 2, v.nz + 2, (v.nx + 2 + 63) / 64, {}};
  g.bits.assign(size_t(g.words) * g.ny * g.nz, 0);
  auto work = [&](int k0, int k1) {
    std::vector<uint64_t> row(size_t(g.words) + 1, 0);
    for (int k = k0; k < k1; ++k)
      for (int j = 0; j < v.ny; ++j) {
        classifyRow(v.values.data() + v.index(0, j, k), v.nx, iso, row.data());
        // Shift by one for the padding sample at i = 0.
        uint64_t* dst = g.bits.data() + (size_t(k + 1) * g.ny + (j + 1)) * g.words;
        uint64_t carry = 0;
        for (int w = 0; w < g.words; ++w) {
          dst[w] = row[w] << 1 | carry;
          carry = row[w] >> 63;
        }
      }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, v.nz * t / threads, v.nz * (t + 1) / threads);
  work(0, v.nz / threads);
  for (auto& th : pool) th.join();
  return g;
}

struct SlabOutput {
  std::vector<Vec3> positions;
  std::vector<Tri> triangles;
  std::vector<uint32_t> bottomX, bottomY;  // ids on the first plane's x and y edges (for splicing)
  std::vector<uint32_t> topX, topY;        // ids on the plane after the last slab
};

// Marches the cell slabs [k0, k1) of the padded grid.
void marchSlabs(const Volume& vol, const BitGrid& g, float iso, int k0, int k1, SlabOutput& out) {
  const CaseTable& table = caseTable();
  const CubeGeometry& geo = table.geometry;
  const size_t planeSize = size_t(g.nx) * g.ny;
  std::vector<uint32_t> xEdge[2], yEdge[2], zEdge(planeSize, kUnset);
  for (int p = 0; p < 2; ++p) xEdge[p].assign(planeSize, kUnset), yEdge[p].assign(planeSize, kUnset);
  std::vector<uint32_t> touchedZ, touchedPlane[2];  // slots to reset when a buffer is reused

  auto sample = [&](int I, int J, int K) -> float {  // padded coordinates
    const int i = I - 1, j = J - 1, k = K - 1;
    if (i < 0 || j < 0 || k < 0 || i >= vol.nx || j >= vol.ny || k >= vol.nz) return std::nanf("");
    return vol.at(i, j, k);
  };
  // The vertex on the grid edge from padded point (I, J, K) along axis.
  auto makeVertex = [&](int I, int J, int K, int axis) -> uint32_t {
    int I1 = I, J1 = J, K1 = K;
    (axis == 0 ? I1 : axis == 1 ? J1 : K1) += 1;
    const float a = sample(I, J, K), b = sample(I1, J1, K1);
    double t = 0.5;  // against the padding (or a NaN sample) the surface closes half-way
    if (std::isfinite(a) && std::isfinite(b) && a != b) t = (double(iso) - a) / (double(b) - a);
    t = std::clamp(t, kMinEdgeFraction, 1.0 - kMinEdgeFraction);
    Vec3 p(I - 1, J - 1, K - 1);
    p[axis] += t;
    out.positions.push_back(vol.origin + p * vol.spacing);
    return uint32_t(out.positions.size() - 1);
  };

  int cur = 0;  // xEdge[cur], yEdge[cur]: plane k; the other: plane k + 1
  for (int k = k0; k < k1; ++k) {
    const int top = 1 - cur;
    for (int j = 0; j + 1 < g.ny; ++j) {
      const uint64_t *r00 = g.row(j, k), *r10 = g.row(j + 1, k), *r01 = g.row(j, k + 1), *r11 = g.row(j + 1, k + 1);
      for (int w = 0; w < g.words; ++w) {
        auto shifted = [&](const uint64_t* r) { return (r[w] >> 1) | (w + 1 < g.words ? r[w + 1] << 63 : 0); };
        const uint64_t a = r00[w];
        uint64_t active = (a ^ shifted(r00)) | (a ^ r10[w]) | (a ^ shifted(r10)) | (a ^ r01[w]) |
                          (a ^ shifted(r01)) | (a ^ r11[w]) | (a ^ shifted(r11));
        const int lastCell = g.nx - 2;  // cells i in [0, nx - 1)
        if (w * 64 + 63 > lastCell) active &= lastCell - w * 64 >= 0 ? (~uint64_t(0) >> (63 - (lastCell - w * 64))) : 0;
        while (active) {
          const int i = w * 64 + std::countr_zero(active);
          active &= active - 1;
          const int mask = BitGrid::bit(r00, i) | BitGrid::bit(r00, i + 1) << 1 | BitGrid::bit(r10, i) << 2 |
                           BitGrid::bit(r10, i + 1) << 3 | BitGrid::bit(r01, i) << 4 | BitGrid::bit(r01, i + 1) << 5 |
                           BitGrid::bit(r11, i) << 6 | BitGrid::bit(r11, i + 1) << 7;
          const CaseEntry& entry = table.cases[mask];
          uint32_t ids[16];
          auto edgeId = [&](int e) -> uint32_t {
            const int axis = e / 4, base = geo.edgeCorners[e][0];
            const int di = base & 1, dj = base >> 1 & 1, dk = base >> 2 & 1;
            const size_t slot = size_t(j + dj) * g.nx + (i + di);
            uint32_t* ref;
            if (axis == 2) {
              ref = &zEdge[slot];
              if (*ref == kUnset) touchedZ.push_back(uint32_t(slot));
            } else {
              const int buffer = dk ? top : cur;
              ref = &(axis == 0 ? xEdge : yEdge)[buffer][slot];
              if (*ref == kUnset) touchedPlane[buffer].push_back(uint32_t(slot));
            }
            if (*ref == kUnset) *ref = makeVertex(i + di, j + dj, k + dk, axis);
            return *ref;
          };
          for (unsigned cut = entry.cutEdges; cut; cut &= cut - 1) {
            const int e = std::countr_zero(cut);
            ids[e] = edgeId(e);
          }
          for (int c = 0; c < entry.nCenters; ++c) {
            Vec3 sum(0.0);
            int n = 0;
            for (int e = 0; e < 12; ++e)
              if (entry.centerEdges[c] >> e & 1) sum += out.positions[ids[e]], ++n;
            out.positions.push_back(sum / double(n));
            ids[12 + c] = uint32_t(out.positions.size() - 1);
          }
          for (int t = 0; t < entry.nTriangles; ++t)
            out.triangles.push_back({ids[entry.triangles[t][0]], ids[entry.triangles[t][1]], ids[entry.triangles[t][2]]});
        }
      }
    }
    if (k == k0) out.bottomX = xEdge[cur], out.bottomY = yEdge[cur];
    for (uint32_t s : touchedZ) zEdge[s] = kUnset;
    touchedZ.clear();
    if (k + 1 == k1) {
      out.topX = xEdge[top];
      out.topY = yEdge[top];
      break;
    }
    // Plane k is done: reset the slots it used, for plane k + 2.
    for (uint32_t s : touchedPlane[cur]) xEdge[cur][s] = kUnset, yEdge[cur][s] = kUnset;
    touchedPlane[cur].clear();
    cur = top;
  }
}

}  // namespace

TriMesh extractIsosurface(const Volume& volume, const IsosurfaceParams& params) {
  if (volume.nx < 1 || volume.ny < 1 || volume.nz < 1 || volume.values.size() != volume.nVoxels())
    throw GeometryError("isosurface: the volume is empty or its values do not match its size");
  const float iso = float(params.iso);
  const int threads = std::clamp(params.threads, 1, std::max(1, volume.nz / 8));
  const BitGrid grid = classify(volume, iso, threads);
  const int nSlabs = grid.nz - 1;
  std::vector<SlabOutput> parts(threads);
  {
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t)
      pool.emplace_back([&, t] { marchSlabs(volume, grid, iso, nSlabs * t / threads, nSlabs * (t + 1) / threads, parts[t]); });
    marchSlabs(volume, grid, iso, 0, nSlabs / threads, parts[0]);
    for (auto& th : pool) th.join();
  }
  // Splice: the vertices on the plane between two parts were made by both; keep the lower part's.
  TriMesh mesh;
  size_t nv = 0, nt = 0;
  for (const SlabOutput& p : parts) nv += p.positions.size(), nt += p.triangles.size();
  mesh.positions.reserve(nv);
  mesh.triangles.reserve(nt);
  std::vector<uint32_t> prevTopX, prevTopY;
  for (size_t t = 0; t < parts.size(); ++t) {
    SlabOutput& p = parts[t];
    std::vector<uint32_t> remap(p.positions.size(), kUnset);
    if (t > 0) {
      for (size_t s = 0; s < p.bottomX.size(); ++s) {
        if (p.bottomX[s] != kUnset) remap[p.bottomX[s]] = prevTopX[s];
        if (p.bottomY[s] != kUnset) remap[p.bottomY[s]] = prevTopY[s];
      }
    }
    for (size_t v = 0; v < p.positions.size(); ++v)
      if (remap[v] == kUnset) {
        remap[v] = uint32_t(mesh.positions.size());
        mesh.positions.push_back(p.positions[v]);
      }
    for (const Tri& tri : p.triangles) mesh.triangles.push_back({remap[tri[0]], remap[tri[1]], remap[tri[2]]});
    prevTopX = std::move(p.topX);
    prevTopY = std::move(p.topY);
    for (uint32_t& id : prevTopX)
      if (id != kUnset) id = remap[id];
    for (uint32_t& id : prevTopY)
      if (id != kUnset) id = remap[id];
  }
  return mesh;
}

Volume resampleTrilinear(const Volume& v, int nx, int ny, int nz) {
  if (v.nVoxels() == 0 || nx < 1 || ny < 1 || nz < 1) throw GeometryError("resample: empty volume or size");
  Volume r;
  r.nx = nx, r.ny = ny, r.nz = nz;
  r.origin = v.origin;
  const Vec3 extent = Vec3(v.nx - 1, v.ny - 1, v.nz - 1) * v.spacing;
  r.spacing = Vec3(nx > 1 ? extent.x / (nx - 1) : v.spacing.x, ny > 1 ? extent.y / (ny - 1) : v.spacing.y,
                   nz > 1 ? extent.z / (nz - 1) : v.spacing.z);
  r.values.resize(r.nVoxels());
  auto coord = [](int i, int n, int m, int& i0, double& f) {
    const double x = n > 1 ? double(i) * (m - 1) / (n - 1) : 0.0;
    i0 = std::min(int(x), std::max(m - 2, 0));
    f = m > 1 ? x - i0 : 0.0;
  };
  auto work = [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k) {
      int z0;
      double fz;
      coord(k, nz, v.nz, z0, fz);
      const int z1 = std::min(z0 + 1, v.nz - 1);
      for (int j = 0; j < ny; ++j) {
        int y0;
        double fy;
        coord(j, ny, v.ny, y0, fy);
        const int y1 = std::min(y0 + 1, v.ny - 1);
        for (int i = 0; i < nx; ++i) {
          int x0;
          double fx;
          coord(i, nx, v.nx, x0, fx);
          const int x1 = std::min(x0 + 1, v.nx - 1);
          auto lerp = [](double a, double b, double f) { return a + (b - a) * f; };
          const double c00 = lerp(v.at(x0, y0, z0), v.at(x1, y0, z0), fx), c10 = lerp(v.at(x0, y1, z0), v.at(x1, y1, z0), fx);
          const double c01 = lerp(v.at(x0, y0, z1), v.at(x1, y0, z1), fx), c11 = lerp(v.at(x0, y1, z1), v.at(x1, y1, z1), fx);
          r.values[r.index(i, j, k)] = float(lerp(lerp(c00, c10, fy), lerp(c01, c11, fy), fz));
        }
      }
    }
  };
  std::thread other(work, nz / 2, nz);
  work(0, nz / 2);
  other.join();
  return r;
}

}  // namespace engine
