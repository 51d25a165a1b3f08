#include "haptic/servo_stats.h"

#include <algorithm>
#include <cstdlib>

namespace haptic {

void ServoStats::Histogram::record(int64_t ns) noexcept {
  if (ns < 0) ns = 0;
  const int64_t bin = std::min<int64_t>(ns / 1000, kHistogramUs);
  bins[size_t(bin)].fetch_add(1, std::memory_order_relaxed);
  if (ns > maxNs.load(std::memory_order_relaxed)) maxNs.store(ns, std::memory_order_relaxed);
}

void ServoStats::Histogram::reset() noexcept {
  for (auto& b : bins) b.store(0, std::memory_order_relaxed);
  maxNs.store(0, std::memory_order_relaxed);
}

void ServoStats::Histogram::read(uint64_t& count, double& p50, double& p99, double& max) const noexcept {
  uint64_t counts[kHistogramUs + 1];
  uint64_t total = 0;
  for (int i = 0; i <= kHistogramUs; ++i) total += counts[i] = bins[size_t(i)].load(std::memory_order_relaxed);
  count = total;
  max = double(maxNs.load(std::memory_order_relaxed)) / 1000.0;
  p50 = p99 = 0.0;
  if (total == 0) return;
  // A bin i holds values in [i, i + 1) us; report its upper edge (conservative).
  auto percentile = [&](double q) {
    const uint64_t rank = uint64_t(q * double(total - 1)) + 1;
    uint64_t seen = 0;
    for (int i = 0; i <= kHistogramUs; ++i)
      if ((seen += counts[i]) >= rank) return double(i + 1);
    return double(kHistogramUs + 1);
  };
  p50 = percentile(0.50);
  p99 = percentile(0.99);
}

void ServoStats::recordPeriod(int64_t periodNs, int64_t targetNs) noexcept {
  period_.record(std::llabs(periodNs - targetNs));
}

void ServoStats::recordWake(int64_t lateNs) noexcept { wake_.record(lateNs); }

void ServoStats::recordSpinGap(int64_t gapNs) noexcept { spinGap_.record(gapNs); }

void ServoStats::recordCompute(int64_t computeNs) noexcept {
  computeSumNs_.fetch_add(computeNs, std::memory_order_relaxed);
  computeCount_.fetch_add(1, std::memory_order_relaxed);
  if (computeNs > computeMaxNs_.load(std::memory_order_relaxed))
    computeMaxNs_.store(computeNs, std::memory_order_relaxed);
}

void ServoStats::setSetup(bool realtime, int cpu, bool memoryLocked) noexcept {
  realtime_.store(realtime, std::memory_order_relaxed);
  cpu_.store(cpu, std::memory_order_relaxed);
  memoryLocked_.store(memoryLocked, std::memory_order_relaxed);
}

void ServoStats::reset() noexcept {
  period_.reset();
  wake_.reset();
  spinGap_.reset();
  overruns_ = 0, deviceErrors_ = 0, computeSumNs_ = 0, computeMaxNs_ = 0, computeCount_ = 0;
}

ServoStats::Summary ServoStats::summary() const noexcept {
  Summary s;
  s.overruns = overruns_.load(std::memory_order_relaxed);
  s.deviceErrors = deviceErrors_.load(std::memory_order_relaxed);
  s.realtime = realtime_.load(std::memory_order_relaxed);
  s.cpu = cpu_.load(std::memory_order_relaxed);
  s.memoryLocked = memoryLocked_.load(std::memory_order_relaxed);
  const int64_t n = computeCount_.load(std::memory_order_relaxed);
  s.computeMeanUs = n > 0 ? double(computeSumNs_.load(std::memory_order_relaxed)) / double(n) / 1000.0 : 0.0;
  s.computeMaxUs = double(computeMaxNs_.load(std::memory_order_relaxed)) / 1000.0;
  period_.read(s.cycles, s.periodErrorP50Us, s.periodErrorP99Us, s.periodErrorMaxUs);
  wake_.read(s.wakes, s.wakeLateP50Us, s.wakeLateP99Us, s.wakeLateMaxUs);
  uint64_t spins = 0;
  double spinGapP50Us = 0.0;
  spinGap_.read(spins, spinGapP50Us, s.spinGapP99Us, s.spinGapMaxUs);
  return s;
}

}  // namespace haptic
