// Tests cut/src/section_cap.cpp against CGAL's constrained Delaunay triangulation as a referee: where
// every border edge is a Delaunay edge the cap comes from our own triangulation, which must then be
// the one CGAL builds (but for the diagonal where four points lie on one circle).
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_face_base_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <set>

#include "cut/section_cap.h"
#include "engine/default_data.h"
#include "test_support.h"

using namespace engine;

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<uint32_t, Kernel>;
using Fbi = CGAL::Triangulation_face_base_with_info_2<int, Kernel>;
using Fb = CGAL::Constrained_triangulation_face_base_2<Kernel, Fbi>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, CGAL::Triangulation_data_structure_2<Vb, Fb>>;
using Triangle = std::array<uint32_t, 3>;  // sorted vertex ids

Triangle sorted(uint32_t a, uint32_t b, uint32_t c) {
  Triangle t{a, b, c};
  std::sort(t.begin(), t.end());
  return t;
}

// CGAL's cap of a section in the plane z = const: the faces an odd number of constraints away from
// the infinite face.
std::set<Triangle> cgalCap(const test::Section& s) {
  Cdt cdt;
  std::vector<Cdt::Vertex_handle> handle(s.positions.size());
  for (const auto& [a, b] : s.border)
    for (uint32_t v : {a, b})
      if (handle[v] == Cdt::Vertex_handle()) {
        handle[v] = cdt.insert({s.positions[v].x, s.positions[v].y});
        handle[v]->info() = v;
      }
  for (const auto& [a, b] : s.border) cdt.insert_constraint(handle[a], handle[b]);
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info() = -1;
  std::vector<Cdt::Face_handle> level{cdt.infinite_face()}, next;
  for (int depth = 0; !level.empty(); ++depth, level.swap(next), next.clear())
    for (Cdt::Face_handle start : level) {
      if (start->info() != -1) continue;
      std::vector<Cdt::Face_handle> stack{start};
      start->info() = depth;
      while (!stack.empty()) {
        const Cdt::Face_handle f = stack.back();
        stack.pop_back();
        for (int i = 0; i < 3; ++i) {
          const Cdt::Face_handle g = f->neighbor(i);
          if (g->info() != -1) continue;
          if (cdt.is_constrained({f, i})) {
            next.push_back(g);
          } else {
            g->info() = depth;
            stack.push_back(g);
          }
        }
      }
    }
  std::set<Triangle> cap;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
    if (f->info() % 2 == 1) cap.insert(sorted(f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()));
  return cap;
}

bool cocircularWithAnother(const test::Section& s, const Triangle& t) {
  auto at = [&](uint32_t v) { return Kernel::Point_2(s.positions[v].x, s.positions[v].y); };
  for (const auto& [a, b] : s.border)
    for (uint32_t d : {a, b})
      if (d != t[0] && d != t[1] && d != t[2] && at(d) != at(t[0]) && at(d) != at(t[1]) && at(d) != at(t[2]) &&
          CGAL::side_of_bounded_circle(at(t[0]), at(t[1]), at(t[2]), at(d)) == CGAL::ON_BOUNDARY)
        return true;
  return false;
}

}  // namespace

// The skull's sections at five heights (one to several loops: vault, orbits, skull base): our cap
// against CGAL's, triangle for triangle.
TEST(SectionCapCgal, TheCapIsCgalsConstrainedDelaunayTriangulation) {
  const TriMesh skull = defaultSkullMesh();
  const Aabb box = skull.bounds();
  for (double fraction : {0.2, 0.35, 0.5, 0.71, 0.9}) {
    const test::Section s = test::sectionOf(skull, box.lo.z + fraction * box.size().z);
    ASSERT_GT(s.border.size(), 50u);
    std::set<Triangle> ours;
    for (const Tri& t : cut::capSection(s.positions, s.border, Vec3(0, 0, 1))) ours.insert(sorted(t[0], t[1], t[2]));
    const std::set<Triangle> cgal = cgalCap(s);
    EXPECT_EQ(ours.size(), cgal.size()) << "at " << fraction;
    size_t ties = 0;
    for (const Triangle& t : ours) {
      if (cgal.count(t)) continue;
      EXPECT_TRUE(cocircularWithAnother(s, t)) << "at " << fraction << ": " << t[0] << " " << t[1] << " " << t[2];
      ++ties;
    }
    // why: ties need four section points on one circle, which only the voxel grid's rectangles give
    EXPECT_LT(ties, ours.size() / 50) << "at " << fraction;
    std::printf("z at %.2f of the box: %zu border edges, %zu cap triangles, %zu on a tie\n", fraction, s.border.size(),
                ours.size(), ties);
  }
}
