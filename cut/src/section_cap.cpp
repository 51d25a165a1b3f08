// The only translation unit of cut/ that includes CGAL's 2D triangulation headers.
#include "cut/section_cap.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_face_base_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <cmath>
#include <algorithm>
#include <string>

#include <glm/geometric.hpp>

#include "engine/error.h"

namespace cut {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
struct FaceInfo {
  int nesting = -1;  // number of constraints crossed from the infinite face; odd = inside the section
};
using Vb = CGAL::Triangulation_vertex_base_with_info_2<uint32_t, Kernel>;
using Fbi = CGAL::Triangulation_face_base_with_info_2<FaceInfo, Kernel>;
using Fb = CGAL::Constrained_triangulation_face_base_2<Kernel, Fbi>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
// No intersection tag: crossing constraints throw, and we refuse such a section with a reason.
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::No_constraint_intersection_tag>;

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

}  // namespace

std::vector<engine::Tri> capSection(const std::vector<engine::Vec3>& positions,
                                    const std::vector<std::pair<uint32_t, uint32_t>>& border,
                                    const engine::Vec3& normal) {
  if (border.empty()) return {};  // e.g. a plane between two components, touching neither
  // An orthonormal basis (u, v) of the plane with u x v = normal.
  const engine::Vec3 helper = std::abs(normal.x) < 0.9 ? engine::Vec3(1, 0, 0) : engine::Vec3(0, 1, 0);
  const engine::Vec3 u = glm::normalize(glm::cross(helper, normal)), v = glm::cross(normal, u);
  // All border vertices at once: CGAL sorts them along a space-filling curve before inserting.
  std::vector<uint32_t> ids;
  ids.reserve(2 * border.size());
  for (const auto& [a, b] : border) ids.push_back(a), ids.push_back(b);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::vector<std::pair<Kernel::Point_2, uint32_t>> points;
  points.reserve(ids.size());
  for (uint32_t id : ids) points.emplace_back(Kernel::Point_2(glm::dot(positions[id], u), glm::dot(positions[id], v)), id);
  Cdt cdt;
  cdt.insert(points.begin(), points.end());
  if (cdt.number_of_vertices() != ids.size())
    throw engine::GeometryError("two border vertices of the section project to the same point");
  std::vector<Cdt::Vertex_handle> handles(ids.size());
  for (auto h = cdt.finite_vertices_begin(); h != cdt.finite_vertices_end(); ++h)
    handles[size_t(std::lower_bound(ids.begin(), ids.end(), h->info()) - ids.begin())] = h;
  auto handle = [&](uint32_t id) { return handles[size_t(std::lower_bound(ids.begin(), ids.end(), id) - ids.begin())]; };
  try {
    for (const auto& [a, b] : border) cdt.insert_constraint(handle(a), handle(b));
  } catch (const std::exception&) {  // CGAL's Intersection_of_constraints_exception
    throw engine::GeometryError("the section's border crosses itself once projected on the plane");
  }
  markNesting(cdt);
  std::vector<engine::Tri> cap;
  cap.reserve(cdt.number_of_faces());
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
    if (f->info().nesting % 2 == 1)
      cap.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});  // CGAL faces are ccw
  return cap;
}

}  // namespace cut
