#include "engine/scene_snapshot.h"

#include <thread>

#include <gtest/gtest.h>

#include "test_shapes.h"

namespace {

using namespace engine;

TEST(FragmentGeometry, HoldsTheMeshItsTreeAndMeasures) {
  const TriMesh box = test::box({0.0, 0.0, 0.0}, {2.0, 3.0, 4.0});
  const auto g = FragmentGeometry::make(box);
  EXPECT_EQ(g->mesh(), box);
  EXPECT_NEAR(g->volume(), 24.0, 1e-12);  // 2 x 3 x 4 mm
  EXPECT_NEAR(g->area(), 52.0, 1e-12);    // 2 (6 + 8 + 12)
  // The tree answers for the mesh the geometry holds (not for a moved-from copy).
  const auto hit = g->tree().closestPoint({1.0, 1.5, 10.0});
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance, 6.0, 1e-12);
}

TEST(SceneSnapshot, WorldBoundsFollowThePoseAndVisibility) {
  SceneSnapshot s;
  FragmentState a;
  a.id = 1;
  a.name = "a";
  a.geometry = FragmentGeometry::make(test::box({0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}));
  a.pose = Pose::translationBy({10.0, 0.0, 0.0});
  FragmentState b = a;
  b.id = 2;
  b.name = "b";
  b.pose = Pose{};
  b.visible = false;
  s.fragments = {a, b};
  EXPECT_EQ(s.find(2)->name, "b");
  EXPECT_EQ(s.findByName("a")->id, 1u);
  EXPECT_EQ(s.find(3), nullptr);
  const Aabb visible = s.worldBounds();
  EXPECT_DOUBLE_EQ(visible.lo.x, 10.0);
  EXPECT_DOUBLE_EQ(visible.hi.x, 11.0);
  EXPECT_DOUBLE_EQ(s.worldBounds(false).lo.x, 0.0);
}

TEST(SnapshotChannel, ReadersSeeWholeSnapshotsWhileAWriterPublishes) {
  SnapshotChannel channel;
  EXPECT_EQ(channel.version(), 0u);
  ASSERT_NE(channel.acquire(), nullptr);
  const auto geometry = FragmentGeometry::make(test::box({0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}));
  std::atomic<bool> done{false};
  std::atomic<int> torn{0};
  std::thread reader([&] {
    while (!done.load()) {
      const auto s = channel.acquire();
      // Each published snapshot v holds v fragments, all at x = v: a torn read would break this.
      if (s->fragments.size() != s->version) torn.fetch_add(1);
      for (const FragmentState& f : s->fragments)
        if (f.pose.translation.x != double(s->version)) torn.fetch_add(1);
    }
  });
  for (uint64_t v = 1; v <= 200; ++v) {
    auto s = std::make_shared<SceneSnapshot>();
    s->version = v;
    for (uint64_t i = 0; i < v; ++i)
      s->fragments.push_back(FragmentState{i, "f", "", geometry, Pose::translationBy({double(v), 0.0, 0.0})});
    channel.publish(std::move(s));
  }
  done = true;
  reader.join();
  EXPECT_EQ(torn.load(), 0);
  EXPECT_EQ(channel.version(), 200u);
  EXPECT_EQ(channel.acquire()->fragments.size(), 200u);
}

}  // namespace
