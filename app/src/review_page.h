#pragma once
// The review page: DIR/index.html that a colleague without skullcut opens in any browser, offline. The
// tables (movements, measurements before and after, landmarks, every cut's report) and the images are
// plain HTML; the 3D scene is drawn by three.js from review-data.js, all of it kept beside the page.

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/scene_snapshot.h"

namespace app {

struct ReviewInput {
  std::string title;
  std::shared_ptr<const engine::SceneSnapshot> scene;
  nlohmann::ordered_json planning;  // planningJson()'s landmarks, measurements, movements
  nlohmann::ordered_json steps;     // the steps' reports: every cut's is shown
  std::vector<std::string> images;  // PNG files in the page's folder, in order
};

// The three.js bundle the page uses: $SKULLCUT_THREE_JS, else the one scripts/setup.sh built.
std::string threeJsPath();

// Writes DIR/index.html, DIR/review-data.js, DIR/viewer.js and DIR/three.iife.min.js (each atomically).
// Throws IoError naming what is missing (three.js not installed) before anything is written.
void writeReviewPage(const std::string& dir, const ReviewInput& input);

}  // namespace app
