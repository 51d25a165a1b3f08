// The only translation unit of cut/ that includes CGAL's 2D constrained triangulation headers.
#include "cdt2.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_face_base_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <unordered_map>

#include "flood_nesting.h"

namespace cut::common {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<uint32_t, Kernel>;
using Fbi = CGAL::Triangulation_face_base_with_info_2<int, Kernel>;
using Fb = CGAL::Constrained_triangulation_face_base_2<Kernel, Fbi>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
// No intersection tag: crossing constraints throw, and the caller refuses the input with its reason.
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::No_constraint_intersection_tag>;

}  // namespace

struct Cdt2::Impl {
  Cdt cdt;
  std::unordered_map<uint32_t, Cdt::Vertex_handle> handles;
};

Cdt2::Cdt2() : impl_(std::make_unique<Impl>()) {}
Cdt2::~Cdt2() = default;

bool Cdt2::insert(uint32_t id, double x, double y) {
  if (impl_->handles.count(id)) return true;
  Cdt& cdt = impl_->cdt;
  const size_t before = cdt.number_of_vertices();
  Cdt::Vertex_handle h = cdt.insert(Kernel::Point_2(x, y));
  if (cdt.number_of_vertices() == before) return false;
  h->info() = id;
  impl_->handles[id] = h;
  return true;
}

bool Cdt2::insertAll(const std::vector<std::array<double, 2>>& xy) {
  Cdt& cdt = impl_->cdt;
  std::vector<std::pair<Kernel::Point_2, uint32_t>> withInfo;
  withInfo.reserve(xy.size());
  for (uint32_t i = 0; i < xy.size(); ++i) withInfo.emplace_back(Kernel::Point_2(xy[i][0], xy[i][1]), i);
  const size_t before = cdt.number_of_vertices();
  cdt.insert(withInfo.begin(), withInfo.end());
  if (cdt.number_of_vertices() != before + xy.size()) return false;
  for (auto h = cdt.finite_vertices_begin(); h != cdt.finite_vertices_end(); ++h) impl_->handles[h->info()] = h;
  return true;
}

bool Cdt2::insertConstraint(uint32_t a, uint32_t b) {
  try {
    impl_->cdt.insert_constraint(impl_->handles.at(a), impl_->handles.at(b));
  } catch (const std::out_of_range&) {
    throw;
  } catch (const std::exception&) {  // CGAL's Intersection_of_constraints_exception
    return false;
  }
  return true;
}

bool Cdt2::isConstrainedEdge(uint32_t a, uint32_t b) const {
  Cdt::Face_handle f;
  int i = 0;
  const Cdt& cdt = impl_->cdt;
  return cdt.is_edge(impl_->handles.at(a), impl_->handles.at(b), f, i) && cdt.is_constrained({f, i});
}

std::vector<std::pair<std::array<uint32_t, 3>, int>> Cdt2::trianglesWithNesting() const {
  Cdt& cdt = impl_->cdt;
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info() = -1;
  floodNesting(
      std::vector<Cdt::Face_handle>{cdt.infinite_face()}, [](Cdt::Face_handle f) -> int& { return f->info(); },
      [&](Cdt::Face_handle f, const auto& visit) {
        for (int i = 0; i < 3; ++i) visit(f->neighbor(i), cdt.is_constrained({f, i}));
      });
  std::vector<std::pair<std::array<uint32_t, 3>, int>> out;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
    out.push_back({{f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()}, f->info()});
  return out;
}

}  // namespace cut::common
