#include "haptic/model_cache.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "test_shapes.h"

namespace {

using namespace haptic;

std::shared_ptr<const engine::SceneSnapshot> snapshotOf(
    uint64_t version, std::vector<std::shared_ptr<const engine::FragmentGeometry>> gs) {
  auto s = std::make_shared<engine::SceneSnapshot>();
  s->version = version;
  for (size_t i = 0; i < gs.size(); ++i) s->fragments.push_back({i + 1, "f", "", gs[i], Pose{}});
  return s;
}

// Polls until pred holds or 10 s pass (the worker builds in the background).
template <class Pred>
bool eventually(Pred pred) {
  for (int i = 0; i < 1000; ++i) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return pred();
}

TEST(ModelCache, KeyedByGeometrySoAMoveRebuildsNothing) {
  ModelCache cache;
  const auto ball = engine::FragmentGeometry::make(test::icosphere(3, 5.0));
  const auto box = engine::FragmentGeometry::make(test::box({0.0, 0.0, 0.0}, {4.0, 5.0, 6.0}));
  EXPECT_EQ(cache.update(*snapshotOf(1, {ball, box})), 2u);
  const uint64_t v = cache.version();
  const CollisionModel* ballModel = cache.table()->find(ball.get());
  ASSERT_NE(ballModel, nullptr);
  // A new snapshot with the same geometry (a fragment moved): nothing is built, the table stays.
  EXPECT_EQ(cache.update(*snapshotOf(2, {ball, box})), 0u);
  EXPECT_EQ(cache.version(), v);
  EXPECT_EQ(cache.table()->find(ball.get()), ballModel);
  // A cut replaced the box: its model goes, the new geometry's comes.
  const auto half = engine::FragmentGeometry::make(test::box({0.0, 0.0, 0.0}, {2.0, 5.0, 6.0}));
  EXPECT_EQ(cache.update(*snapshotOf(3, {ball, half})), 1u);
  EXPECT_GT(cache.version(), v);
  EXPECT_EQ(cache.table()->find(box.get()), nullptr);
  EXPECT_NE(cache.table()->find(half.get()), nullptr);
  EXPECT_EQ(cache.table()->find(ball.get()), ballModel);
}

TEST(ModelCache, TheWorkerBuildsWhatIsPublishedAndFreesWhatIsRetired) {
  engine::SnapshotChannel channel;
  ModelCache cache;
  cache.start(channel, 2);
  const auto ball = engine::FragmentGeometry::make(test::icosphere(4, 8.0));
  const auto s1 = snapshotOf(1, {ball});
  channel.publish(s1);
  ASSERT_TRUE(eventually([&] { return cache.ready(*s1); }));
  EXPECT_NE(cache.table()->find(ball.get()), nullptr);
  // The servo thread hands its last reference of an old snapshot over; the worker releases it.
  auto old = std::make_shared<const int>(42);
  const std::weak_ptr<const int> watch = old;
  EXPECT_TRUE(cache.retire(std::move(old)));
  EXPECT_TRUE(eventually([&] { return watch.expired(); }));
  const auto torus = engine::FragmentGeometry::make(test::torus(10.0, 3.0, 48, 24));
  const auto s2 = snapshotOf(2, {ball, torus});
  channel.publish(s2);
  ASSERT_TRUE(eventually([&] { return cache.ready(*s2); }));
  cache.stop();
}

}  // namespace
