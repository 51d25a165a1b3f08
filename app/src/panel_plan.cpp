#include "panel_plan.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>

#include "engine/planning.h"

namespace app {

using nlohmann::json;

namespace {

// The next name to offer after one was placed: the next cephalometric name, else the same with a number.
std::string nextName(const engine::SceneSnapshot& scene, const std::string& placed) {
  const auto& names = engine::cephalometricNames();
  const auto at = std::find(names.begin(), names.end(), placed);
  if (at != names.end())
    for (auto it = at + 1; it != names.end(); ++it)
      if (!scene.findLandmark(*it)) return *it;
  for (int i = 2;; ++i) {
    const std::string name = placed + " " + std::to_string(i);
    if (!scene.findLandmark(name)) return name;
  }
}

std::string valueText(const std::optional<double>& v, const char* unit) {
  if (!v) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.2f %s", *v, unit);
  return buf;
}

}  // namespace

bool PlanPanel::click(const engine::SceneSnapshot& scene, engine::FragmentId fragment, const engine::Vec3& point,
                      SessionWorker& worker) {
  const engine::FragmentState* f = scene.find(fragment);
  if (!placing_ || !f || name_.empty()) return false;
  worker.post({{"op", "landmark"}, {"name", name_}, {"point", {point.x, point.y, point.z}}, {"fragment", f->name}});
  beforeLast_ = last_;
  last_ = name_;
  name_ = nextName(scene, name_);
  return true;
}

void PlanPanel::measureLastTwo(SessionWorker& worker) {
  if (last_.empty() || beforeLast_.empty()) return;
  worker.post({{"op", "measure"}, {"name", beforeLast_ + "-" + last_}, {"distance", {beforeLast_, last_}}});
}

void PlanPanel::drawMove(const engine::SceneSnapshot& scene, engine::FragmentId selected, SessionWorker& worker) {
  const engine::FragmentState* f = scene.find(selected);
  if (!f) {
    ImGui::TextDisabled("select a fragment to move it");
    return;
  }
  ImGui::Text("Move %s in the patient's frame", f->name.c_str());
  ImGui::InputFloat3("ant sup left mm", mm_, "%.2f");
  ImGui::InputFloat3("pitch roll yaw", deg_, "%.2f");
  if (ImGui::BeginCombo("pivot", pivot_.empty() ? "centroid" : pivot_.c_str())) {
    if (ImGui::Selectable("centroid", pivot_.empty())) pivot_.clear();
    for (const engine::Landmark& l : scene.landmarks)
      if (ImGui::Selectable(l.name.c_str(), pivot_ == l.name)) pivot_ = l.name;
    ImGui::EndCombo();
  }
  if (ImGui::Button("Apply move")) {
    json step = {{"op", "move"},      {"fragment", f->name}, {"anterior", mm_[0]}, {"superior", mm_[1]},
                 {"left", mm_[2]},    {"pitch", deg_[0]},    {"roll", deg_[1]},    {"yaw", deg_[2]}};
    if (!pivot_.empty()) step["pivot"] = pivot_;
    worker.post(step);
    std::fill(std::begin(mm_), std::end(mm_), 0.0f);
    std::fill(std::begin(deg_), std::end(deg_), 0.0f);
  }
}

void PlanPanel::draw(const engine::SceneSnapshot& scene, engine::FragmentId selected, SessionWorker& worker, float x,
                     float y, float w, float h) {
  ImGui::SetNextWindowPos(ImVec2(x, y), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(w, h), ImGuiCond_Always);
  ImGui::Begin("Plan", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize);
  ImGui::Checkbox("place landmarks by clicking (L)", &placing_);
  ImGui::SetNextItemWidth(120.0f);
  if (ImGui::BeginCombo("##names", name_.c_str())) {
    for (const std::string& n : engine::cephalometricNames())
      if (ImGui::Selectable(n.c_str(), n == name_)) name_ = n;
    ImGui::EndCombo();
  }
  ImGui::SameLine();
  ImGui::SetNextItemWidth(120.0f);
  ImGui::InputText("name", &name_);
  for (const engine::Landmark& l : scene.landmarks) {
    const engine::FragmentState* f = scene.find(l.fragment);
    ImGui::BulletText("%s on %s", l.name.c_str(), f ? f->name.c_str() : "?");
  }
  if (!last_.empty() && !beforeLast_.empty() && ImGui::SmallButton(("measure " + beforeLast_ + "-" + last_ + " (M)").c_str()))
    measureLastTwo(worker);

  ImGui::Separator();
  ImGui::TextUnformatted("Measurements: at load, now");
  for (const engine::Measurement& m : scene.measurements) {
    const char* unit = engine::unitOf(m.kind);
    ImGui::Text("%s  %s  %s", m.name.c_str(), valueText(engine::evaluate(scene, m, true), unit).c_str(),
                valueText(engine::evaluate(scene, m), unit).c_str());
  }
  ImGui::Separator();
  ImGui::TextUnformatted("Move");
  drawMove(scene, selected, worker);
  ImGui::Separator();
  ImGui::TextUnformatted("Movements (ant sup left mm, pitch roll yaw deg)");
  for (const engine::Movement& m : engine::movements(scene))
    ImGui::Text("%s  %.2f %.2f %.2f  %.2f %.2f %.2f", m.fragment.c_str(), m.anteriorMm, m.superiorMm, m.leftMm,
                m.angles.pitch, m.angles.roll, m.angles.yaw);
  ImGui::End();
}

}  // namespace app
