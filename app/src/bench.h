#pragma once
// The suites of `skullcut bench`: each registers itself from its own source file (bench_*.cpp or
// verb_bench.cpp) and returns one JSON object with at least {"bench": NAME, ...}.

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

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

// Median wall time of `repetitions` runs, in ms.
double medianMs(int repetitions, const std::function<void()>& run);

// The CT skull meshed on a grid^3 resampling of the CT at the default iso: 330 gives ~1.03M triangles,
// the size the issues' targets are stated for.
engine::TriMesh ctSkullMesh(int grid);

}  // namespace app
