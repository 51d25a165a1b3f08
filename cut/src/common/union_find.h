#pragma once
// Private to cut/: disjoint sets over the ids [0, n), with path halving. Where two sets join, the caller
// says which root stays (unite keeps the smaller, attach the one given), since the cuts number groups
// and pieces by their roots.

#include <cstdint>
#include <numeric>
#include <utility>
#include <vector>

namespace cut::detail {

class UnionFind {
 public:
  explicit UnionFind(size_t n = 0) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0u); }
  // From given parents (each id's parent an id; roots point to themselves).
  explicit UnionFind(std::vector<uint32_t> parent) : parent_(std::move(parent)) {}
  size_t size() const { return parent_.size(); }
  uint32_t find(uint32_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  bool isRoot(uint32_t x) const { return parent_[x] == x; }
  // Joins the sets of a and b; the smaller root is the joined set's root, which is returned.
  uint32_t unite(uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a > b) std::swap(a, b);
    parent_[b] = a;
    return a;
  }
  // Makes root child a member of root's set (both must be roots, and differ).
  void attach(uint32_t child, uint32_t root) { parent_[child] = root; }
  // Every id's root, the sets left as they are.
  std::vector<uint32_t> roots() && {
    for (uint32_t x = 0; x < parent_.size(); ++x) parent_[x] = find(x);
    return std::move(parent_);
  }

 private:
  std::vector<uint32_t> parent_;
};

}  // namespace cut::detail
