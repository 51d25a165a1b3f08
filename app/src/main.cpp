// skullcut: a workbench for planning craniofacial surgery. `skullcut --help` lists the verbs; each
// verb lives in its own verb_*.cpp and registers itself. Errors end as one line on stderr.

#include <malloc.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "cli.h"

namespace {

void printHelp() {
  std::printf(
      "skullcut - plan craniofacial surgery: mesh a CT, cut the skull, move the segments, export the plan\n\n"
      "usage: skullcut [FILE]          the interactive workbench (on the default skull without FILE)\n"
      "       skullcut VERB [ARGS]     (skullcut VERB --help for each verb)\n\n");
  std::vector<app::Verb> sorted = app::verbs();
  std::sort(sorted.begin(), sorted.end(), [](const app::Verb& a, const app::Verb& b) { return a.name < b.name; });
  for (const app::Verb& v : sorted) std::printf("  %-10s %s\n", v.name.c_str(), v.summary.c_str());
  std::printf(
      "\nNamed inputs, usable wherever a file is asked for:\n"
      "  skull      the default skull: libcgal-demo's real CT meshed at iso 2.9 (cached after first use)\n"
      "  skull-ct   that CT volume (64^3, ~3.9 mm voxels)\n"
      "  phantom    the procedural skull phantom (outer and inner table, orbits, jaw)\n");
}

}  // namespace

int main(int argc, char** argv) {
  // A session cuts a million-triangle skull again and again. By default glibc gives a large freed block
  // back to the kernel (mmap above 128 KiB to 32 MiB, trimming the heap top above 128 KiB), and the next
  // cut faults every page of its working arrays in again: 6 of the 35 ms of a 1M middle plane cut.
  // Freed memory stays in the process instead (blocks above 32 MiB, whole meshes, are still mapped).
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  std::vector<std::string> args(argv + 1, argv + argc);
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h" || args[0] == "help")) {
    printHelp();
    return 0;
  }
  // No verb: the workbench, on the default skull or on the file given (skullcut FILE).
  const auto& list = app::verbs();
  auto isVerb = [&](const std::string& name) {
    return std::any_of(list.begin(), list.end(), [&](const app::Verb& v) { return v.name == name; });
  };
  if (args.empty() || (!isVerb(args[0]) && (std::filesystem::exists(args[0]) || args[0] == "skull" ||
                                            args[0] == "phantom" || args[0] == "skull-ct" || args[0][0] == '-')))
    args.insert(args.begin(), "workbench");
  const std::string verbName = args[0];
  auto it = std::find_if(list.begin(), list.end(), [&](const app::Verb& v) { return v.name == verbName; });
  if (it == list.end()) {
    std::fprintf(stderr, "skullcut error: unknown verb '%s' (skullcut --help lists them)\n", verbName.c_str());
    return 2;
  }
  args.erase(args.begin());
  if (std::find(args.begin(), args.end(), "--help") != args.end() ||
      std::find(args.begin(), args.end(), "-h") != args.end()) {
    std::printf("%s", (it->usageFn ? it->usageFn() : it->usage).c_str());
    return 0;
  }
  try {
    return it->run(args);
  } catch (const app::UsageError& e) {
    std::fprintf(stderr, "skullcut error: %s\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "skullcut error: %s: out of memory\n", verbName.c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skullcut error: %s: %s\n", verbName.c_str(), e.what());
    return 1;
  }
}
