#pragma once
// The workbench's Plan panel: landmarks (L: the next click on bone places one, named from the usual
// cephalometric names or any name), measurements at load and now (recomputed every frame as fragments
// move; M: the distance between the last two landmarks placed), the selected fragment's move in the
// patient's frame (mm, degrees, about a pivot landmark or its centroid) and the movements table.
// Everything it changes is a plan step posted to the session worker, like every other action.

#include <string>

#include "engine/scene_snapshot.h"
#include "session_worker.h"

namespace app {

class PlanPanel {
 public:
  // Draws the window at (x, y), w by h pixels, from the scene as it is now.
  void draw(const engine::SceneSnapshot& scene, engine::FragmentId selected, SessionWorker& worker, float x, float y,
            float w, float h);
  // A click on bone at point (world) of fragment: places the landmark while placing. True when it did.
  bool click(const engine::SceneSnapshot& scene, engine::FragmentId fragment, const engine::Vec3& point,
             SessionWorker& worker);
  void togglePlacing() { placing_ = !placing_; }
  // The distance between the last two landmarks placed, as a measurement step.
  void measureLastTwo(SessionWorker& worker);

 private:
  void drawMove(const engine::SceneSnapshot& scene, engine::FragmentId selected, SessionWorker& worker);

  bool placing_ = false;
  std::string name_ = "N";
  std::string last_, beforeLast_;  // the names of the last two landmarks placed
  float mm_[3] = {0.0f, 0.0f, 0.0f};   // anterior, superior, left
  float deg_[3] = {0.0f, 0.0f, 0.0f};  // pitch, roll, yaw
  std::string pivot_;                  // "" : the centroid
};

}  // namespace app
