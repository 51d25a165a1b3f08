#pragma once
// Private to the planar cut: a map from ids to ids that needs no clearing between uses.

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

// A map from ids below a bound to values that needs no clearing between uses: each entry carries the
// number of the use that wrote it. One per thread (thread_local), so a cut allocates and fills nothing
// of the input's size for it; it keeps 8 bytes per vertex of the largest mesh cut on that thread.
class IdMap {
 public:
  void begin(size_t bound) {
    if (slot_.size() < bound) slot_.resize(bound, Slot{});
    if (++current_ == 0) std::fill(slot_.begin(), slot_.end(), Slot{}), current_ = 1;
  }
  bool has(uint32_t id) const { return slot_[id].use == current_; }
  void prefetch(uint32_t id) const { __builtin_prefetch(&slot_[id]); }
  uint32_t get(uint32_t id) const { return slot_[id].value; }
  void set(uint32_t id, uint32_t value) { slot_[id] = {current_, value}; }

 private:
  struct Slot {
    uint32_t use = 0, value = 0;
  };
  std::vector<Slot> slot_;  // per id: the generation it was set in, and its value (one cache line, not two)
  uint32_t current_ = 0;
};

}  // namespace cut::plane
