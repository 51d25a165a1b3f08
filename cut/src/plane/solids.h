#pragma once
// Private to the planar cut: which solid a component belongs to, and whether a point is inside a mesh.

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <optional>
#include <string>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

#include "plane/section.h"

namespace cut::plane {


// The solid component c belongs to: a component facing outward (positive volume) is a solid of its
// own; a cavity (negative volume) belongs to the smallest solid whose bounding box holds it. O(#components).
uint32_t solidOfComponent(const CutTarget& target, uint32_t c);

// Whether p lies inside the closed mesh, by the parity of crossings of a skew ray through every
// triangle (O(#T); only used for the rare cavity pieces). Rays that pass within 1e-9 of an edge
// are discarded and another direction is tried.
bool insideByParity(const TriMesh& mesh, const Vec3& p);

}  // namespace cut::plane
