#pragma once
// Private to cut/: a hash map for the few thousand keys of one cut (section vertices, cap triangles,
// grid cells), filled once and read many times, where the node-based std::unordered_map costs more
// than the work around it. Open addressing with linear probing; no erase.

#include <cstdint>
#include <utility>
#include <vector>

namespace cut::detail {

inline uint64_t hashOf(uint64_t k) { return (k ^ (k >> 31)) * 0x9e3779b97f4a7c15ull; }

// Key: equality-comparable, with a hashOf(Key) found where FlatMap is used (uint64_t's is above).
template <class Key, class Value>
class FlatMap {
 public:
  // Empties the map and makes room for count keys; inserting more than count is a programmer error.
  void reset(size_t count) {
    size_t capacity = 16;
    while (capacity < 2 * count) capacity *= 2;
    slots_.assign(capacity, {});
    used_.assign(capacity, 0);
  }
  // Inserts key, or gives it the new value.
  void insert(const Key& key, const Value& value) {
    const size_t i = index(key);
    slots_[i] = {key, value};
    used_[i] = 1;
  }
  // The key's value, the given one inserted when the key is new; and whether it was.
  std::pair<Value*, bool> emplace(const Key& key, const Value& value) {
    const size_t i = index(key);
    const bool fresh = !used_[i];
    if (fresh) slots_[i] = {key, value}, used_[i] = 1;
    return {&slots_[i].second, fresh};
  }
  const Value* find(const Key& key) const {
    if (slots_.empty()) return nullptr;
    const size_t i = index(key);
    return used_[i] ? &slots_[i].second : nullptr;
  }

 private:
  size_t index(const Key& key) const {  // the key's slot, or the free slot where it would go
    const size_t mask = slots_.size() - 1;
    size_t i = (hashOf(key) >> 7) & mask;
    while (used_[i] && !(slots_[i].first == key)) i = (i + 1) & mask;
    return i;
  }
  std::vector<std::pair<Key, Value>> slots_;
  std::vector<uint8_t> used_;
};

}  // namespace cut::detail
