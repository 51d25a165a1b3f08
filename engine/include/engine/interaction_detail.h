#pragma once
// InteractionDetail: when the window draws large fragments from their proxies (RenderSettings::proxies).
// Only while the view moves (the camera turns, pans or zooms, a fragment or the plane is dragged, and
// lingerMs after), and only when the frames drawn from the full meshes, as the app measured them, take
// longer than budgetMs. The decision is the frame time's, not the renderer's name: on a GPU the full
// frames stay under budget and the proxies are never drawn; on Mesa's llvmpipe a million triangles at
// 1280x960 take about 130 ms and they are.

#include <cstddef>
#include <vector>

namespace engine {

class InteractionDetail {
 public:
  struct Params {
    double budgetMs = 34.0;  // [ms] full frames slower than this (under 30 fps) call for the proxies
    double lingerMs = 250.0;  // [ms] the proxies stay this long after the last motion (wheel steps, pauses)
    size_t window = 9;        // full frames the median is taken over
  };
  InteractionDetail() : InteractionDetail(Params{}) {}
  explicit InteractionDetail(Params params) : params_(params) {}

  // The view or something in it moved at nowMs (any monotonic clock, in ms).
  void moved(double nowMs);
  // A frame took frameMs (from the start of one frame to the next); fromProxies: not every fragment of it
  // was drawn from its full mesh (!DrawReport::fullDetail()), so it does not tell the full meshes' time.
  void frameDrawn(double frameMs, bool fromProxies);
  // Whether the frame about to be drawn at nowMs should draw the proxies.
  bool proxies(double nowMs) const;
  bool moving(double nowMs) const;
  // [ms] median of the last full frames; 0 before the first.
  double fullFrameMs() const;

 private:
  Params params_;
  std::vector<double> fullFrames_;  // the last `window`, oldest first
  double lastMotionMs_ = -1e300;
};

}  // namespace engine
