#pragma once
// The interactive workbench: Dear ImGui + GLFW over the shared renderer, with the tool palette (grab,
// plane, blade), the scene outliner, the last cut's report, a force plot, history, files and help.
// Every user action becomes a plan step run by a SessionWorker, so a session saves as a plan and
// replays headless to the same result.

#include <string>

namespace app {

struct WorkbenchOptions {
  std::string input = "skull";  // a mesh, a CT volume (meshed at iso), a plan (.json) or a scene (.glb)
  double iso = 0.0;             // for CT volumes; 0: the default skull's for skull-ct, else required
  bool isoAuto = false;         // the iso from the histogram (Otsu's bone threshold) instead
  std::string series;           // the DICOM series (number or UID); "": the bone CT series
  int width = 1400, height = 900;
  int frames = 0;               // > 0: draw this many frames and exit (scripts, frame-time figures)
  std::string autosave;         // "" : beside the input (or in the cache for named inputs)
  enum class Restore { Ask, Yes, No } restore = Restore::Ask;
  std::string status;           // a JSON of the fragments after every change ("" none)
  std::string screenshotDir = ".";  // where F12 writes screenshot-N.png
  // The haptic device the servo loop runs on, by name (haptic/device_registry.h): mouse (the proxy the
  // cursor drives), null, spacemouse, touch, falcon, plugin:PATH.so. One that is not available (not
  // plugged in, its backend not in this build, a plugin refused) falls back to the mouse, saying so on
  // the status line and on stderr.
  std::string device = "mouse";
};

// Returns the exit code. Throws std::runtime_error when no window can be opened. options.device must be
// a name haptic::isDeviceName() knows (the verb checks it).
int runWorkbench(const WorkbenchOptions& options);

}  // namespace app
