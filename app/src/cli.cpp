#include "cli.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace app {

Args::Args(const std::string& verb, const std::vector<std::string>& argv, const std::vector<std::string>& valued,
           const std::vector<std::string>& flags)
    : verb_(verb) {
  auto known = [](const std::vector<std::string>& list, const std::string& s) {
    return std::find(list.begin(), list.end(), s) != list.end();
  };
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a == "--help" || a == "-h") {
      help_ = true;
    } else if (a.size() > 1 && a[0] == '-' && !(a.size() > 1 && (std::isdigit(a[1]) || a[1] == '.'))) {
      std::string name = a, inlineValue;
      bool hasInline = false;
      if (auto eq = a.find('='); eq != std::string::npos) {
        name = a.substr(0, eq);
        inlineValue = a.substr(eq + 1);
        hasInline = true;
      }
      if (known(valued, name)) {
        if (!hasInline && i + 1 >= argv.size()) throw UsageError(verb_ + ": " + name + " needs a value");
        values_[name] = hasInline ? inlineValue : argv[++i];
      } else if (known(flags, name) && !hasInline) {
        flags_[name] = true;
      } else {
        throw UsageError(verb_ + ": unknown option " + name + " (see skullcut " + verb_ + " --help)");
      }
    } else {
      positionals_.push_back(a);
    }
  }
}

std::optional<std::string> Args::value(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::string Args::required(const std::string& name) const {
  auto v = value(name);
  if (!v) throw UsageError(verb_ + ": " + name + " is required (see skullcut " + verb_ + " --help)");
  return *v;
}

static double parseNumber(const std::string& verb, const std::string& name, const std::string& text) {
  double x = 0;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(x))
    throw UsageError(verb + ": " + name + " wants a finite number, not '" + text + "'");
  return x;
}

double Args::number(const std::string& name, double fallback) const {
  auto v = value(name);
  return v ? parseNumber(verb_, name, *v) : fallback;
}

int Args::integer(const std::string& name, int fallback) const {
  auto v = value(name);
  if (!v) return fallback;
  int x = 0;
  auto [end, ec] = std::from_chars(v->data(), v->data() + v->size(), x);
  if (ec != std::errc() || end != v->data() + v->size())
    throw UsageError(verb_ + ": " + name + " wants an integer, not '" + *v + "'");
  return x;
}

glm::dvec3 Args::vec3(const std::string& name) const {
  const std::string text = required(name);
  glm::dvec3 r;
  size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    const size_t comma = text.find(',', start);
    if ((i < 2) != (comma != std::string::npos))
      throw UsageError(verb_ + ": " + name + " wants X,Y,Z, not '" + text + "'");
    r[i] = parseNumber(verb_, name, text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    start = comma + 1;
  }
  return r;
}

std::string Args::positional(size_t i, const std::string& what) const {
  if (i >= positionals_.size()) throw UsageError(verb_ + ": " + what + " is missing (see skullcut " + verb_ + " --help)");
  return positionals_[i];
}

std::vector<Verb>& verbs() {
  static std::vector<Verb> list;
  return list;
}

static double nowMs() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
Stopwatch::Stopwatch() : start_(nowMs()) {}
double Stopwatch::ms() const { return nowMs() - start_; }
void Stopwatch::restart() { start_ = nowMs(); }

void progress(const std::string& verb, const std::string& message) {
  std::fprintf(stderr, "skullcut %s: %s\n", verb.c_str(), message.c_str());
  std::fflush(stderr);
}

engine::MeshFormat outputFormat(const Args& args, const std::string& input) {
  if (args.value("--format")) return engine::parseMeshFormat(*args.value("--format"));
  if (std::filesystem::exists(input)) return engine::meshFormatFromPath(input);
  return engine::MeshFormat::Ply;
}

void writeMeshesAsOne(const std::vector<std::pair<std::string, const engine::TriMesh*>>& outputs,
                      engine::MeshFormat format) {
  std::vector<std::string> temporaries;
  try {
    for (const auto& [path, mesh] : outputs) {
      temporaries.push_back(path + ".partial");
      engine::writeMesh(*mesh, temporaries.back(), format);
    }
  } catch (...) {
    for (const std::string& t : temporaries) std::filesystem::remove(t);
    throw;
  }
  for (size_t i = 0; i < outputs.size(); ++i) std::filesystem::rename(temporaries[i], outputs[i].first);
}

}  // namespace app
