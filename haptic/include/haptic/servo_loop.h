#pragma once
// ServoLoop: runs a ServoClient on its own thread at kServoRateHz with absolute deadlines: it sleeps
// with clock_nanosleep(TIMER_ABSTIME) until spinUs before the deadline, then spins. It asks for
// SCHED_FIFO and goes on silently without it. Deadline accounting (period jitter, overruns, compute
// time) is in ServoStats, readable from any thread. A tick that ends past the next deadline is an
// overrun: the next tick is told (its force ramps to zero) and the missed deadlines are skipped.

#include <atomic>
#include <thread>

#include "haptic/servo_controller.h"
#include "haptic/servo_stats.h"

namespace haptic {

struct ServoLoopParams {
  double rateHz = kServoRateHz;
  double spinUs = 200.0;      // [us] spent spinning before each deadline: wake-ups from sleep come up to
                              // ~150 us late on these VMs (80 gave a p99 period error of 130-180 us)
  bool tryRealtime = true;    // ask for SCHED_FIFO
  int realtimePriority = 80;  // 1..99
  int cpu = -1;               // pin to this CPU when >= 0
};

class ServoLoop {
 public:
  explicit ServoLoop(ServoClient& client, ServoLoopParams params = {});
  ~ServoLoop();  // stops the thread
  ServoLoop(const ServoLoop&) = delete;
  ServoLoop& operator=(const ServoLoop&) = delete;

  void start();  // no-op when running
  void stop();   // returns when the thread has ended
  bool running() const { return running_.load(std::memory_order_acquire); }
  const ServoStats& stats() const { return stats_; }
  ServoStats& stats() { return stats_; }

 private:
  void run() noexcept;

  ServoClient& client_;
  ServoLoopParams params_;
  ServoStats stats_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace haptic
