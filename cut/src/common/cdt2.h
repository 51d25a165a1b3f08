#pragma once
// A 2D constrained Delaunay triangulation through CGAL (exact predicates), for both cuts: the planar
// cut's cap (a section's border loops, with holes) and the contour cut's insertion (one triangle with
// the contour's points and segments). Points are named by the caller's ids; crossing constraints are
// refused. CGAL stays in cdt2.cpp.

#include <array>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace cut::common {

class Cdt2 {
 public:
  Cdt2();
  ~Cdt2();
  Cdt2(const Cdt2&) = delete;
  Cdt2& operator=(const Cdt2&) = delete;

  // Inserts point (x, y) named id (an id inserted before is not inserted again). False when the point
  // coincides with one already there.
  bool insert(uint32_t id, double x, double y);
  // Inserts points xy[i] named i, in bulk (CGAL sorts them along a space-filling curve first). False
  // when two coincide.
  bool insertAll(const std::vector<std::array<double, 2>>& xy);
  // Makes the segment between points a and b an edge. False when it crosses a constraint already there
  // (the triangulation is then left unusable).
  bool insertConstraint(uint32_t a, uint32_t b);
  // Whether a b is already an edge and a constrained one.
  bool isConstrainedEdge(uint32_t a, uint32_t b) const;
  // The finite triangles (ids, counter-clockwise) with their nesting level: the number of constraints
  // crossed from the outside (the infinite face); odd levels are inside a set of closed border loops.
  std::vector<std::pair<std::array<uint32_t, 3>, int>> trianglesWithNesting() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cut::common
