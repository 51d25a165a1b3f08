#include "haptic/spsc_ring.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace {

using namespace haptic;

TEST(SpscRing, DeliversEverythingInOrderAcrossThreadsAndRefusesWhenFull) {
  SpscRing<int> ring(1000);
  EXPECT_EQ(ring.capacity(), 1024u);
  std::atomic<bool> ok{true};
  std::thread consumer([&] {
    int expected = 0, v = 0;
    while (expected < 100000)
      if (ring.pop(v)) {
        if (v != expected) ok = false;
        ++expected;
      }
  });
  for (int i = 0; i < 100000;)
    if (ring.push(i)) ++i;
  consumer.join();
  EXPECT_TRUE(ok.load());
  SpscRing<int> small(2);
  EXPECT_TRUE(small.push(1));
  EXPECT_TRUE(small.push(2));
  EXPECT_FALSE(small.push(3));
  int v = 0;
  EXPECT_TRUE(small.pop(v));
  EXPECT_EQ(v, 1);
}

}  // namespace
