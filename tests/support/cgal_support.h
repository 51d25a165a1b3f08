#pragma once
// CGAL as an independent referee in tests: our TriMesh as a CGAL Surface_mesh. Included only by the
// *_cgal_test.cpp files, so CGAL's headers compile in few translation units.

#include <gtest/gtest.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include "engine/mesh.h"

namespace test {

using CgalKernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalMesh = CGAL::Surface_mesh<CgalKernel::Point_3>;

inline CgalMesh toCgal(const engine::TriMesh& m) {
  CgalMesh sm;
  std::vector<CgalMesh::Vertex_index> v;
  v.reserve(m.nVertices());
  for (const engine::Vec3& p : m.positions) v.push_back(sm.add_vertex({p.x, p.y, p.z}));
  for (const engine::Tri& t : m.triangles) {
    const auto f = sm.add_face(v[t[0]], v[t[1]], v[t[2]]);
    EXPECT_NE(f, CgalMesh::null_face()) << "CGAL refused a face: the input is not a polygon mesh";
  }
  return sm;
}

}  // namespace test
