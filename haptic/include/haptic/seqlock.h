#pragma once
// Seqlocked<T>: one writer thread publishes a trivially copyable T and any thread reads a consistent
// copy, without a lock and without allocation. A sequence lock over atomic 64-bit words, so there is
// no data race in the C++ sense; a reader retries while a write is in progress (writes are short).
// Used between the servo thread (1 kHz) and the app (about 60 Hz) for poses, buttons and outputs.

#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace haptic {

template <class T>
class Seqlocked {
  static_assert(std::is_trivially_copyable_v<T>, "Seqlocked<T> copies T word by word");
  static constexpr size_t kWords = (sizeof(T) + 7) / 8;

 public:
  Seqlocked() { store(T{}); }
  explicit Seqlocked(const T& value) { store(value); }

  // One writer at a time (the owner of the value); never blocks.
  void store(const T& value) noexcept {
    uint64_t words[kWords] = {};
    std::memcpy(words, &value, sizeof(T));
    const uint64_t s = sequence_.load(std::memory_order_relaxed);
    sequence_.store(s + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    for (size_t i = 0; i < kWords; ++i) words_[i].store(words[i], std::memory_order_relaxed);
    sequence_.store(s + 2, std::memory_order_release);
  }

  // Any thread; spins only while a store is under way.
  T load() const noexcept {
    uint64_t words[kWords];
    for (;;) {
      const uint64_t s0 = sequence_.load(std::memory_order_acquire);
      if (s0 & 1u) continue;
      for (size_t i = 0; i < kWords; ++i) words[i] = words_[i].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (sequence_.load(std::memory_order_relaxed) == s0) break;
    }
    T value;
    std::memcpy(static_cast<void*>(&value), words, sizeof(T));
    return value;
  }

  // Grows by two with every store: a reader can tell whether anything changed.
  uint64_t sequence() const noexcept { return sequence_.load(std::memory_order_acquire); }

 private:
  std::atomic<uint64_t> sequence_{0};
  std::atomic<uint64_t> words_[kWords];
};

}  // namespace haptic
