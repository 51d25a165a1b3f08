#include "haptic/collision.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>

namespace haptic {

CollisionSolver::CollisionSolver(CollisionParams params, size_t maxObstacles)
    : params_(params),
      maxObstacles_(maxObstacles),
      adaptive_(std::clamp(params.startPoints, params.minPoints, params.maxPoints)),
      warmOwner_(maxObstacles, nullptr),
      warm_(maxObstacles * params.maxPoints) {}

void CollisionSolver::reset() noexcept {
  std::fill(warm_.begin(), warm_.end(), CollisionModel::WarmStart{});
  std::fill(warmOwner_.begin(), warmOwner_.end(), nullptr);
  movingModel_ = nullptr;
}

CollisionResult CollisionSolver::step(const CollisionModel& moving, const Pose& movingPose, const PosedModel* obstacles,
                                      size_t nObstacles, const Vec3& about, size_t count) noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  CollisionResult r;
  const std::vector<SurfaceSample>& samples = moving.samples();
  const size_t n = std::min({count > 0 ? count : adaptive_, samples.size(), params_.maxPoints});
  if (&moving != movingModel_) {
    reset();
    movingModel_ = &moving;
  }
  nObstacles = std::min(nObstacles, maxObstacles_);
  // Each point stands for an equal share of the moved surface.
  const double pointStiffness = n > 0 ? params_.surfaceStiffness * moving.geometry().area() / double(n) : 0.0;
  const glm::dmat3 movingRotation = glm::mat3_cast(movingPose.rotation);
  for (size_t o = 0; o < nObstacles; ++o) {
    const PosedModel& obstacle = obstacles[o];
    if (!obstacle.model) continue;
    CollisionModel::WarmStart* warm = &warm_[o * params_.maxPoints];
    if (warmOwner_[o] != obstacle.model) {
      std::fill(warm, warm + params_.maxPoints, CollisionModel::WarmStart{});
      warmOwner_[o] = obstacle.model;
    }
    const CollisionModel& model = *obstacle.model;
    const DistanceGrid& grid = model.grid();
    const double screen = grid.errorBound();
    // moving local -> obstacle local, as one matrix and offset.
    const Pose relative = obstacle.pose.inverse() * movingPose;
    const glm::dmat3 rotation = glm::mat3_cast(relative.rotation);
    const glm::dmat3 toWorld = glm::mat3_cast(obstacle.pose.rotation);
    const Vec3 offset = relative.translation;
    const engine::Aabb box = grid.bounds();
    const uint64_t verifyPhase = steps_ % uint64_t(std::max(1, params_.verifyEvery));
    constexpr size_t kAhead = 8;  // prefetch distance: the look-ups are memory-bound
    for (size_t i = 0; i < std::min(n, kAhead); ++i) grid.prefetch(rotation * samples[i].point + offset);
    for (size_t i = 0; i < n; ++i) {
      if (i + kAhead < n) {
        grid.prefetch(rotation * samples[i + kAhead].point + offset);
        model.prefetch(warm[i + kAhead]);
      }
      const Vec3 q = rotation * samples[i].point + offset;
      if (q.x < box.lo.x || q.y < box.lo.y || q.z < box.lo.z || q.x > box.hi.x || q.y > box.hi.y || q.z > box.hi.z)
        continue;
      const double g = grid.value(q);
      if (g > screen) continue;  // proven outside by the grid
      ++r.nearSurface;
      // Proven outside by the last exact answer, unless the grid says the point is surely inside now.
      if (g > -screen && warm[i].provenOutside(q)) continue;
      const double bound = g > -(grid.band() - screen) ? std::abs(g) + screen : 1e300;
      CollisionModel::SignedClosest c;
      const bool verify = params_.verifyEvery <= 1 || (i % uint64_t(params_.verifyEvery)) == verifyPhase;
      if (!model.closest(q, warm[i], bound, verify, c) || c.distance >= 0.0) continue;
      const double depth = -c.distance;
      const Vec3 toSurface = c.point - q;
      const double len = glm::length(toSurface);
      const Vec3 direction = len > 1e-9 ? toSurface / len : c.normal;
      const Vec3 f = toWorld * (pointStiffness * depth * direction);
      const Vec3 p = movingRotation * samples[i].point + movingPose.translation;
      r.force += f;
      r.torque += glm::cross(p - about, f);
      r.maxDepth = std::max(r.maxDepth, depth);
      if (r.nContacts < kMaxReportedContacts) r.contacts[r.nContacts++] = CollisionContact{p, f, depth};
      ++r.penetrating;
    }
  }
  r.tested = uint32_t(n);
  r.stiffness = pointStiffness * r.penetrating;
  ++steps_;
  r.micros = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  if (count == 0) {  // adapt: shrink at once when over budget, grow slowly when well under
    if (r.micros > params_.budgetUs && r.micros > 0.0)
      adaptive_ = size_t(double(adaptive_) * std::max(0.5, 0.9 * params_.budgetUs / r.micros));
    else if (r.micros < 0.7 * params_.budgetUs)
      adaptive_ = adaptive_ + adaptive_ / 16 + 1;
    const size_t hi = std::max<size_t>(std::min(params_.maxPoints, samples.size()), 1);
    adaptive_ = std::clamp(adaptive_, std::min(params_.minPoints, hi), hi);
  }
  return r;
}

}  // namespace haptic
