#pragma once
// The suites of `skullcut bench`: each registers itself from its own source file (bench_*.cpp or
// verb_bench.cpp) and returns one JSON object with at least {"bench": NAME, ...}.

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cut/plane_cut.h"
#include "engine/mesh.h"

namespace app {

struct BenchSuite {
  std::string name;     // "plane", "ct", "contour", "haptics", "render"
  std::string summary;  // one line for `skullcut bench --help`
  std::function<nlohmann::ordered_json(int repetitions)> run;
};

std::vector<BenchSuite>& benchSuites();
struct RegisterBenchSuite {
  explicit RegisterBenchSuite(BenchSuite s) { benchSuites().push_back(std::move(s)); }
};

// The --device of `skullcut bench` (haptic/device_registry.h): the device the haptics suite's servo loop
// reads and writes in every period; empty (the default): none, the period is the collision step alone.
std::string& benchHapticDevice();

// Median wall time of `repetitions` runs, in ms.
double medianMs(int repetitions, const std::function<void()>& run);

// The CT skull meshed on a grid^3 resampling of the CT at the default iso: 330 gives ~1.03M triangles,
// the size the issues' targets are stated for.
engine::TriMesh ctSkullMesh(int grid);

// The plane bench's planes on mesh: across the longest axis of its bounding box, tilted by 0.1 and 0.05
// about the other two, through the middle of the box, or 5% of that axis from its end (a small piece).
cut::Plane benchCutPlane(const engine::TriMesh& mesh, bool smallPiece);

}  // namespace app
