#pragma once
// The suites of `skullcut bench`: each registers itself from its own source file (bench_*.cpp or
// verb_bench.cpp) and returns one JSON object with at least {"bench": NAME, ...}.

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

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

}  // namespace app
