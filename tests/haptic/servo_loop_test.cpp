#include "haptic/servo_loop.h"

#include <gtest/gtest.h>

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

}  // namespace
