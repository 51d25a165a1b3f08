#include "engine/interaction_detail.h"

#include <algorithm>

namespace engine {

void InteractionDetail::moved(double nowMs) { lastMotionMs_ = std::max(lastMotionMs_, nowMs); }

void InteractionDetail::frameDrawn(double frameMs, bool fromProxies) {
  if (fromProxies || !(frameMs >= 0.0)) return;
  fullFrames_.push_back(frameMs);
  if (fullFrames_.size() > std::max<size_t>(params_.window, 1)) fullFrames_.erase(fullFrames_.begin());
}

bool InteractionDetail::moving(double nowMs) const { return nowMs - lastMotionMs_ <= params_.lingerMs; }

bool InteractionDetail::proxies(double nowMs) const { return moving(nowMs) && fullFrameMs() > params_.budgetMs; }

double InteractionDetail::fullFrameMs() const {
  if (fullFrames_.empty()) return 0.0;
  std::vector<double> sorted = fullFrames_;
  std::nth_element(sorted.begin(), sorted.begin() + long(sorted.size() / 2), sorted.end());
  return sorted[sorted.size() / 2];
}

}  // namespace engine
