// The only translation unit of cut/ that includes CGAL's 3D alpha wrapping (heavy: Delaunay 3 + AABB tree).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/alpha_wrap_3.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "cut/mesh_check.h"
#include "cut/mesh_repair.h"
#include "engine/error.h"

namespace cut {

engine::TriMesh alphaWrap(const engine::TriMesh& mesh, double alpha, double offset) {
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Point = Kernel::Point_3;
  if (!(alpha > 0) || !(offset > 0) || !std::isfinite(alpha) || !std::isfinite(offset))
    throw engine::GeometryError("wrapping needs a positive alpha and offset (mm)");
  std::vector<Point> points;
  points.reserve(mesh.nVertices());
  for (const engine::Vec3& p : mesh.positions) points.emplace_back(p.x, p.y, p.z);
  std::vector<std::array<size_t, 3>> faces;
  faces.reserve(mesh.nTriangles());
  for (const engine::Tri& t : mesh.triangles)
    if (!isDegenerateTriangle(mesh, t)) faces.push_back({t[0], t[1], t[2]});
  if (faces.empty()) throw engine::GeometryError("nothing to wrap: the mesh has no triangle with an area");
  CGAL::Surface_mesh<Point> wrap;
  try {
    CGAL::alpha_wrap_3(points, faces, alpha, offset, wrap);
  } catch (const std::exception& e) {
    throw engine::GeometryError(std::string("alpha wrapping failed: ") + e.what());
  }
  engine::TriMesh out;
  std::vector<uint32_t> index(wrap.number_of_vertices() + wrap.number_of_removed_vertices(), 0);
  for (auto v : wrap.vertices()) {
    index[v.idx()] = uint32_t(out.positions.size());
    const Point& p = wrap.point(v);
    out.positions.push_back({p.x(), p.y(), p.z()});
  }
  for (auto f : wrap.faces()) {
    engine::Tri t{};
    int i = 0;
    for (auto v : CGAL::vertices_around_face(wrap.halfedge(f), wrap)) {
      if (i == 3) throw engine::GeometryError("alpha wrapping gave a face that is not a triangle");
      t[i++] = index[v.idx()];
    }
    if (i != 3) throw engine::GeometryError("alpha wrapping gave a face that is not a triangle");
    out.triangles.push_back(t);
  }
  return out;
}

}  // namespace cut
