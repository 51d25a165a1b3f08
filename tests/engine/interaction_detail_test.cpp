// Tests of engine/src/interaction_detail.cpp: the proxies are drawn only while the view moves and only
// when the full frames measured are over budget.

#include "engine/interaction_detail.h"

#include <gtest/gtest.h>

namespace {

using engine::InteractionDetail;

TEST(InteractionDetail, NoProxiesBeforeAFullFrameWasMeasured) {
  InteractionDetail d;
  d.moved(0.0);
  EXPECT_TRUE(d.moving(0.0));
  EXPECT_EQ(d.fullFrameMs(), 0.0);
  EXPECT_FALSE(d.proxies(0.0));  // nothing says the full meshes are slow yet
}

TEST(InteractionDetail, SlowFullFramesCallForProxiesWhileMovingOnly) {
  InteractionDetail::Params p;  // budget 34 ms, linger 250 ms
  InteractionDetail d(p);
  for (int i = 0; i < 5; ++i) d.frameDrawn(130.0, false);  // llvmpipe, 1M triangles
  EXPECT_DOUBLE_EQ(d.fullFrameMs(), 130.0);
  EXPECT_FALSE(d.proxies(1000.0));  // at rest: the full mesh
  d.moved(1000.0);
  EXPECT_TRUE(d.proxies(1000.0));
  EXPECT_TRUE(d.proxies(1000.0 + p.lingerMs));         // a pause between wheel steps keeps them
  EXPECT_FALSE(d.proxies(1000.0 + p.lingerMs + 1.0));  // then the full mesh again
  // Frames drawn from proxies say nothing of the full meshes: the median stays.
  for (int i = 0; i < 20; ++i) d.frameDrawn(20.0, true);
  EXPECT_DOUBLE_EQ(d.fullFrameMs(), 130.0);
}

TEST(InteractionDetail, FastFullFramesNeverDrawProxies) {
  InteractionDetail d;
  // A GPU at 60 Hz: 16.7 ms frames, with one slow frame (a cut's upload) among them.
  for (int i = 0; i < 8; ++i) d.frameDrawn(16.7, false);
  d.frameDrawn(400.0, false);
  d.moved(0.0);
  EXPECT_DOUBLE_EQ(d.fullFrameMs(), 16.7);  // the median ignores the one slow frame
  EXPECT_FALSE(d.proxies(0.0));
}

TEST(InteractionDetail, TheMedianFollowsTheLastFullFrames) {
  InteractionDetail::Params p;
  p.window = 3;
  InteractionDetail d(p);
  for (double ms : {100.0, 100.0, 100.0, 10.0, 10.0}) d.frameDrawn(ms, false);
  EXPECT_DOUBLE_EQ(d.fullFrameMs(), 10.0);  // a smaller scene after a delete: fast again
  d.frameDrawn(-1.0, false);                // a clock that went backwards is ignored
  EXPECT_DOUBLE_EQ(d.fullFrameMs(), 10.0);
}

}  // namespace
