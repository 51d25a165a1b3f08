// The only translation unit of cut/ that includes CGAL's 2D triangulation headers.
#include "cut/section_cap.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_face_base_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <glm/geometric.hpp>
#include <string>

#include "engine/error.h"
#include "flat_map.h"

namespace cut {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
struct VertexInfo {
  uint32_t id = 0;      // the caller's vertex id
  uint32_t serial = 0;  // unique over a capper's life: names the vertex between calls
  uint32_t round = 0;   // the last call that used it
};
struct FaceInfo {
  int nesting = -1;  // number of constraints crossed from the infinite face; odd = inside the section
};
using Vb = CGAL::Triangulation_vertex_base_with_info_2<VertexInfo, Kernel>;
using Fbi = CGAL::Triangulation_face_base_with_info_2<FaceInfo, Kernel>;
using Fb = CGAL::Constrained_triangulation_face_base_2<Kernel, Fbi>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
// No intersection tag: crossing constraints throw, and we refuse such a section with a reason.
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::No_constraint_intersection_tag>;
using Vh = Cdt::Vertex_handle;

// Nesting levels by flood fill from the infinite face, crossing one constraint per level.
void markNesting(Cdt& cdt) {
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info().nesting = -1;
  std::vector<Cdt::Face_handle> border{cdt.infinite_face()}, next, queue;
  int level = 0;
  while (!border.empty()) {
    next.clear();
    for (Cdt::Face_handle start : border) {
      if (start->info().nesting != -1) continue;
      queue.assign(1, start);
      start->info().nesting = level;
      while (!queue.empty()) {
        Cdt::Face_handle f = queue.back();
        queue.pop_back();
        for (int i = 0; i < 3; ++i) {
          Cdt::Face_handle n = f->neighbor(i);
          if (n->info().nesting != -1) continue;
          if (cdt.is_constrained({f, i})) {
            next.push_back(n);
          } else {
            n->info().nesting = level;
            queue.push_back(n);
          }
        }
      }
    }
    border.swap(next);
    ++level;
  }
}

struct PointKey {
  uint64_t x = 0, y = 0;  // the projected point's coordinates, bit for bit
  bool operator==(const PointKey&) const = default;
};
PointKey keyOf(const Kernel::Point_2& p) { return {std::bit_cast<uint64_t>(p.x()), std::bit_cast<uint64_t>(p.y())}; }
uint64_t hashOf(const PointKey& k) { return (k.x * 0x9e3779b97f4a7c15ull ^ k.y) * 0xbf58476d1ce4e5b9ull; }
using detail::FlatMap;

// An orthonormal basis (u, v) of the plane with the given unit normal, u x v = normal.
void planeBasis(const engine::Vec3& normal, engine::Vec3& u, engine::Vec3& v) {
  const engine::Vec3 helper = std::abs(normal.x) < 0.9 ? engine::Vec3(1, 0, 0) : engine::Vec3(0, 1, 0);
  u = glm::normalize(glm::cross(helper, normal));
  v = glm::cross(normal, u);
}

const char* const kCrossing = "the section's border crosses itself once projected on the plane";
const char* const kSamePoint = "two border vertices of the section project to the same point";

}  // namespace

struct SectionCapper::State {
  engine::Vec3 u, v;  // orthonormal basis of the plane, u x v = normal
  Cdt cdt;
  FlatMap<PointKey, Vh> vertexAt;              // the last call's vertices by projected point
  std::vector<std::pair<Vh, Vh>> constraints;  // the last border
  FlatMap<uint64_t, char> lastFaces;           // the last cap's triangles by serials (21 bits each)
  uint32_t nextSerial = 0, round = 0;
  bool built = false;

  void reset() {
    cdt.clear();
    vertexAt.reset(0);
    constraints.clear();
    lastFaces.reset(0);
    nextSerial = 0;
    built = false;
  }
  Kernel::Point_2 project(const engine::Vec3& p) const { return {glm::dot(p, u), glm::dot(p, v)}; }

  // From nothing: all border vertices at once (CGAL sorts them along a space-filling curve).
  void build(const std::vector<uint32_t>& ids, const std::vector<Kernel::Point_2>& points,
             const std::vector<std::pair<uint32_t, uint32_t>>& border) {
    reset();
    std::vector<std::pair<Kernel::Point_2, VertexInfo>> withInfo;
    withInfo.reserve(ids.size());
    for (size_t i = 0; i < ids.size(); ++i) withInfo.emplace_back(points[i], VertexInfo{ids[i], nextSerial++, round});
    cdt.insert(withInfo.begin(), withInfo.end());
    if (cdt.number_of_vertices() != ids.size()) throw engine::GeometryError(kSamePoint);
    std::vector<Vh> handles(ids.size());
    for (auto h = cdt.finite_vertices_begin(); h != cdt.finite_vertices_end(); ++h) handles[h->info().serial] = h;
    auto handle = [&](uint32_t id) {
      return handles[size_t(std::lower_bound(ids.begin(), ids.end(), id) - ids.begin())];
    };
    for (const auto& [a, b] : border) {
      constraints.emplace_back(handle(a), handle(b));
      cdt.insert_constraint(constraints.back().first, constraints.back().second);
    }
    built = true;
  }

  // From the last border: remove what went, insert what came. False where the last triangulation
  // cannot be changed that way (a constraint no longer one edge); then build instead.
  bool update(const std::vector<uint32_t>& ids, const std::vector<Kernel::Point_2>& points,
              const std::vector<std::pair<uint32_t, uint32_t>>& border, size_t nPositions) {
    std::vector<Vh> handles(ids.size());
    std::vector<size_t> fresh;
    for (size_t i = 0; i < ids.size(); ++i) {
      const Vh* old = vertexAt.find(keyOf(points[i]));
      if (!old) {
        fresh.push_back(i);
        continue;
      }
      handles[i] = *old;
      if (handles[i]->info().round == round) throw engine::GeometryError(kSamePoint);
      handles[i]->info().id = ids[i];
      handles[i]->info().round = round;
    }
    // The new border's edges at each vertex (by the caller's ids), to tell which old constraints stay.
    std::vector<uint32_t> slot(nPositions, 0);
    for (size_t i = 0; i < ids.size(); ++i) slot[ids[i]] = uint32_t(i);
    std::vector<uint32_t> begin(ids.size() + 1, 0), other(2 * border.size());
    for (const auto& [a, b] : border) ++begin[slot[a] + 1], ++begin[slot[b] + 1];
    for (size_t i = 0; i < ids.size(); ++i) begin[i + 1] += begin[i];
    {
      std::vector<uint32_t> next(begin.begin(), begin.end() - 1);
      for (const auto& [a, b] : border) other[next[slot[a]]++] = b, other[next[slot[b]]++] = a;
    }
    auto inBorder = [&](uint32_t a, uint32_t b) {
      const uint32_t i = slot[a];
      return std::find(other.begin() + begin[i], other.begin() + begin[i + 1], b) != other.begin() + begin[i + 1];
    };
    for (const auto& [a, b] : constraints) {
      if (a->info().round != round || b->info().round != round) continue;  // goes with its vertex
      if (inBorder(a->info().id, b->info().id)) continue;
      Cdt::Face_handle f;
      int i;
      if (!cdt.is_edge(a, b, f, i)) return false;
      cdt.remove_constrained_edge(f, i);
    }
    for (const auto& [a, b] : constraints)
      for (Vh h : {a, b})
        if (h->info().round != round && h->info().round != 0) {  // once each: round 0 marks it gone
          cdt.remove_incident_constraints(h);
          h->info().round = 0;
          gone.push_back(h);
        }
    for (Vh h : gone) cdt.remove(h);
    gone.clear();
    Cdt::Face_handle hint;
    for (size_t i : fresh) {
      const size_t before = cdt.number_of_vertices();
      const Vh h = cdt.insert(points[i], hint);
      if (cdt.number_of_vertices() == before) throw engine::GeometryError(kSamePoint);
      h->info() = {ids[i], nextSerial++, round};
      handles[i] = h;
      hint = h->face();
    }
    constraints.clear();
    for (const auto& [a, b] : border) {
      const Vh ha = handles[slot[a]], hb = handles[slot[b]];
      constraints.emplace_back(ha, hb);
      Cdt::Face_handle f;
      int i;
      if (!(cdt.is_edge(ha, hb, f, i) && f->is_constrained(i))) cdt.insert_constraint(ha, hb);
    }
    return true;
  }
  std::vector<Vh> gone;
};

SectionCapper::SectionCapper(const engine::Vec3& normal) : state_(std::make_unique<State>()) {
  planeBasis(normal, state_->u, state_->v);
}

SectionCapper::~SectionCapper() = default;

std::vector<engine::Tri> SectionCapper::cap(const std::vector<engine::Vec3>& positions,
                                            const std::vector<std::pair<uint32_t, uint32_t>>& border,
                                            std::vector<uint8_t>* isNew) {
  State& s = *state_;
  if (border.empty()) {  // e.g. a plane between two components, touching neither
    s.reset();
    if (isNew) isNew->clear();
    return {};
  }
  std::vector<uint32_t> ids;
  ids.reserve(2 * border.size());
  for (const auto& [a, b] : border) ids.push_back(a), ids.push_back(b);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::vector<Kernel::Point_2> points;
  points.reserve(ids.size());
  for (uint32_t id : ids) points.push_back(s.project(positions[id]));
  ++s.round;
  try {
    // Serials name faces in 21 bits each; a capper that has seen that many vertices starts again.
    if (!s.built || s.nextSerial + ids.size() >= (1u << 21) || !s.update(ids, points, border, positions.size()))
      s.build(ids, points, border);
  } catch (const engine::GeometryError&) {
    s.reset();
    throw;
  } catch (const std::exception&) {  // CGAL's Intersection_of_constraints_exception
    s.reset();
    throw engine::GeometryError(kCrossing);
  }
  markNesting(s.cdt);
  s.vertexAt.reset(s.cdt.number_of_vertices());
  for (auto h = s.cdt.finite_vertices_begin(); h != s.cdt.finite_vertices_end(); ++h)
    s.vertexAt.insert(keyOf(h->point()), h);
  std::vector<engine::Tri> cap;
  cap.reserve(s.cdt.number_of_faces());
  FlatMap<uint64_t, char> faces;
  faces.reset(s.cdt.number_of_faces());
  if (isNew) isNew->clear();
  for (auto f = s.cdt.finite_faces_begin(); f != s.cdt.finite_faces_end(); ++f) {
    if (f->info().nesting % 2 != 1) continue;
    cap.push_back({f->vertex(0)->info().id, f->vertex(1)->info().id, f->vertex(2)->info().id});  // ccw
    uint64_t serial[3] = {f->vertex(0)->info().serial, f->vertex(1)->info().serial, f->vertex(2)->info().serial};
    std::sort(serial, serial + 3);
    const uint64_t key = serial[0] << 42 | serial[1] << 21 | serial[2];
    faces.insert(key, 1);
    if (isNew) isNew->push_back(!s.lastFaces.find(key));
  }
  s.lastFaces = std::move(faces);
  return cap;
}

std::vector<std::pair<uint32_t, uint32_t>> crossingBorderEdges(const std::vector<engine::Vec3>& positions,
                                                               const std::vector<std::pair<uint32_t, uint32_t>>& border,
                                                               const engine::Vec3& normal) {
  engine::Vec3 u, v;
  planeBasis(normal, u, v);
  auto project = [&](uint32_t id) { return Kernel::Point_2(glm::dot(positions[id], u), glm::dot(positions[id], v)); };
  std::vector<Kernel::Segment_2> segments;
  segments.reserve(border.size());
  CGAL::Bbox_2 all;
  for (const auto& [a, b] : border) {
    segments.emplace_back(project(a), project(b));
    all += segments.back().bbox();
  }
  // A grid of about one edge per cell; each edge listed in the cells its bounds meet.
  const int n = std::max(1, int(std::sqrt(double(border.size()))));
  const double w = std::max(all.xmax() - all.xmin(), 1e-300) / n, h = std::max(all.ymax() - all.ymin(), 1e-300) / n;
  auto cellX = [&](double x) { return std::clamp(int((x - all.xmin()) / w), 0, n - 1); };
  auto cellY = [&](double y) { return std::clamp(int((y - all.ymin()) / h), 0, n - 1); };
  std::vector<std::vector<uint32_t>> cells(size_t(n) * n);
  for (uint32_t e = 0; e < segments.size(); ++e) {
    const CGAL::Bbox_2 box = segments[e].bbox();
    for (int i = cellX(box.xmin()); i <= cellX(box.xmax()); ++i)
      for (int j = cellY(box.ymin()); j <= cellY(box.ymax()); ++j) cells[size_t(i) * n + j].push_back(e);
  }
  std::vector<std::pair<uint32_t, uint32_t>> crossing;
  for (const std::vector<uint32_t>& cell : cells)
    for (size_t i = 0; i < cell.size(); ++i)
      for (size_t j = i + 1; j < cell.size(); ++j) {
        const uint32_t e = std::min(cell[i], cell[j]), f = std::max(cell[i], cell[j]);
        const auto& [a, b] = border[e];
        const auto& [c, d] = border[f];
        const Kernel::Segment_2 &s = segments[e], &t = segments[f];
        bool meet;
        if (a == c || a == d || b == c || b == d) {
          // One shared end: they meet elsewhere only when they lie along one line, on the same side of it.
          const Kernel::Point_2& shared = (a == c || a == d) ? s.source() : s.target();
          const Kernel::Point_2& p = shared == s.source() ? s.target() : s.source();
          const Kernel::Point_2& q = (c == a || c == b) ? t.target() : t.source();
          meet = CGAL::orientation(shared, p, q) == CGAL::COLLINEAR && CGAL::angle(p, shared, q) == CGAL::ACUTE;
        } else {
          meet = CGAL::do_intersect(s, t);
        }
        if (meet) crossing.emplace_back(e, f);
      }
  std::sort(crossing.begin(), crossing.end());  // a pair in several cells is listed once
  crossing.erase(std::unique(crossing.begin(), crossing.end()), crossing.end());
  return crossing;
}

std::vector<engine::Tri> capSection(const std::vector<engine::Vec3>& positions,
                                    const std::vector<std::pair<uint32_t, uint32_t>>& border,
                                    const engine::Vec3& normal) {
  return SectionCapper(normal).cap(positions, border);
}

}  // namespace cut
