#pragma once
// Reading a plan step's fields: each helper throws FieldError with what is wrong, which PlanSession::run
// turns into a StepError naming the step. Shared by plan.cpp and plan_surgeon.cpp.

#include <cmath>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include <glm/geometric.hpp>

#include "engine/mesh.h"

namespace app {

// A problem with one step's fields, turned into a StepError naming the step by run().
class FieldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline std::string str(const nlohmann::json& step, const char* key) {
  if (!step.contains(key)) throw FieldError(std::string("needs \"") + key + "\"");
  if (!step[key].is_string()) throw FieldError(std::string("\"") + key + "\" must be a string");
  return step[key].get<std::string>();
}

inline std::string strOr(const nlohmann::json& step, const char* key, const std::string& fallback) {
  return step.contains(key) ? str(step, key) : fallback;
}

inline double number(const nlohmann::json& step, const char* key, double fallback) {
  if (!step.contains(key)) return fallback;
  if (!step[key].is_number()) throw FieldError(std::string("\"") + key + "\" must be a number");
  const double v = step[key].get<double>();
  if (!std::isfinite(v)) throw FieldError(std::string("\"") + key + "\" must be finite");
  return v;
}

inline engine::Vec3 vec3(const nlohmann::json& step, const char* key) {
  if (!step.contains(key)) throw FieldError(std::string("needs \"") + key + "\": [x, y, z]");
  const nlohmann::json& v = step[key];
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
    throw FieldError(std::string("\"") + key + "\" must be [x, y, z]");
  const engine::Vec3 out(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  if (!std::isfinite(out.x) || !std::isfinite(out.y) || !std::isfinite(out.z))
    throw FieldError(std::string("\"") + key + "\" must be finite");
  return out;
}

inline engine::Vec3 direction(const nlohmann::json& step, const char* key) {
  const engine::Vec3 d = vec3(step, key);
  if (!(glm::length(d) > 1e-12)) throw FieldError(std::string("\"") + key + "\" must not be zero");
  return d;
}

}  // namespace app
