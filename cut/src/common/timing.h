#pragma once
// Private to cut/: the clock the cuts' timings_ms are read from.

#include <chrono>

namespace cut::detail {

// Milliseconds on the steady clock, for differences only.
inline double nowMs() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace cut::detail
