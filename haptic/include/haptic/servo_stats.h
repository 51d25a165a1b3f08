#pragma once
// ServoStats: deadline accounting of the 1 kHz servo loop, written by the servo thread and read by
// the app at any time, lock-free (relaxed atomics; one writer). The period error is |actual period -
// target period|, binned by microsecond up to kHistogramUs, so percentiles cost no allocation to
// record; summary() reads them out. The wake-up latency is how late the sleep before the spin ended
// (how long a spin must be to hide it); it stays empty in the busy-wait mode. The spin gap is the longest
// time between two clock reads of one spin: the thread was stalled although it held the CPU (interrupts,
// or the hypervisor giving this vCPU's time to someone else, which /proc/stat counts as steal).

#include <array>
#include <atomic>
#include <cstdint>

namespace haptic {

class ServoStats {
 public:
  static constexpr int kHistogramUs = 2000;  // errors of 2 ms or more land in the last bin

  // Servo thread. periodNs: measured time since the previous cycle start; targetNs: the set period.
  void recordPeriod(int64_t periodNs, int64_t targetNs) noexcept;
  void recordWake(int64_t lateNs) noexcept;        // servo thread: the sleep ended this late [ns]
  void recordSpinGap(int64_t gapNs) noexcept;      // servo thread: the longest stall within one spin [ns]
  void recordCompute(int64_t computeNs) noexcept;  // servo thread: time spent in one tick
  void countOverrun() noexcept { overruns_.fetch_add(1, std::memory_order_relaxed); }
  void countDeviceError() noexcept { deviceErrors_.fetch_add(1, std::memory_order_relaxed); }
  // Servo thread, once at start: SCHED_FIFO granted, the CPU it is pinned to (-1 none), memory locked.
  void setSetup(bool realtime, int cpu, bool memoryLocked) noexcept;
  void reset() noexcept;  // any thread (all atomics); a cycle recorded at that moment may count half

  struct Summary {
    uint64_t cycles = 0;
    uint64_t overruns = 0;      // ticks that ended after the next deadline
    uint64_t deviceErrors = 0;  // periods in which read() or write() did not answer Ok
    double periodErrorP50Us = 0, periodErrorP99Us = 0, periodErrorMaxUs = 0;  // [us]
    uint64_t wakes = 0;                                                       // sleeps measured
    double wakeLateP50Us = 0, wakeLateP99Us = 0, wakeLateMaxUs = 0;           // [us]
    double spinGapP99Us = 0, spinGapMaxUs = 0;   // [us] per tick, the longest stall while spinning
    double computeMeanUs = 0, computeMaxUs = 0;  // [us] per tick
    bool realtime = false;                       // SCHED_FIFO was granted
    int cpu = -1;                                // pinned to; -1 not pinned
    bool memoryLocked = false;                   // mlockall succeeded
  };
  Summary summary() const noexcept;

 private:
  // 1 us bins; the maximum kept exactly.
  struct Histogram {
    std::array<std::atomic<uint32_t>, kHistogramUs + 1> bins{};
    std::atomic<int64_t> maxNs{0};
    void record(int64_t ns) noexcept;
    void reset() noexcept;
    // count, p50, p99 (upper bin edges, conservative) and max [us]
    void read(uint64_t& count, double& p50, double& p99, double& max) const noexcept;
  };
  Histogram period_, wake_, spinGap_;
  std::atomic<uint64_t> overruns_{0}, deviceErrors_{0};
  std::atomic<int64_t> computeSumNs_{0}, computeMaxNs_{0}, computeCount_{0};
  std::atomic<bool> realtime_{false}, memoryLocked_{false};
  std::atomic<int> cpu_{-1};
};

}  // namespace haptic
