// Tests cut/src/section_cap.cpp on a real section: the CT skull across the vault, whose border has an
// outer and an inner table. The cap is built from nothing and then updated to the border the next
// attempt of a planar cut would give (a few vertices released, the new vertices numbered anew).
#include "cut/section_cap.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>
#include <set>

#include "engine/default_data.h"
#include "engine/error.h"

using namespace engine;

namespace {

struct Section {
  std::vector<Vec3> positions;
  std::vector<std::pair<uint32_t, uint32_t>> border;
};

// The section of mesh by the plane z = height, as a planar cut makes it: one point per crossed edge,
// one border edge per crossed triangle.
Section sectionOf(const TriMesh& mesh, double height) {
  Section s;
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> pointOf;
  auto point = [&](uint32_t a, uint32_t b) {
    if (a > b) std::swap(a, b);
    auto [it, inserted] = pointOf.emplace(std::make_pair(a, b), uint32_t(s.positions.size()));
    if (inserted) {
      const Vec3 &p = mesh.positions[a], &q = mesh.positions[b];
      s.positions.push_back(p + (height - p.z) / (q.z - p.z) * (q - p));
    }
    return it->second;
  };
  for (const Tri& t : mesh.triangles) {
    std::vector<uint32_t> crossing;
    for (int i = 0; i < 3; ++i) {
      const uint32_t a = t[i], b = t[(i + 1) % 3];
      if ((mesh.positions[a].z > height) != (mesh.positions[b].z > height)) crossing.push_back(point(a, b));
    }
    if (crossing.size() == 2) s.border.emplace_back(crossing[0], crossing[1]);
  }
  return s;
}

// A triangle as its sorted corners: caps over differently numbered vertices compare equal.
using Corners = std::array<std::array<double, 3>, 3>;
Corners cornersOf(const Section& s, const Tri& t) {
  Corners c;
  for (int i = 0; i < 3; ++i) c[i] = {s.positions[t[i]].x, s.positions[t[i]].y, s.positions[t[i]].z};
  std::sort(c.begin(), c.end());
  return c;
}
std::set<Corners> cornersOf(const Section& s, const std::vector<Tri>& cap) {
  std::set<Corners> all;
  for (const Tri& t : cap) all.insert(cornersOf(s, t));
  return all;
}

// Every step-th border vertex (none next to another one taken) replaced by two points on its border
// edges, as a released vertex's border runs through two split points instead; then all vertices
// numbered in reverse order, as the next attempt's new vertices are numbered anew.
Section releasedSome(const Section& a, size_t step) {
  std::vector<std::vector<uint32_t>> next(a.positions.size());
  for (const auto& [u, v] : a.border) next[u].push_back(v), next[v].push_back(u);
  std::vector<char> taken(a.positions.size(), 0);
  for (uint32_t v = 0; v < a.positions.size(); v += uint32_t(step))
    if (next[v].size() == 2 && !taken[next[v][0]] && !taken[next[v][1]]) taken[v] = 1;
  Section b{a.positions, {}};
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> beside;  // (taken vertex, neighbour) -> new point
  auto besideOf = [&](uint32_t v, uint32_t u) {
    auto [it, inserted] = beside.emplace(std::make_pair(v, u), uint32_t(b.positions.size()));
    if (inserted) b.positions.push_back(a.positions[v] + 0.3 * (a.positions[u] - a.positions[v]));
    return it->second;
  };
  for (const auto& [u, v] : a.border) {
    const uint32_t from = taken[u] ? besideOf(u, v) : u, to = taken[v] ? besideOf(v, u) : v;
    b.border.emplace_back(from, to);
  }
  for (uint32_t v = 0; v < a.positions.size(); ++v)
    if (taken[v]) b.border.emplace_back(besideOf(v, next[v][0]), besideOf(v, next[v][1]));
  // Renumber in reverse; taken vertices stay in positions but no border edge uses them.
  const uint32_t n = uint32_t(b.positions.size());
  Section c;
  c.positions.assign(b.positions.rbegin(), b.positions.rend());
  for (const auto& [u, v] : b.border) c.border.emplace_back(n - 1 - u, n - 1 - v);
  return c;
}

}  // namespace

TEST(SectionCap, AnUpdatedCapIsTheCapOfTheNewBorder) {
  const TriMesh skull = defaultSkullMesh();
  const Aabb box = skull.bounds();
  const Vec3 normal(0, 0, 1);
  const Section a = sectionOf(skull, box.lo.z + 0.71 * box.size().z);
  ASSERT_GT(a.border.size(), 200u);

  cut::SectionCapper capper(normal);
  std::vector<uint8_t> isNew;
  const std::vector<Tri> first = capper.cap(a.positions, a.border, &isNew);
  const std::set<Corners> firstCorners = cornersOf(a, first);
  // why: built from nothing, the capper's triangulation is capSection's.
  EXPECT_TRUE(firstCorners == cornersOf(a, cut::capSection(a.positions, a.border, normal)));
  ASSERT_EQ(isNew.size(), first.size());
  EXPECT_EQ(size_t(std::count(isNew.begin(), isNew.end(), 1)), first.size());  // why: nothing came before

  const Section b = releasedSome(a, 40);
  const std::vector<Tri> second = capper.cap(b.positions, b.border, &isNew);
  // why: the section's points are in general position, so the constrained Delaunay triangulation of the
  // new border is unique: updating the old one must give what building anew gives.
  EXPECT_TRUE(cornersOf(b, second) == cornersOf(b, cut::capSection(b.positions, b.border, normal)));
  ASSERT_EQ(isNew.size(), second.size());
  size_t fresh = 0;
  for (size_t k = 0; k < second.size(); ++k) {
    const bool lacked = !firstCorners.count(cornersOf(b, second[k]));
    EXPECT_EQ(bool(isNew[k]), lacked) << "cap triangle " << k;
    fresh += lacked;
  }
  // why: the releases are local, so most of the cap stays; each changes a few triangles at least.
  EXPECT_GT(fresh, 0u);
  EXPECT_LT(fresh, second.size() / 4);
  std::printf("section: %zu border edges, cap %zu triangles; updated: %zu triangles, %zu new\n", a.border.size(),
              first.size(), second.size(), fresh);

  // A border that crosses itself is refused, and the capper starts again from nothing after it.
  Section crossing = a;
  crossing.border.emplace_back(a.border.front().first, a.border[a.border.size() / 2].first);
  EXPECT_THROW(capper.cap(crossing.positions, crossing.border), GeometryError);
  const std::vector<Tri> again = capper.cap(a.positions, a.border, &isNew);
  EXPECT_TRUE(cornersOf(a, again) == firstCorners);
  EXPECT_EQ(size_t(std::count(isNew.begin(), isNew.end(), 1)), again.size());
}

// The edges that make a border cross itself, as crossingBorderEdges finds them: none in a square; the
// two sides of a bow tie (a square with two corners swapped) that cross in its middle; and two edges of
// one end that fold back over each other along a line.
TEST(SectionCap, CrossingBorderEdgesAreTheOnesThatMeet) {
  const Vec3 n(0, 0, 1);
  const std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.01}, {0, 1, 0}, {2, 0, 0}};
  const std::vector<std::pair<uint32_t, uint32_t>> square = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  EXPECT_TRUE(cut::crossingBorderEdges(p, square, n).empty());
  EXPECT_NO_THROW(cut::capSection(p, square, n));
  // why: 0 -> 2 and 1 -> 3 are the diagonals, crossing at (0.5, 0.5); the others meet at their ends only
  const std::vector<std::pair<uint32_t, uint32_t>> bowTie = {{0, 1}, {1, 3}, {3, 2}, {2, 0}};
  EXPECT_THROW(cut::capSection(p, bowTie, n), GeometryError);
  using Pairs = std::vector<std::pair<uint32_t, uint32_t>>;
  EXPECT_EQ(cut::crossingBorderEdges(p, bowTie, n), (Pairs{{1, 3}}));
  // why: 0 -> 4 runs along 0 -> 1 and past it, so the two overlap from 0 to 1; 1 -> 2 meets 0 -> 4 at 1
  const std::vector<std::pair<uint32_t, uint32_t>> folded = {{0, 1}, {0, 4}, {1, 2}};
  EXPECT_EQ(cut::crossingBorderEdges(p, folded, n), (Pairs{{0, 1}, {1, 2}}));
}
