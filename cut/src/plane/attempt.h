#pragma once
// Private to the planar cut: one attempt at the cut of the section (section 3.2's label, split, border and
// cap).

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

#include "cut/section_cap.h"
#include "plane/near_input.h"
#include "plane/section.h"

namespace cut::plane {

// One attempt at the cut of the section. Vertices in released (local ids) are not snapped to the
// plane even within rho. When the cap would cross the surface next to it where no flip of cap edges
// holds it off (flipCapOffSurface), or the projected border folds within rho (crossing edges with a
// vertex off the plane), returns nothing and fills
// retry with the vertices to release, and sets leftAsItWas when a crossing pair has none of them (the
// next attempt must then test every pair). capper keeps the last attempt's cap; changed (null: all)
// marks the local input vertices whose triangles may differ from the last attempt's, so that only pairs
// with a cap or surface triangle that changed are tested again. restarts: how often this attempt began again
// with lone flat triangles moved to the other side (once at most).
std::optional<SectionCut> attempt(Section& s, const CutTarget& target, const InputVerticesNear& inputNear,
                                  const Vec3& n, double rho, bool capped, const std::vector<uint8_t>& released,
                                  size_t nReleased, bool releaseAll, SectionCapper& capper,
                                  const std::vector<uint8_t>* changed, std::vector<uint32_t>& retry, bool& leftAsItWas,
                                  PlaneCutReport& report, std::map<std::string, double>& timings, int restarts = 0);

}  // namespace cut::plane
