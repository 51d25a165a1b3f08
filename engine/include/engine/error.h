#pragma once
// Typed errors of the geometry core. The command line turns them into one line on stderr and a
// non-zero exit; the workbench shows them in its status line and keeps the scene.

#include <stdexcept>
#include <string>

namespace engine {

// A file that cannot be read or written: missing, truncated, malformed, out of range.
// what() names the file and the problem in one line.
class IoError : public std::runtime_error {
 public:
  IoError(const std::string& path, const std::string& problem) : std::runtime_error(path + ": " + problem) {}
};

// Geometry an algorithm cannot work on (non-manifold, open where closed is needed, empty...).
class GeometryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace engine
