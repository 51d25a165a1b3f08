#pragma once
// CollisionSolver: the point-penetration collision forces of a moved fragment (paper 2.2).
// Each step tests a prefix of the moved fragment's surface samples against every other
// fragment: the distance grid screens (value > errorBound: outside, no force), the others get an
// exact warm-started closest point (skipped while the last exact answer still proves the point
// outside: it has moved less than its clearance); each penetrating point pulls with a spring toward the nearest
// surface. Force and torque (about a given point, the grab point) are summed. The number of points
// adapts so that a step fits its time budget. Stateful (warm starts); one instance per servo loop.

#include <array>
#include <chrono>
#include <cstddef>
#include <vector>

#include "haptic/collision_model.h"

namespace haptic {

struct CollisionParams {
  // [N/mm^3] force per mm of depth per mm^2 of penetrating surface, so the total does not depend on
  // the number of points: 0.005 gives 1 N for 200 mm^2 pressed 1 mm deep.
  double surfaceStiffness = 0.005;
  double budgetUs = 200.0;  // [us] per step; the point count adapts to it
  size_t minPoints = 200;
  size_t maxPoints = 8192;
  size_t startPoints = 2000;
  int verifyEvery = 256;  // each point's warm walk is also confirmed by a tree query every this many steps
};

// One penetrating point, for display (the contact points the workbench draws while a fragment moves).
struct CollisionContact {
  Vec3 point{0.0};  // [mm] world, on the moved fragment
  Vec3 force{0.0};  // [N] this point's spring
  double depth = 0.0;  // [mm]
};
constexpr size_t kMaxReportedContacts = 64;

struct CollisionResult {
  Vec3 force{0.0};           // [N] on the moved fragment (and so on the hand), world
  Vec3 torque{0.0};          // [N*mm] about the given point, world
  double stiffness = 0.0;    // [N/mm] effective spring of all penetrating points together
  double maxDepth = 0.0;     // [mm]
  uint32_t tested = 0;       // points tested
  uint32_t nearSurface = 0;  // points the grid could not clear (within its error bound of a surface)
  uint32_t penetrating = 0;
  double micros = 0.0;  // [us] time of the step
  // The first kMaxReportedContacts penetrating points (no allocation; the sums above cover them all).
  std::array<CollisionContact, kMaxReportedContacts> contacts{};
  uint32_t nContacts = 0;
};

class CollisionSolver {
 public:
  explicit CollisionSolver(CollisionParams params = {}, size_t maxObstacles = 16);

  // moving: the grabbed fragment's model at movingPose; obstacles: the others. about [mm, world]: the
  // torque's centre. count: points to test, 0 for the adaptive count. No allocation, no throw.
  CollisionResult step(const CollisionModel& moving, const Pose& movingPose, const PosedModel* obstacles,
                       size_t nObstacles, const Vec3& about, size_t count = 0) noexcept;
  void reset() noexcept;  // forget warm starts (a new grab)
  size_t adaptiveCount() const { return adaptive_; }
  const CollisionParams& params() const { return params_; }

 private:
  CollisionParams params_;
  size_t maxObstacles_;
  size_t adaptive_;
  uint64_t steps_ = 0;
  const CollisionModel* movingModel_ = nullptr;
  std::vector<const CollisionModel*> warmOwner_;  // per obstacle slot
  std::vector<CollisionModel::WarmStart> warm_;   // maxObstacles x maxPoints
};

}  // namespace haptic
