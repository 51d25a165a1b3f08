#pragma once
// ServoLoop: runs a ServoClient on its own thread at kServoRateHz with absolute deadlines. By default it
// sleeps with clock_nanosleep(TIMER_ABSTIME) until spinUs before the deadline, then spins (Wait::
// SleepThenSpin); Wait::BusyWait never sleeps (as CHAI3D and OpenHaptics run their servo threads);
// Wait::Sleep never spins (a device without force, servoParamsFor()). It
// asks for SCHED_FIFO and goes on silently without it, optionally pinned to one CPU. Deadline accounting
// (period jitter, wake-up latency, overruns, compute time) is in ServoStats, readable from any thread. A
// tick that ends past the next deadline is an overrun: the next tick is told (its force ramps to zero)
// and the missed deadlines are skipped. docs/haptics.md has the measurements behind the defaults.

#include <atomic>
#include <thread>

#include "haptic/servo_controller.h"
#include "haptic/servo_stats.h"

namespace haptic {

struct ServoLoopParams {
  enum class Wait {
    SleepThenSpin,  // sleep to spinUs before the deadline, then spin: leaves the CPU to others meanwhile
    BusyWait,       // spin the whole period: no wake-up latency, but one CPU at 100 % under SCHED_FIFO, and
                    // the kernel's fair server then stops the thread ~50 ms a second for the starved
                    // normal threads of that CPU (measured: max period error 53 ms, 2-7 overruns in 3 s)
    Sleep,          // sleep to the deadline, never spin: ticks start 20-700 us late, which a device that
                    // renders no force (the mouse proxy) does not feel; the CPU is free between ticks
  };
  double rateHz = kServoRateHz;
  Wait wait = Wait::SleepThenSpin;
  double spinUs = 600.0;      // [us] spun before each deadline: the sleep's wake-up comes 20-50 us late
                              // typically, 60-180 us at the 99th percentile, and in bursts of a few seconds
                              // (load 5, PREEMPT_NONE guest, host steal) 300-700 us at p99. Of 40 runs at
                              // 600 none had a p99 period error over 22 us; of 35 at 300, three 108-150 us.
                              // The cost: the thread holds its CPU ~75 % of the time (spin + tick)
  double phaseUs = 500.0;     // [us] deadlines at whole milliseconds of CLOCK_MONOTONIC plus this (< 0: at
                              // start + k periods). The kernel's tick fires at multiples of its period
                              // (tick-sched aligns it; 4 ms here, HZ 250; all CPUs at once), and a deadline
                              // on a tick waits for its handler: a p99 period error of 60-86 us. Half a
                              // millisecond off, a tick falls in the spin or the sleep, never on a deadline
  bool tryRealtime = true;    // ask for SCHED_FIFO
  int realtimePriority = 80;  // 1..99; above the kernel's threaded IRQ handlers (50)
  int cpu = -1;               // pin to this CPU when >= 0 (ignored when the CPU is not ours)
  bool timerSlack1ns = true;  // prctl(PR_SET_TIMERSLACK, 1) on the servo thread: without SCHED_FIFO the
                              // default 50 us slack would add to every wake-up (SCHED_FIFO has none)
  bool lockMemory = false;    // mlockall(MCL_CURRENT | MCL_FUTURE) at start: the whole process, so off by
                              // default (no page faults were seen on the servo path: no measured gain)
};

// The settings the servo benchmark measured best on this kind of machine, used by the workbench and by
// `skullcut bench haptics`: SleepThenSpin, spinUs 600, phaseUs 500, SCHED_FIFO 80, pinned to the last
// CPU when there are two or more (unpinned, the median p99 was 12-109 us). Not for the servo thread.
ServoLoopParams recommendedServoParams();

// The settings for a device: recommendedServoParams() when it renders force (DeviceInfo::maxForce > 0),
// the 1 kHz deadline kept by spinning; otherwise Wait::Sleep at kSleepingServoRateHz, unpinned (SCHED_FIFO
// still asked for: a thread that sleeps costs the others nothing, and it wakes on time): the forces are
// still computed for the app to show, and the thread holds no CPU between ticks.
constexpr double kSleepingServoRateHz = 250.0;
ServoLoopParams servoParamsFor(const DeviceInfo& device);
const char* toString(ServoLoopParams::Wait wait);  // "sleep then spin", "busy wait", "sleep"

// Pins the calling thread to the CPUs it may use other than cpu (the servo's), so that it and the threads
// it starts afterwards (llvmpipe's workers inherit it) keep off the servo's CPU. Returns false, changing
// nothing, when cpu < 0 or no other CPU is allowed.
bool keepCurrentThreadOffCpu(int cpu);

class ServoLoop {
 public:
  explicit ServoLoop(ServoClient& client, ServoLoopParams params = {});
  ~ServoLoop();  // stops the thread
  ServoLoop(const ServoLoop&) = delete;
  ServoLoop& operator=(const ServoLoop&) = delete;

  void start();  // no-op when running
  void stop();   // returns when the thread has ended
  bool running() const { return running_.load(std::memory_order_acquire); }
  const ServoLoopParams& params() const { return params_; }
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
