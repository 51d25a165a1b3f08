#pragma once
// The command line's small parser and the verb registry. A verb gets its arguments after the verb
// name; usage errors throw UsageError (exit 2), everything else that goes wrong exits 1 with one line.

#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "engine/mesh.h"
#include "engine/mesh_io.h"

namespace app {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Options are "--name value", "-o value" or flags ("--json"); the rest are positionals in order.
class Args {
 public:
  // valued: option names that take a value; flags: names that do not. Anything else is a UsageError.
  Args(const std::string& verb, const std::vector<std::string>& argv, const std::vector<std::string>& valued,
       const std::vector<std::string>& flags);

  bool flag(const std::string& name) const { return flags_.count(name) > 0; }
  std::optional<std::string> value(const std::string& name) const;
  std::string required(const std::string& name) const;
  double number(const std::string& name, double fallback) const;
  int integer(const std::string& name, int fallback) const;
  glm::dvec3 vec3(const std::string& name) const;  // "X,Y,Z"
  const std::vector<std::string>& positionals() const { return positionals_; }
  std::string positional(size_t i, const std::string& what) const;
  bool help() const { return help_; }

 private:
  std::string verb_;
  std::map<std::string, std::string> values_;
  std::map<std::string, bool> flags_;
  std::vector<std::string> positionals_;
  bool help_ = false;
};

struct Verb {
  std::string name;
  std::string summary;  // one line for `skullcut --help`
  std::string usage;    // the full text for `skullcut VERB --help`
  std::function<int(const std::vector<std::string>&)> run;
  std::function<std::string()> usageFn = nullptr;  // when set, builds the usage text at --help time
};

// Verbs register themselves from their own source files.
std::vector<Verb>& verbs();
struct RegisterVerb {
  explicit RegisterVerb(Verb v) { verbs().push_back(std::move(v)); }
};

// The format of the meshes a cut verb writes: --format when given, else the input file's, else PLY
// (a named input such as "skull" has no file).
engine::MeshFormat outputFormat(const Args& args, const std::string& input);

// Writes every mesh to its path, all or none: each goes to PATH.partial first, and only when all are
// written are they renamed into place. On failure the partial files are removed and the error rethrown.
void writeMeshesAsOne(const std::vector<std::pair<std::string, const engine::TriMesh*>>& outputs,
                      engine::MeshFormat format);

// Milliseconds since start, for the phase lines printed on stderr.
class Stopwatch {
 public:
  Stopwatch();
  double ms() const;
  void restart();

 private:
  double start_;
};

// "skullcut VERB: message" on stderr: progress for long work.
void progress(const std::string& verb, const std::string& message);

}  // namespace app
