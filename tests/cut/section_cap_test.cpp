// Tests cut/src/section_cap.cpp on a real section, the CT skull across the vault, whose border has an
// outer and an inner table: the cap built from nothing and then updated to the border the next attempt
// of a planar cut would give (a few vertices released, the new vertices numbered anew); the Delaunay
// triangulation under it against brute force; a border edge that is no Delaunay edge; crossing borders.
// (tests/cut/section_cap_cgal_test.cpp holds the cap against CGAL's.)
#include "cut/section_cap.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>
#include <set>

#include "engine/default_data.h"
#include "engine/error.h"
#include "test_support.h"

using namespace engine;

namespace {

using test::Section;
using test::sectionOf;

// A triangle as its sorted corners: caps over differently numbered vertices compare equal.
// The CT skull's section by the plane z = lo + fraction of its bounding box's height (normal +z).
Section skullSectionAt(double fraction) {
  static const TriMesh skull = defaultSkullMesh();
  const Aabb box = skull.bounds();
  return sectionOf(skull, box.lo.z + fraction * box.size().z);
}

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

// Twice the signed area of a b c, in long doubles.
long double cross(const std::array<double, 2>& a, const std::array<double, 2>& b, const std::array<double, 2>& c) {
  return (static_cast<long double>(b[0]) - a[0]) * (c[1] - a[1]) -
         (static_cast<long double>(b[1]) - a[1]) * (c[0] - a[0]);
}
// The in-circle determinant of d against a b c (counter-clockwise), in long doubles, and a bound on its
// rounding: det > bound, d is strictly inside; |det| <= bound, on the circle (exact on small integers).
std::pair<long double, long double> inCircleOf(const std::array<double, 2>& a, const std::array<double, 2>& b,
                                               const std::array<double, 2>& c, const std::array<double, 2>& d) {
  long double m[3][3], permanent = 0;
  for (int i = 0; i < 3; ++i) {
    const std::array<double, 2>& p = i == 0 ? a : (i == 1 ? b : c);
    const long double x = static_cast<long double>(p[0]) - d[0], y = static_cast<long double>(p[1]) - d[1];
    m[i][0] = x, m[i][1] = y, m[i][2] = x * x + y * y;
  }
  const long double det = m[0][0] * (m[1][1] * m[2][2] - m[2][1] * m[1][2]) -
                          m[1][0] * (m[0][1] * m[2][2] - m[2][1] * m[0][2]) +
                          m[2][0] * (m[0][1] * m[1][2] - m[1][1] * m[0][2]);
  for (int i = 0; i < 3; ++i) permanent += std::abs(m[i][0]) + std::abs(m[i][1]) + m[i][2];
  return {det, 1e-12L * permanent * permanent * permanent};
}
bool strictlyInCircle(const std::array<double, 2>& a, const std::array<double, 2>& b, const std::array<double, 2>& c,
                      const std::array<double, 2>& d) {
  const auto [det, bound] = inCircleOf(a, b, c, d);
  return det > bound;
}

// Whether corners lie on one circle with a fourth point of s, other than themselves.
bool onACircleWithAnother(const Section& s, const Corners& corners) {
  auto xy = [](const std::array<double, 3>& p) { return std::array<double, 2>{p[0], p[1]}; };
  for (const Vec3& q : s.positions) {
    const std::array<double, 2> d{q.x, q.y};
    if (d == xy(corners[0]) || d == xy(corners[1]) || d == xy(corners[2])) continue;
    const auto [det, bound] = inCircleOf(xy(corners[0]), xy(corners[1]), xy(corners[2]), d);
    if (std::abs(det) <= bound) return true;
  }
  return false;
}

}  // namespace

TEST(SectionCap, AnUpdatedCapIsTheCapOfTheNewBorder) {
  const Vec3 normal(0, 0, 1);
  const Section a = skullSectionAt(0.71);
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
  // why: the constrained Delaunay triangulation is unique but where four points lie on one circle (the CT's
  // voxel grid puts section points on rectangles): updating the old one must give what building anew
  // gives, but for the diagonals of such ties.
  const std::set<Corners> updated = cornersOf(b, second),
                          built = cornersOf(b, cut::capSection(b.positions, b.border, normal));
  EXPECT_EQ(updated.size(), built.size());
  size_t ties = 0;
  for (const Corners& c : updated) {
    if (built.count(c)) continue;
    EXPECT_TRUE(onACircleWithAnother(b, c));
    ++ties;
  }
  EXPECT_LT(ties, updated.size() / 50);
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

// A capper given a border that shares little with the last one triangulates it anew; none of the new
// cap's triangles is the last one's, and each must count new (the triangulation's vertex ids start over).
TEST(SectionCap, ACapBuiltAnewIsAllNew) {
  const Vec3 normal(0, 0, 1);
  const Section a = skullSectionAt(0.5), b = skullSectionAt(0.35);
  cut::SectionCapper capper(normal);
  std::vector<uint8_t> isNew;
  const std::set<Corners> first = cornersOf(a, capper.cap(a.positions, a.border, &isNew));
  const std::vector<Tri> second = capper.cap(b.positions, b.border, &isNew);
  ASSERT_EQ(isNew.size(), second.size());
  for (size_t k = 0; k < second.size(); ++k) ASSERT_TRUE(!first.count(cornersOf(b, second[k])));
  EXPECT_EQ(size_t(std::count(isNew.begin(), isNew.end(), 1)), second.size());
}

// A triangle the caller changed in the cap it got (forget) counts new when the next cap makes it again,
// though the capper's own last cap had it: the caller's test of the pairs that changed must test it.
TEST(SectionCap, AForgottenTriangleIsNewInTheNextCap) {
  const Vec3 normal(0, 0, 1);
  const Section a = skullSectionAt(0.5);
  cut::SectionCapper capper(normal);
  std::vector<uint8_t> isNew;
  const std::vector<Tri> first = capper.cap(a.positions, a.border, &isNew);
  ASSERT_GT(first.size(), 100u);
  capper.forget(a.positions, first[7]);
  capper.forget(a.positions, first[first.size() / 2]);
  const std::vector<Tri> second = capper.cap(a.positions, a.border, &isNew);
  ASSERT_EQ(second.size(), first.size());
  ASSERT_EQ(isNew.size(), second.size());
  const Corners forgotten[2] = {cornersOf(a, first[7]), cornersOf(a, first[first.size() / 2])};
  for (size_t k = 0; k < second.size(); ++k) {
    const Corners c = cornersOf(a, second[k]);
    EXPECT_EQ(bool(isNew[k]), c == forgotten[0] || c == forgotten[1]) << "cap triangle " << k;
  }
  // why: what was forgotten is forgotten once; the cap after that compares with the last one only.
  capper.cap(a.positions, a.border, &isNew);
  EXPECT_EQ(std::count(isNew.begin(), isNew.end(), 1), 0);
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

namespace {

// The number of points on the convex hull, those along its edges included (Andrew's monotone chain).
size_t hullSize(std::vector<std::array<double, 2>> points) {
  std::sort(points.begin(), points.end());
  std::vector<std::array<double, 2>> hull;
  for (int pass = 0; pass < 2; ++pass) {
    const size_t base = hull.size();
    for (const auto& p : points) {
      while (hull.size() >= base + 2 && cross(hull[hull.size() - 2], hull.back(), p) < 0) hull.pop_back();
      hull.push_back(p);
    }
    hull.pop_back();  // the last point starts the other chain
    std::reverse(points.begin(), points.end());
  }
  return hull.size();
}

// The invariants of cut::detail::delaunayTriangles's result, on points: counter-clockwise triangles,
// halfedges paired with their reverse, no point strictly inside a triangle's circumcircle. The number of
// triangles.
size_t checkedDelaunay(const std::vector<std::array<double, 2>>& points) {
  std::vector<uint32_t> corners, opposite;
  EXPECT_TRUE(cut::detail::delaunayTriangles(points, corners, opposite));
  EXPECT_EQ(corners.size() % 3, 0u);
  EXPECT_EQ(opposite.size(), corners.size());
  auto to = [&](uint32_t e) { return corners[e - e % 3 + (e + 1) % 3]; };
  size_t notEmpty = 0;
  for (uint32_t t = 0; 3 * t < corners.size(); ++t) {
    const auto &a = points[corners[3 * t]], &b = points[corners[3 * t + 1]], &c = points[corners[3 * t + 2]];
    EXPECT_GT(cross(a, b, c), 0) << "triangle " << t;
    for (uint32_t e = 3 * t; e < 3 * t + 3; ++e) {
      const uint32_t o = opposite[e];
      if (o == 0xffffffffu) continue;
      EXPECT_EQ(opposite[o], e);
      EXPECT_TRUE(corners[o] == to(e) && to(o) == corners[e]) << "halfedge " << e;
    }
    for (const auto& d : points) notEmpty += strictlyInCircle(a, b, c, d);
  }
  EXPECT_EQ(notEmpty, 0u);
  return corners.size() / 3;
}

}  // namespace

// The triangulation under the cap, against brute force: on a 20 x 20 grid (every point on some other
// triangle's edge line, every unit square cocircular: the ties and the points on an edge), and on
// the real section of the skull across the vault.
TEST(SectionCap, DelaunayTrianglesHaveEmptyCircles) {
  std::vector<std::array<double, 2>> grid;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) grid.push_back({double(i), double(j)});
  // why: each of the 19 x 19 unit squares gives two triangles, the only Delaunay triangles of a grid
  EXPECT_EQ(checkedDelaunay(grid), 2u * 19 * 19);

  const Section s = skullSectionAt(0.71);
  std::vector<std::array<double, 2>> points;
  for (const Vec3& p : s.positions) points.push_back({p.x, p.y});
  // why: a triangulation of n points has 2n - h - 2 triangles, h the points on the convex hull; the
  // triangle around the points lies so far out (10^4 times their extent) that no hull edge of the
  // section goes missing
  const size_t count = checkedDelaunay(points);
  EXPECT_EQ(count, 2 * points.size() - hullSize(points) - 2);
  std::printf("skull section: %zu points (%zu on the hull), %zu Delaunay triangles\n", points.size(), hullSize(points),
              count);

  // why: two points the same make no triangulation; the caller refuses them through CGAL
  std::vector<uint32_t> corners, opposite;
  grid.push_back(grid[57]);
  EXPECT_FALSE(cut::detail::delaunayTriangles(grid, corners, opposite));
  EXPECT_TRUE(corners.empty() && opposite.empty());
}

// A border edge that is no Delaunay edge: a border point just above its middle and one of another
// loop just below it leave no empty circle through its ends. The cap must still have the edge (CGAL's
// constrained triangulation), cover both loops and nothing else.
TEST(SectionCap, ABorderEdgeThatIsNoDelaunayEdgeIsStillCapped) {
  const Vec3 n(0, 0, 1);
  // Loop 0-1-2-3-4: A(0,0) B(10,0) E(10,5) C(5,0.2) F(0,5), a notch down to just above AB; loop 5-6-7:
  // D(5,-0.2) G(10,-5) H(0,-5), a triangle up to just below AB.
  const std::vector<Vec3> p = {{0, 0, 0}, {10, 0, 0},   {10, 5, 0},  {5, 0.2, 0},
                               {0, 5, 0}, {5, -0.2, 0}, {10, -5, 0}, {0, -5, 0}};
  const std::vector<std::pair<uint32_t, uint32_t>> border = {{0, 1}, {1, 2}, {2, 3}, {3, 4},
                                                             {4, 0}, {5, 7}, {7, 6}, {6, 5}};
  const std::vector<Tri> cap = cut::capSection(p, border, n);
  double area = 0;
  std::map<std::pair<uint32_t, uint32_t>, int> uses;
  for (const Tri& t : cap) {
    const double twice =
        (p[t[1]].x - p[t[0]].x) * (p[t[2]].y - p[t[0]].y) - (p[t[1]].y - p[t[0]].y) * (p[t[2]].x - p[t[0]].x);
    EXPECT_GT(twice, 0);  // counter-clockwise seen from +z
    area += 0.5 * twice;
    for (int i = 0; i < 3; ++i) ++uses[std::minmax(t[i], t[(i + 1) % 3])];
  }
  // why: the notched loop is the 10 x 5 rectangle less the notch triangle E C F (area 10 * 4.8 / 2);
  // the other loop is a triangle of base 10 and height 4.8
  EXPECT_NEAR(area, 50 - 24 + 24, 1e-9);
  for (const auto& [a, b] : border) EXPECT_EQ(uses[std::minmax(a, b)], 1) << a << "-" << b;
  EXPECT_EQ(uses[std::minmax(0u, 1u)], 1);  // A-B, the edge the Delaunay triangulation lacks
}
