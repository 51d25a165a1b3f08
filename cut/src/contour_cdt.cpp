// The only translation unit of the contour cut that includes CGAL's 2D triangulation headers.
#include "contour_cdt.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_face_base_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <glm/geometric.hpp>
#include <string>
#include <unordered_map>

#include "engine/error.h"

namespace cut::detail {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<uint32_t, Kernel>;
using Fbi = CGAL::Triangulation_face_base_with_info_2<int, Kernel>;
using Fb = CGAL::Constrained_triangulation_face_base_2<Kernel, Fbi>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
// No intersection tag: crossing constraints throw; the contour crosses itself.
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::No_constraint_intersection_tag>;

}  // namespace

std::vector<engine::Tri> triangulateWithContour(const std::vector<engine::Vec3>& positions,
                                                const TriangleInsertion& in) {
  const engine::Vec3 &a = positions[in.corners[0]], &b = positions[in.corners[1]], &c = positions[in.corners[2]];
  const engine::Vec3 n = glm::normalize(glm::cross(b - a, c - a));
  const engine::Vec3 u = glm::normalize(b - a), v = glm::cross(n, u);  // u x v = n: ccw stays ccw
  Cdt cdt;
  std::unordered_map<uint32_t, Cdt::Vertex_handle> handles;
  auto handle = [&](uint32_t id) {
    auto it = handles.find(id);
    if (it != handles.end()) return it->second;
    const size_t before = cdt.number_of_vertices();
    const engine::Vec3 d = positions[id] - a;
    Cdt::Vertex_handle h = cdt.insert(Kernel::Point_2(glm::dot(d, u), glm::dot(d, v)));
    if (cdt.number_of_vertices() == before) {
      throw engine::GeometryError("two contour points coincide");
    }
    h->info() = id;
    return handles[id] = h;
  };
  try {
    for (int i = 0; i < 3; ++i) {
      uint32_t from = in.corners[i];
      for (uint32_t p : in.onEdge[i]) {
        cdt.insert_constraint(handle(from), handle(p));
        from = p;
      }
      cdt.insert_constraint(handle(from), handle(in.corners[(i + 1) % 3]));
    }
    for (uint32_t p : in.inside) handle(p);
    for (const auto& [p, q] : in.constraints) {
      if (p == q) continue;
      const Cdt::Vertex_handle hp = handle(p), hq = handle(q);
      Cdt::Face_handle f;
      int i = 0;
      if (cdt.is_edge(hp, hq, f, i) && cdt.is_constrained({f, i})) continue;  // along the border, or twice
      cdt.insert_constraint(hp, hq);
    }
  } catch (const engine::GeometryError&) {
    throw;
  } catch (const std::exception&) {  // CGAL's Intersection_of_constraints_exception
    throw engine::GeometryError("contour segments cross each other");
  }
  // Outside: the faces reached from the infinite face without crossing a constraint.
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info() = 0;
  std::vector<Cdt::Face_handle> stack{cdt.infinite_face()};
  cdt.infinite_face()->info() = 1;
  while (!stack.empty()) {
    Cdt::Face_handle f = stack.back();
    stack.pop_back();
    for (int i = 0; i < 3; ++i) {
      Cdt::Face_handle g = f->neighbor(i);
      if (g->info() != 0 || cdt.is_constrained({f, i})) continue;
      g->info() = 1;
      stack.push_back(g);
    }
  }
  std::vector<engine::Tri> out;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
    if (f->info() == 0) out.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
  return out;
}

}  // namespace cut::detail
