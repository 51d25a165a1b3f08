// CGAL's Polygon_mesh_processing::clip, kept in this one translation unit.
#include "cut/reference_clip.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/clip.h>
#include <CGAL/Surface_mesh.h>

namespace cut {

engine::TriMesh clipWithCgal(const engine::TriMesh& mesh, const Plane& plane) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using SurfaceMesh = CGAL::Surface_mesh<K::Point_3>;
  SurfaceMesh sm;
  std::vector<SurfaceMesh::Vertex_index> v;
  v.reserve(mesh.nVertices());
  for (const engine::Vec3& p : mesh.positions) v.push_back(sm.add_vertex({p.x, p.y, p.z}));
  for (const engine::Tri& t : mesh.triangles)
    if (sm.add_face(v[t[0]], v[t[1]], v[t[2]]) == SurfaceMesh::null_face())
      throw CutError("CGAL's clip needs a manifold mesh");
  const K::Plane_3 p(K::Point_3(plane.point.x, plane.point.y, plane.point.z),
                     K::Vector_3(plane.normal.x, plane.normal.y, plane.normal.z));
  if (!CGAL::Polygon_mesh_processing::clip(sm, p, CGAL::parameters::clip_volume(true)) || !CGAL::is_closed(sm))
    throw CutError("CGAL's clip failed or left the part open");
  engine::TriMesh out;
  std::vector<uint32_t> index(sm.number_of_vertices() + sm.number_of_removed_vertices(), 0);
  for (SurfaceMesh::Vertex_index vi : sm.vertices()) {
    index[vi.idx()] = uint32_t(out.positions.size());
    const K::Point_3& q = sm.point(vi);
    out.positions.push_back({q.x(), q.y(), q.z()});
  }
  for (SurfaceMesh::Face_index f : sm.faces()) {
    engine::Tri t{};
    int i = 0;
    for (SurfaceMesh::Vertex_index vi : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      if (i == 3) throw CutError("CGAL's clip left a face that is not a triangle");
      t[i++] = index[vi.idx()];
    }
    out.triangles.push_back(t);
  }
  return out;
}

}  // namespace cut
