#pragma once
// ServoStats: deadline accounting of the 1 kHz servo loop, written by the servo thread and read by
// the app at any time, lock-free (relaxed atomics; one writer). The period error is |actual period -
// target period|, binned by microsecond up to kHistogramUs, so percentiles cost no allocation to
// record; summary() reads them out.

#include <array>
#include <atomic>
#include <cstdint>

namespace haptic {

class ServoStats {
 public:
  static constexpr int kHistogramUs = 2000;  // errors of 2 ms or more land in the last bin

  // Servo thread. periodNs: measured time since the previous cycle start; targetNs: the set period.
  void recordPeriod(int64_t periodNs, int64_t targetNs) noexcept;
  void recordCompute(int64_t computeNs) noexcept;  // servo thread: time spent in one tick
  void countOverrun() noexcept { overruns_.fetch_add(1, std::memory_order_relaxed); }
  void countDeviceError() noexcept { deviceErrors_.fetch_add(1, std::memory_order_relaxed); }
  void setRealtime(bool on) noexcept { realtime_.store(on, std::memory_order_relaxed); }
  void reset() noexcept;  // any thread (all atomics); a cycle recorded at that moment may count half

  struct Summary {
    uint64_t cycles = 0;
    uint64_t overruns = 0;      // ticks that ended after the next deadline
    uint64_t deviceErrors = 0;  // periods in which read() or write() did not answer Ok
    double periodErrorP50Us = 0, periodErrorP99Us = 0, periodErrorMaxUs = 0;  // [us]
    double computeMeanUs = 0, computeMaxUs = 0;                               // [us] per tick
    bool realtime = false;                                                    // SCHED_FIFO was granted
  };
  Summary summary() const noexcept;

 private:
  std::array<std::atomic<uint32_t>, kHistogramUs + 1> histogram_{};
  std::atomic<uint64_t> cycles_{0}, overruns_{0}, deviceErrors_{0};
  std::atomic<int64_t> maxErrorNs_{0}, computeSumNs_{0}, computeMaxNs_{0}, computeCount_{0};
  std::atomic<bool> realtime_{false};
};

}  // namespace haptic
