#include "haptic/servo_stats.h"

#include <algorithm>
#include <cstdlib>

namespace haptic {

void ServoStats::recordPeriod(int64_t periodNs, int64_t targetNs) noexcept {
  const int64_t error = std::llabs(periodNs - targetNs);
  const int64_t bin = std::min<int64_t>(error / 1000, kHistogramUs);
  histogram_[size_t(bin)].fetch_add(1, std::memory_order_relaxed);
  cycles_.fetch_add(1, std::memory_order_relaxed);
  if (error > maxErrorNs_.load(std::memory_order_relaxed)) maxErrorNs_.store(error, std::memory_order_relaxed);
}

void ServoStats::recordCompute(int64_t computeNs) noexcept {
  computeSumNs_.fetch_add(computeNs, std::memory_order_relaxed);
  computeCount_.fetch_add(1, std::memory_order_relaxed);
  if (computeNs > computeMaxNs_.load(std::memory_order_relaxed))
    computeMaxNs_.store(computeNs, std::memory_order_relaxed);
}

void ServoStats::reset() noexcept {
  for (auto& h : histogram_) h.store(0, std::memory_order_relaxed);
  cycles_ = 0, overruns_ = 0, deviceErrors_ = 0, maxErrorNs_ = 0, computeSumNs_ = 0, computeMaxNs_ = 0,
  computeCount_ = 0;
}

ServoStats::Summary ServoStats::summary() const noexcept {
  Summary s;
  s.overruns = overruns_.load(std::memory_order_relaxed);
  s.deviceErrors = deviceErrors_.load(std::memory_order_relaxed);
  s.realtime = realtime_.load(std::memory_order_relaxed);
  s.periodErrorMaxUs = double(maxErrorNs_.load(std::memory_order_relaxed)) / 1000.0;
  const int64_t n = computeCount_.load(std::memory_order_relaxed);
  s.computeMeanUs = n > 0 ? double(computeSumNs_.load(std::memory_order_relaxed)) / double(n) / 1000.0 : 0.0;
  s.computeMaxUs = double(computeMaxNs_.load(std::memory_order_relaxed)) / 1000.0;
  uint64_t counts[kHistogramUs + 1];
  uint64_t total = 0;
  for (int i = 0; i <= kHistogramUs; ++i) total += counts[i] = histogram_[size_t(i)].load(std::memory_order_relaxed);
  s.cycles = total;
  if (total == 0) return s;
  // A bin i holds errors in [i, i + 1) us; report its upper edge (conservative).
  auto percentile = [&](double q) {
    const uint64_t rank = uint64_t(q * double(total - 1)) + 1;
    uint64_t seen = 0;
    for (int i = 0; i <= kHistogramUs; ++i)
      if ((seen += counts[i]) >= rank) return double(i + 1);
    return double(kHistogramUs + 1);
  };
  s.periodErrorP50Us = percentile(0.50);
  s.periodErrorP99Us = percentile(0.99);
  return s;
}

}  // namespace haptic
