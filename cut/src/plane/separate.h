#pragma once
// Private to the planar cut: the separation into pieces by simultaneous breadth-first searches.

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

#include "engine/mesh_topology.h"
#include "common/union_find.h"
#include "plane/section.h"

namespace cut::plane {

// Who took each triangle and each patch when the searches ended; shared by the pieces compacted
// from it (the largest piece keeps it until it is asked for).
struct Ownership {
  std::shared_ptr<const CutTarget::Patches> patches;
  std::vector<uint32_t> nearBase;    // per patch with a section triangle in it: where its triangles' owners
                                     // start in owner; kFree for the others
  std::vector<uint32_t> owner;       // per triangle of those patches: the search that took it, kFree or kNear
  std::vector<uint32_t> patchOwner;  // per other patch: the search that took it whole, kFree, kNear or kKept
  bool whole(uint32_t patch) const { return nearBase[patch] == kNone; }
  uint32_t& triangleOwner(uint32_t t) { return triangleOwner(patches->of[t], t); }
  uint32_t& triangleOwner(uint32_t patch, uint32_t t) { return owner[nearBase[patch] + patches->index[t]]; }
  uint32_t of(uint32_t t) const {
    const uint32_t q = patches->of[t];
    return whole(q) ? patchOwner[q] : owner[nearBase[q] + patches->index[t]];
  }
  static constexpr uint32_t kNone = 0xffffffffu;
};

// Section 3.3.6's simultaneous breadth-first searches, one per group of section elements, over the
// triangles away from the plane; searches that meet are one piece and merge. A search ends when its
// queue is empty; they stop when at most one is still running, which is the largest piece: its
// triangles are whatever no finished search took. So the work follows every piece but the largest.
// They take the target's patches that no section triangle is in as a whole (cells nt + patch) and the
// triangles of the others one by one (cells below nt).
class Floods {
 public:
  static constexpr uint32_t kFree = 0xffffffffu, kNear = 0xfffffffeu;
  // own: who has each triangle and patch so far (the section's triangles kNear, and the patches no
  // search may take); the searches write theirs into it.
  Floods(const engine::MeshAdjacency& adjacency, Ownership& own, uint32_t count)
      : adjacency_(adjacency),
        patches_(*own.patches),
        own_(own),
        nt_(uint32_t(patches_.of.size())),
        root_(count),
        queue_(count),
        head_(count, 0),
        taken_(count),
        count_(count, 0) {
  }
  uint32_t find(uint32_t f) { return root_.find(f); }
  // Search f starts at (or meets another search at) triangle t.
  void seed(uint32_t f, uint32_t t) {
    f = find(f);
    seeded_ += reach(f, t);
  }
  bool running(uint32_t f) { return live(f); }  // f is a search that has not ended or merged
  // Searches f and g (any two) are one from now on, as when they meet.
  void join(uint32_t f, uint32_t g) {
    f = find(f), g = find(g);
    if (f != g) merge(f, g);
  }
  // Runs the searches in turns, on this thread, until at most one is still running: returns that
  // one (the largest piece's), or kFree. (Both sides in one round-robin: the work is then at most
  // twice what the finished searches took, whatever the scheduler does; with the patches taken whole
  // it is cheap enough that a thread per side would gain nothing.)
  uint32_t run() {
    std::vector<uint32_t> running;
    for (uint32_t f = 0; f < root_.size(); ++f)
      if (live(f)) running.push_back(f);
    while (running.size() > 1) {
      for (uint32_t& f : running) {
        if (f == kFree || !live(f)) {  // merged, or ended (listed twice)
          f = kFree;
          continue;
        }
        for (size_t spent = 0; spent < kTurn && head_[f] < queue_[f].size();) spent += step(f);
        if (head_[f] == queue_[f].size()) f = kFree;
      }
      std::erase(running, kFree);
      std::sort(running.begin(), running.end());
      running.erase(std::unique(running.begin(), running.end()), running.end());
    }
    return running.size() == 1 ? running[0] : kFree;
  }
  // The same by class (classOf, per search; searches that meet must be of one class): the classes
  // take turns, each one search at a time, until at most one class still runs, or until stop turns
  // true (seen between turns). ended(f) is called with each search f (a root) as it ends, its cells
  // final. So the work is the old one with a class for a piece, however many searches a class has.
  template <class Ended>
  void runByClass(const std::vector<uint32_t>& classOf, const std::atomic<bool>& stop, const Ended& ended) {
    struct Class {
      std::vector<uint32_t> searches;
      size_t next = 0;  // searches before it have ended or merged
    };
    std::map<uint32_t, Class> classes;
    for (uint32_t f = 0; f < root_.size(); ++f)
      if (live(f)) classes[classOf[f]].searches.push_back(f);
    auto current = [&](Class& c) {  // the class's next live search, or kFree
      for (; c.next < c.searches.size(); ++c.next)
        if (live(c.searches[c.next])) return c.searches[c.next];
      return kFree;
    };
    for (;;) {
      size_t running = 0;
      for (auto& [id, c] : classes) running += current(c) != kFree;
      if (running <= 1 || stop.load(std::memory_order_relaxed)) return;
      for (auto& [id, c] : classes) {
        size_t spent = 0;
        for (uint32_t f = current(c); f != kFree && spent < kTurn; f = current(c)) {
          while (spent < kTurn && head_[f] < queue_[f].size()) spent += step(f);  // f: the one it merged into
          if (head_[f] == queue_[f].size()) ended(f);
        }
      }
    }
  }
  // Every cell search f (a root) took, when it has finished: wholePatch(patch) or triangle(t).
  template <class PatchVisitor, class TriangleVisitor>
  void forEachCell(uint32_t f, const PatchVisitor& wholePatch, const TriangleVisitor& triangle) const {
    auto cell = [&](uint32_t c) { c < nt_ ? triangle(c) : wholePatch(c - nt_); };
    for (uint32_t c : queue_[f]) cell(c);
    for (const std::vector<uint32_t>& part : taken_[f])
      for (uint32_t c : part) cell(c);
  }
  // Every triangle search f (a root) took, when it has finished.
  template <class Visitor>
  void forEachTaken(uint32_t f, const Visitor& visit) const {
    forEachCell(
        f,
        [&](uint32_t p) {
          for (uint32_t k = patches_.begin[p]; k < patches_.begin[p + 1]; ++k) visit(patches_.triangles[k]);
        },
        visit);
  }
  size_t searched() const { return seeded_ + searched_; }  // triangles taken by all searches
  size_t size(uint32_t f) const { return count_[f]; }      // triangles search f (a root) took

 private:
  static constexpr size_t kTurn = 256;  // triangles per search and turn (the last cell of a turn may add
                                        // its patch's neighbours whole)
  bool live(uint32_t f) { return find(f) == f && head_[f] < queue_[f].size(); }
  // Search f takes its next cell's neighbours; f becomes the search it merged into, if it did. Returns
  // the triangles taken.
  size_t step(uint32_t& f) {
    const uint32_t c = queue_[f][head_[f]++];
    size_t taken = 0;
    if (c < nt_) {
      for (uint32_t i = 0; i < 3; ++i) {
        const uint32_t o = adjacency_.opposite(3 * c + i);
        if (o < engine::kNonManifold) taken += reach(f, engine::triangleOf(o));
      }
    } else {
      // A neighbour patch away from the plane is taken whole at once; in the others, the triangles
      // next to this patch one by one.
      const uint32_t p = c - nt_;
      for (uint32_t k = patches_.neighbourBegin[p]; k < patches_.neighbourBegin[p + 1]; ++k) {
        const uint32_t q = patches_.neighbour[k];
        if (own_.whole(q)) {  // its patch is known: no triangle of it need be read
          taken += take(f, own_.patchOwner[q], nt_ + q, patches_.size(q));
          continue;
        }
        for (uint32_t b = patches_.runBegin[k]; b < patches_.runBegin[k + 1]; ++b)
          taken += reach(f, patches_.boundary[b]);
      }
    }
    searched_ += taken;
    return taken;
  }
  // Search f reaches triangle u: takes it (or its patch, when no section triangle is in it) if free,
  // or merges with the search that has it. Returns the triangles taken.
  uint32_t reach(uint32_t& f, uint32_t u) {
    const uint32_t q = patches_.of[u];
    if (own_.whole(q)) return take(f, own_.patchOwner[q], nt_ + q, patches_.size(q));
    return take(f, own_.triangleOwner(q, u), u, 1);
  }
  // Search f reaches a cell of n triangles whose owner is w: takes it if free, or merges with the
  // search that has it. Returns the triangles taken.
  uint32_t take(uint32_t& f, uint32_t& w, uint32_t cell, uint32_t n) {
    if (w == kFree) {
      w = f;
      queue_[f].push_back(cell);
      count_[f] += n;
      return n;
    }
    if (w != kNear && w != f && find(w) != f) f = merge(f, find(w));
    return 0;
  }
  // One search of two that met: the one with the longer queue goes on, with the other's pending cells.
  uint32_t merge(uint32_t a, uint32_t b) {
    if (a == b) return a;
    if (queue_[a].size() < queue_[b].size()) std::swap(a, b);
    root_.attach(b, a);
    count_[a] += count_[b];
    queue_[a].insert(queue_[a].end(), queue_[b].begin() + long(head_[b]), queue_[b].end());
    queue_[b].resize(head_[b]);
    taken_[a].push_back(std::move(queue_[b]));
    for (std::vector<uint32_t>& part : taken_[b]) taken_[a].push_back(std::move(part));
    queue_[b] = {};
    taken_[b] = {};
    return a;
  }
  const engine::MeshAdjacency& adjacency_;
  const CutTarget::Patches& patches_;
  Ownership& own_;
  uint32_t nt_;
  detail::UnionFind root_;  // searches that met are one
  std::vector<std::vector<uint32_t>> queue_;  // cells taken, in order; pending from head_
  std::vector<size_t> head_;
  std::vector<std::vector<std::vector<uint32_t>>> taken_;  // cells of searches merged into this one
  std::vector<size_t> count_;                              // triangles taken
  size_t seeded_ = 0, searched_ = 0;
};

}  // namespace cut::plane
