#pragma once
// Private to the planar cut, not the paper's: the vertices within rho of the plane cut as above or below.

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

// The section's vertices within rho of the plane (and off it) that every attempt cuts as what they are,
// above or below, instead of as on the plane: each edge of theirs that crosses the plane meets it at
// least rho from the corners of both its triangles, so that splitting it there puts no new vertex within
// rho of an input one (which is why the paper takes the vertices within rho as on the plane, section
// 3.2). The border then runs through points exactly on the plane, and tilts no cap triangle, wherever
// the surface allows. Per local input vertex.
std::vector<uint8_t> cleanVertices(const Section& s, double rho);

}  // namespace cut::plane
