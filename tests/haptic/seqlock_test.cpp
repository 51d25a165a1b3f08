#include "haptic/seqlock.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace {

using namespace haptic;

TEST(Seqlocked, ReadersNeverSeeATornValue) {
  struct Wide {
    double v[12];
  };
  Seqlocked<Wide> slot;
  std::atomic<bool> done{false};
  std::atomic<int> torn{0};
  std::thread reader([&] {
    while (!done.load()) {
      const Wide w = slot.load();
      for (double x : w.v)
        if (x != w.v[0]) torn.fetch_add(1);
    }
  });
  for (int i = 1; i <= 200000; ++i) {
    Wide w;
    for (double& x : w.v) x = double(i);
    slot.store(w);
  }
  done = true;
  reader.join();
  EXPECT_EQ(torn.load(), 0);
  EXPECT_EQ(slot.load().v[11], 200000.0);
}

}  // namespace
