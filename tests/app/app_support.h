#pragma once
// Running the real skullcut binary from the app tests (SKULLCUT_EXE is defined for them only).

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace test {

struct Result {
  int code;
  std::string out, err;
};

// A JSON file the binary wrote (report.json, status.json).
inline nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// Runs skullcut with args (shell-quoted by the caller), capturing stdout and stderr.
inline Result skullcut(const std::string& args, const std::string& dir) {
  const std::string out = dir + "/stdout.txt", err = dir + "/stderr.txt";
  const std::string cmd = std::string(SKULLCUT_EXE) + " " + args + " >" + out + " 2>" + err;
  const int status = std::system(cmd.c_str());
  auto slurp = [](const std::string& path) {
    std::ifstream f(path);
    return std::string((std::istreambuf_iterator<char>(f)), {});
  };
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

// The error lines of stderr (progress lines may precede them).
inline std::vector<std::string> errorLines(const std::string& s) {
  std::vector<std::string> errors;
  size_t start = 0;
  while (start < s.size()) {
    const size_t end = s.find('\n', start);
    const std::string line = s.substr(start, end - start);
    if (line.rfind("skullcut error: ", 0) == 0) errors.push_back(line);
    start = end == std::string::npos ? s.size() : end + 1;
  }
  return errors;
}

}  // namespace test
