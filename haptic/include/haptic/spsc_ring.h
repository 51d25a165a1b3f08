#pragma once
// SpscRing<T>: a bounded single-producer single-consumer queue, lock-free, allocated once at
// construction. The servo thread pushes (blade path points, retired snapshots) and another thread
// pops; push() never blocks nor allocates and returns false when the ring is full.

#include <atomic>
#include <cstddef>
#include <memory>
#include <utility>

namespace haptic {

template <class T>
class SpscRing {
 public:
  // capacity is rounded up to a power of two (at least 2).
  explicit SpscRing(size_t capacity) {
    size_t n = 2;
    while (n < capacity) n *= 2;
    slots_ = std::make_unique<T[]>(n);
    mask_ = n - 1;
  }

  bool push(T value) noexcept {
    const size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) > mask_) return false;
    slots_[head & mask_] = std::move(value);
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  bool pop(T& out) noexcept {
    const size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = std::move(slots_[tail & mask_]);
    slots_[tail & mask_] = T{};
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  size_t size() const noexcept { return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire); }
  size_t capacity() const noexcept { return mask_ + 1; }

 private:
  std::unique_ptr<T[]> slots_;
  size_t mask_ = 1;
  std::atomic<size_t> head_{0};
  std::atomic<size_t> tail_{0};
};

}  // namespace haptic
