// The tree against brute force on real meshes: closest points, ray casts, inside tests, plane queries.
#include "engine/aabb_tree.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include <glm/geometric.hpp>

#include "engine/default_data.h"
#include "engine/mesh_io.h"
#include "engine/phantom.h"
#include "test_support.h"

using namespace engine;

namespace {

// Generalized winding number (van Oosterom-Strackee solid angles): 1 inside a closed outward mesh,
// 0 outside, independent of any ray. The referee for isInside.
double windingNumber(const TriMesh& m, const Vec3& p) {
  double sum = 0;
  for (const Tri& t : m.triangles) {
    const Vec3 a = m.positions[t[0]] - p, b = m.positions[t[1]] - p, c = m.positions[t[2]] - p;
    const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
    const double det = glm::dot(a, glm::cross(b, c));
    const double den = la * lb * lc + glm::dot(a, b) * lc + glm::dot(b, c) * la + glm::dot(c, a) * lb;
    sum += 2.0 * std::atan2(det, den);
  }
  return sum / (4.0 * M_PI);
}

// First hit by plane intersection and same-side tests: a referee independent of the tree's
// Moeller-Trumbore code. Returns 1e300 when the ray misses.
double bruteForceRay(const TriMesh& m, const Vec3& o, const Vec3& d) {
  double best = 1e300;
  for (const Tri& t : m.triangles) {
    const Vec3 &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
    const Vec3 n = glm::cross(b - a, c - a);
    const double denom = glm::dot(n, d);
    if (denom == 0.0) continue;
    const double s = glm::dot(n, a - o) / denom;
    if (s <= 0.0 || s >= best) continue;
    const Vec3 q = o + s * d;
    if (glm::dot(glm::cross(b - a, q - a), n) >= 0 && glm::dot(glm::cross(c - b, q - b), n) >= 0 &&
        glm::dot(glm::cross(a - c, q - c), n) >= 0)
      best = s;
  }
  return best;
}

struct Case {
  std::string name;
  TriMesh mesh;
};

std::vector<Case> cases() {
  std::vector<Case> c;
  c.push_back({"skull-ct", defaultSkullMesh()});
  c.push_back({"phantom", skullPhantom({3.0})});
  for (const char* name : {"bunny00", "knot1", "elephant"})
    c.push_back({name, readMesh(test::cgalDataDir() + "/meshes/" + name + ".off")});
  return c;
}

Vec3 randomIn(std::mt19937& rng, const Aabb& box, double grow) {
  std::uniform_real_distribution<double> u(-grow, 1.0 + grow);
  return box.lo + Vec3(u(rng), u(rng), u(rng)) * box.size();
}

}  // namespace

TEST(AabbTree, ClosestPointMatchesBruteForce) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const AabbTree tree(c.mesh);
    std::mt19937 rng(7);
    for (int i = 0; i < 200; ++i) {
      const Vec3 p = randomIn(rng, c.mesh.bounds(), 0.2);
      double best = 1e300;
      for (const Tri& t : c.mesh.triangles) {
        const Vec3 q = closestPointOnTriangle(p, c.mesh.positions[t[0]], c.mesh.positions[t[1]], c.mesh.positions[t[2]]);
        best = std::min(best, glm::length(q - p));
      }
      const auto hit = tree.closestPoint(p);
      ASSERT_TRUE(hit);
      EXPECT_NEAR(hit->distance, best, 1e-12 * (1.0 + best));
      EXPECT_NEAR(glm::length(hit->point - p), hit->distance, 1e-9);
    }
    // Bounded queries return nothing when nothing is that close.
    EXPECT_FALSE(tree.closestPoint(c.mesh.bounds().hi + c.mesh.bounds().size(), 1e-3));
  }
}

TEST(AabbTree, RayCastMatchesBruteForce) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const AabbTree tree(c.mesh);
    std::mt19937 rng(11);
    std::normal_distribution<double> n(0.0, 1.0);
    int hits = 0;
    for (int i = 0; i < 200; ++i) {
      const Vec3 o = randomIn(rng, c.mesh.bounds(), 0.1), d = glm::normalize(Vec3(n(rng), n(rng), n(rng)));
      const double best = bruteForceRay(c.mesh, o, d);
      const auto hit = tree.rayCast(o, d);
      ASSERT_EQ(bool(hit), best < 1e300);
      if (hit) {
        ++hits;
        EXPECT_NEAR(hit->t, best, 1e-9 * (1.0 + best));
      }
    }
    EXPECT_GT(hits, 20);
  }
}

TEST(AabbTree, RayCastFindsTheFirstSurfaceOfTheSkull) {
  const TriMesh skull = defaultSkullMesh();
  const AabbTree tree(skull);
  // From far in front of the face towards the centre: the first hit lies on the near side.
  const Aabb box = skull.bounds();
  const Vec3 from(box.center().x, box.hi.y + 100.0, box.center().z);
  const auto hit = tree.rayCast(from, Vec3(0, -1, 0));
  ASSERT_TRUE(hit);
  EXPECT_GT(from.y - hit->t, box.center().y);
  EXPECT_FALSE(tree.rayCast(from, Vec3(0, 1, 0)));  // away from the skull
}

TEST(AabbTree, InsideTestAgreesWithTheWindingNumber) {
  for (const Case& c : cases()) {
    if (c.mesh.nTriangles() > 200000) continue;
    SCOPED_TRACE(c.name);
    const AabbTree tree(c.mesh);
    std::mt19937 rng(3);
    int inside = 0;
    for (int i = 0; i < 150; ++i) {
      const Vec3 p = randomIn(rng, c.mesh.bounds(), 0.05);
      const double w = windingNumber(c.mesh, p);
      if (std::abs(w - std::round(w)) > 1e-3) continue;  // on the surface: no reference answer
      const bool expected = std::round(w) >= 1.0;
      EXPECT_EQ(tree.isInside(p), expected) << "w=" << w;
      inside += expected;
    }
    EXPECT_GT(inside, 0);
  }
}

TEST(AabbTree, TrianglesNearPlaneMatchesBruteForce) {
  const TriMesh skull = defaultSkullMesh();
  const AabbTree tree(skull);
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 10; ++i) {
    const Vec3 normal = glm::normalize(Vec3(n(rng), n(rng), n(rng)));
    const double offset = glm::dot(normal, randomIn(rng, skull.bounds(), 0.0));
    const double slack = 0.1;
    const std::vector<uint32_t> found = tree.trianglesNearPlane(normal, offset, slack);
    std::set<uint32_t> expected;
    for (uint32_t t = 0; t < skull.nTriangles(); ++t) {
      double lo = 1e300, hi = -1e300;
      for (uint32_t v : skull.triangles[t]) {
        const double s = glm::dot(normal, skull.positions[v]) - offset;
        lo = std::min(lo, s), hi = std::max(hi, s);
      }
      if (lo <= slack && hi >= -slack) expected.insert(t);
    }
    EXPECT_EQ(std::set<uint32_t>(found.begin(), found.end()), expected);
    EXPECT_EQ(found.size(), expected.size());  // no triangle reported twice
  }
}

TEST(AabbTree, EmptyMeshAnswersNothing) {
  const TriMesh empty;
  const AabbTree tree(empty);
  EXPECT_FALSE(tree.closestPoint(Vec3(0.0)));
  EXPECT_FALSE(tree.rayCast(Vec3(0.0), Vec3(1, 0, 0)));
  EXPECT_FALSE(tree.isInside(Vec3(0.0)));
  EXPECT_TRUE(tree.trianglesNearPlane(Vec3(0, 0, 1), 0.0, 1.0).empty());
}
