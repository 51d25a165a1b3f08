#include "haptic/servo_loop.h"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <thread>

namespace {

using namespace haptic;

// Counts ticks; every tenth tick takes 3 ms, three servo periods, so the next tick must be told.
class SlowEveryTenth final : public ServoClient {
 public:
  ServoStatus servoTick(double dt, bool overrun) noexcept override {
    const uint64_t n = ticks.fetch_add(1) + 1;
    if (dt <= 0.0) badDt.fetch_add(1);
    if (overrun) toldOverrun.fetch_add(1);
    if (slow && n % 10 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(3));
    return ServoStatus::Ok;
  }
  bool slow = false;
  std::atomic<uint64_t> ticks{0}, badDt{0}, toldOverrun{0};
};

TEST(ServoLoop, RunsOnItsOwnThreadAndAccountsForDeadlines) {
  SlowEveryTenth client;
  ServoLoop loop(client);
  EXPECT_FALSE(loop.running());
  loop.start();
  EXPECT_TRUE(loop.running());
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  loop.stop();
  EXPECT_FALSE(loop.running());
  const uint64_t ticks = client.ticks.load();
  // No timing assertion: only that it ticked, with a positive dt, and that the stats add up.
  EXPECT_GT(ticks, 10u);
  EXPECT_EQ(client.badDt.load(), 0u);
  const ServoStats::Summary s = loop.stats().summary();
  EXPECT_EQ(s.cycles + 1, ticks);  // the first tick has no period before it
  EXPECT_LE(s.periodErrorP50Us, s.periodErrorP99Us);
  EXPECT_LE(s.periodErrorP99Us, s.periodErrorMaxUs + 1.0);
  EXPECT_GT(s.computeMaxUs, 0.0);
  std::printf("100 ms: %llu cycles, period error p50 %.0f us p99 %.0f us max %.0f us, %s\n",
              (unsigned long long)s.cycles, s.periodErrorP50Us, s.periodErrorP99Us, s.periodErrorMaxUs,
              s.realtime ? "SCHED_FIFO" : "no SCHED_FIFO");
  loop.stop();  // twice is fine
}

TEST(ServoLoop, ATickPastTheNextDeadlineIsAnOverrunAndTheNextTickIsTold) {
  SlowEveryTenth client;
  client.slow = true;
  ServoLoop loop(client);
  loop.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  loop.stop();
  const ServoStats::Summary s = loop.stats().summary();
  // A 3 ms sleep in a 1 ms period always misses the next deadline.
  EXPECT_GE(s.overruns, client.ticks.load() / 10);
  // Every overrun is told to the next tick (the last one may have had no next tick before stop()).
  EXPECT_LE(client.toldOverrun.load(), s.overruns);
  EXPECT_GE(client.toldOverrun.load() + 1, s.overruns);
  EXPECT_GE(s.computeMaxUs, 3000.0);
}

TEST(ServoStats, PercentilesFromTheHistogram) {
  ServoStats stats;
  // 98 periods exact, one 5 us late, one 40 us early (1 ms target).
  for (int i = 0; i < 98; ++i) stats.recordPeriod(1000000, 1000000);
  stats.recordPeriod(1005000, 1000000);
  stats.recordPeriod(960000, 1000000);
  const ServoStats::Summary s = stats.summary();
  EXPECT_EQ(s.cycles, 100u);
  EXPECT_DOUBLE_EQ(s.periodErrorP50Us, 1.0);  // bin [0, 1) us, reported by its upper edge
  EXPECT_DOUBLE_EQ(s.periodErrorP99Us, 6.0);  // the 99th of 100 sorted errors is the 5 us one
  EXPECT_DOUBLE_EQ(s.periodErrorMaxUs, 40.0);
  stats.reset();
  EXPECT_EQ(stats.summary().cycles, 0u);
}

TEST(ServoStats, WakeUpLatencyHasItsOwnHistogram) {
  ServoStats stats;
  // 99 wake-ups 40 us late, one 250 us late (a spin of 200 us would not have hidden it); one negative
  // (a clock read racing the deadline) counts as 0.
  for (int i = 0; i < 98; ++i) stats.recordWake(40000);
  stats.recordWake(250000);
  stats.recordWake(-5);
  const ServoStats::Summary s = stats.summary();
  EXPECT_EQ(s.wakes, 100u);
  EXPECT_EQ(s.cycles, 0u);  // the period histogram is another one
  EXPECT_DOUBLE_EQ(s.wakeLateP50Us, 41.0);
  EXPECT_DOUBLE_EQ(s.wakeLateP99Us, 41.0);  // the 99th of 100 sorted is still a 40 us one
  EXPECT_DOUBLE_EQ(s.wakeLateMaxUs, 250.0);
  // The spin gaps: one histogram more, read out the same way.
  for (int i = 0; i < 100; ++i) stats.recordSpinGap(i < 99 ? 2000 : 90000);
  EXPECT_DOUBLE_EQ(stats.summary().spinGapP99Us, 3.0);
  EXPECT_DOUBLE_EQ(stats.summary().spinGapMaxUs, 90.0);
  stats.reset();
  EXPECT_EQ(stats.summary().wakes, 0u);
  EXPECT_EQ(stats.summary().spinGapMaxUs, 0.0);
  EXPECT_EQ(stats.summary().wakeLateMaxUs, 0.0);
}

int allowedCpus(cpu_set_t& set) {
  CPU_ZERO(&set);
  EXPECT_EQ(pthread_getaffinity_np(pthread_self(), sizeof(set), &set), 0);
  return CPU_COUNT(&set);
}

int lastAllowedCpu() {
  cpu_set_t set;
  allowedCpus(set);
  for (int c = CPU_SETSIZE - 1; c >= 0; --c)
    if (CPU_ISSET(c, &set)) return c;
  return -1;
}

TEST(ServoLoop, RecommendedSettingsPinToTheLastCpuWhenThereAreTwo) {
  cpu_set_t set;
  const int n = allowedCpus(set);
  const ServoLoopParams p = recommendedServoParams();
  EXPECT_EQ(p.wait, ServoLoopParams::Wait::SleepThenSpin);
  EXPECT_TRUE(p.tryRealtime);
  EXPECT_TRUE(p.timerSlack1ns);
  EXPECT_FALSE(p.lockMemory);
  EXPECT_GT(p.spinUs, 0.0);
  EXPECT_LT(p.spinUs, 1e6 / p.rateHz);
  if (n >= 2) {
    EXPECT_EQ(p.cpu, lastAllowedCpu());
  } else {
    EXPECT_EQ(p.cpu, -1);  // one CPU: pinning would only take it from everything else
  }
}

TEST(ServoLoop, KeepingAThreadOffTheServoCpu) {
  std::thread([] {
    cpu_set_t before;
    const int n = allowedCpus(before);
    EXPECT_FALSE(keepCurrentThreadOffCpu(-1));
    const int cpu = lastAllowedCpu();
    if (n < 2) {
      EXPECT_FALSE(keepCurrentThreadOffCpu(cpu));  // nowhere else to go: left as it was
      return;
    }
    ASSERT_TRUE(keepCurrentThreadOffCpu(cpu));
    cpu_set_t after;
    EXPECT_EQ(allowedCpus(after), n - 1);
    EXPECT_FALSE(CPU_ISSET(cpu, &after));
  }).join();
}

// The setup the servo thread got is reported: pinned where asked, and in the busy-wait mode it never
// sleeps, so no wake-up is recorded; the sleeping mode records one per tick.
TEST(ServoLoop, ReportsItsPinningAndWakeUpsByMode) {
  const int cpu = lastAllowedCpu();
  for (const auto wait : {ServoLoopParams::Wait::SleepThenSpin, ServoLoopParams::Wait::BusyWait}) {
    SlowEveryTenth client;
    ServoLoopParams params;
    params.wait = wait;
    params.cpu = cpu;
    params.tryRealtime = false;  // a busy-waiting SCHED_FIFO thread would take the CPU from the test
    ServoLoop loop(client, params);
    loop.start();
    std::this_thread::sleep_for(std::chrono::milliseconds(60));
    loop.stop();
    const ServoStats::Summary s = loop.stats().summary();
    EXPECT_EQ(s.cpu, cpu);
    EXPECT_FALSE(s.realtime);
    EXPECT_GT(s.cycles, 5u);
    if (wait == ServoLoopParams::Wait::BusyWait) {
      EXPECT_EQ(s.wakes, 0u);
    } else {
      // A tick whose deadline was already too near to sleep (an overrun, a late start) has no wake-up.
      EXPECT_GT(s.wakes, 0u);
      EXPECT_LE(s.wakes, s.cycles + 1);
    }
  }
}

// Records where in its millisecond (CLOCK_MONOTONIC) each tick started.
class PhaseRecorder final : public ServoClient {
 public:
  ServoStatus servoTick(double, bool) noexcept override {
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    const size_t i = n.load(std::memory_order_relaxed);
    if (i < phasesUs.size()) {
      phasesUs[i] = int((ts.tv_nsec % 1000000) / 1000);
      n.store(i + 1, std::memory_order_release);
    }
    return ServoStatus::Ok;
  }
  std::array<int, 256> phasesUs{};
  std::atomic<size_t> n{0};
};

// The deadlines sit at whole milliseconds plus phaseUs (off the kernel's tick); a tick starts at its
// deadline or just after it, so the typical start is within a few us past the phase. Without the
// alignment the phase would be anywhere: a 50 us window would hold it one time in twenty.
TEST(ServoLoop, DeadlinesSitAtTheChosenPhaseOfTheMillisecond) {
  PhaseRecorder client;
  ServoLoopParams params;
  params.phaseUs = 250.0;
  ServoLoop loop(client, params);
  loop.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(120));
  loop.stop();
  const size_t n = client.n.load(std::memory_order_acquire);
  ASSERT_GT(n, 20u);
  std::array<int, 256> sorted = client.phasesUs;
  std::sort(sorted.begin(), sorted.begin() + long(n));
  const int median = sorted[n / 2];
  EXPECT_GE(median, 250);
  // why: under SCHED_FIFO a tick starts within a few us of its deadline; without it the wake-up waits
  // for the scheduler, up to a time slice on a loaded machine, so only the phase's side of the
  // millisecond is sure: a loop that ignored the phase would start anywhere in it.
  const bool realtime = loop.stats().summary().realtime;
  EXPECT_LT(median, realtime ? 300 : 750) << (realtime ? "SCHED_FIFO" : "no SCHED_FIFO");
}

// A device that renders no force (the mouse proxy, maxForce 0) gets the sleeping mode at the lower
// rate; one that renders force keeps the 1 kHz spinning settings the servo benchmark measured best.
TEST(ServoLoop, TheDeviceDecidesBetweenSpinningAndSleeping) {
  DeviceInfo mouse;  // maxForce 0: renders no force
  const ServoLoopParams sleeping = servoParamsFor(mouse);
  EXPECT_EQ(sleeping.wait, ServoLoopParams::Wait::Sleep);
  EXPECT_EQ(sleeping.rateHz, kSleepingServoRateHz);
  EXPECT_EQ(sleeping.cpu, -1);
  DeviceInfo touch;
  touch.maxForce = 3.3;  // [N]
  const ServoLoopParams spinning = servoParamsFor(touch);
  const ServoLoopParams best = recommendedServoParams();
  EXPECT_EQ(spinning.wait, best.wait);
  EXPECT_EQ(spinning.rateHz, kServoRateHz);
  EXPECT_EQ(spinning.spinUs, best.spinUs);
  EXPECT_EQ(spinning.cpu, best.cpu);
  EXPECT_TRUE(spinning.tryRealtime);
  EXPECT_STREQ(toString(sleeping.wait), "sleep");
  EXPECT_STREQ(toString(spinning.wait), "sleep then spin");
}

// Records the servo thread's own CPU time (CLOCK_THREAD_CPUTIME_ID) and the wall clock at each tick.
class CpuRecorder final : public ServoClient {
 public:
  ServoStatus servoTick(double, bool) noexcept override {
    timespec cpu, wall;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu);
    clock_gettime(CLOCK_MONOTONIC, &wall);
    const int64_t c = int64_t(cpu.tv_sec) * 1000000000 + cpu.tv_nsec;
    const int64_t w = int64_t(wall.tv_sec) * 1000000000 + wall.tv_nsec;
    if (ticks.fetch_add(1) == 0) firstCpuNs = c, firstWallNs = w;
    lastCpuNs = c, lastWallNs = w;
    return ServoStatus::Ok;
  }
  double cpuShare() const {
    return lastWallNs > firstWallNs ? double(lastCpuNs - firstCpuNs) / double(lastWallNs - firstWallNs) : 0.0;
  }
  std::atomic<uint64_t> ticks{0};
  std::atomic<int64_t> firstCpuNs{0}, firstWallNs{0}, lastCpuNs{0}, lastWallNs{0};
};

// The sleeping mode never spins: every tick follows a sleep (a wake-up recorded), and the thread's CPU
// time is a small share of the time it ran (the spinning mode's, printed beside it, is most of each
// period on an idle machine). The share is CPU time over elapsed time, so a loaded machine can only lower
// it: the bound holds however slow the machine is. It also ticks no faster than its rate allows.
TEST(ServoLoop, TheSleepingModeSleepsEveryPeriodAndLeavesTheCpu) {
  DeviceInfo mouse;
  ServoLoopParams params = servoParamsFor(mouse);
  CpuRecorder client;
  ServoLoop loop(client, params);
  loop.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  loop.stop();
  const ServoStats::Summary s = loop.stats().summary();
  ASSERT_GT(s.cycles, 5u);
  EXPECT_GE(s.wakes + 1, s.cycles);  // each tick slept first (the first may start past its deadline)
  EXPECT_EQ(s.spinGapMaxUs, 0.0);    // it never spun
  // At most one tick per 4 ms deadline in 200 ms of running, and the two at the ends.
  EXPECT_LE(client.ticks.load(), uint64_t(0.2 * kSleepingServoRateHz) + 2);
  const double sleeping = client.cpuShare();

  CpuRecorder spinningClient;
  ServoLoopParams spin;  // SleepThenSpin at 1 kHz, 600 us spun before each deadline
  spin.tryRealtime = false;
  ServoLoop spinning(spinningClient, spin);
  spinning.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  spinning.stop();
  std::printf("servo thread CPU share: sleeping %.3f, sleep then spin %.3f\n", sleeping, spinningClient.cpuShare());
  EXPECT_LT(sleeping, 0.2);
}

}  // namespace
