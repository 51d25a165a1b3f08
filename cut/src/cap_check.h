#pragma once
// Private to cut/: does a cap triangle cross a surface triangle it touches? With exact predicates
// (CGAL), for the pairs that share a vertex or an edge, the way CGAL's self-intersection test treats
// neighbours: pairs sharing one vertex cross when an opposite edge of one meets the other triangle;
// pairs sharing an edge cross when they are coplanar and fold onto each other.

#include <cstdint>
#include <vector>

#include "engine/mesh.h"

namespace cut::detail {

// The pairs (index into cap, index into surface) of triangles that share a vertex and cross. tilted:
// per vertex, it may lie off the plane of the cut (an input vertex within rho of it); a pair of which
// neither triangle has such a vertex is not tested: the cap triangle then lies in the plane and the
// surface triangle on one side of it, meeting it on the border only. capIsNew, surfaceIsNew (one flag
// per triangle, or null for all ones): a pair of which neither triangle is new is not tested (it was,
// in an attempt before). twoThreads: a cap of 2048 triangles or more is checked in two halves, one on a
// thread of its own (false where the caller keeps the other core busy).
std::vector<std::pair<uint32_t, uint32_t>> crossingCapTriangles(const std::vector<engine::Vec3>& positions,
                                                                const std::vector<uint8_t>& tilted,
                                                                const std::vector<engine::Tri>& surface,
                                                                const std::vector<engine::Tri>& cap,
                                                                const std::vector<uint8_t>* capIsNew = nullptr,
                                                                const std::vector<uint8_t>* surfaceIsNew = nullptr,
                                                                bool twoThreads = true);

// Whether a triangle of cap crosses a triangle of surface that shares a vertex with it, tested as
// crossingCapTriangles tests them (tilted as there), for a few triangles: every pair is looked at, and
// nothing of positions' size is built.
bool anyCapTriangleCrosses(const std::vector<engine::Vec3>& positions, const std::vector<uint8_t>& tilted,
                           const std::vector<engine::Tri>& surface, const std::vector<engine::Tri>& cap);

}  // namespace cut::detail
