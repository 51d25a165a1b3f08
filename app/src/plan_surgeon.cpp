// The surgeon's plan steps: landmarks snapped to bone, measurements between them, the patient's frame,
// moves in anterior/superior/left mm and pitch/roll/yaw degrees about a pivot, mirroring across the
// midsagittal plane. The quantities are engine/planning.h's; here they are read from and written to JSON.

#include <map>

#include "engine/planning.h"
#include "plan.h"
#include "plan_fields.h"

namespace app {

using nlohmann::json;
using nlohmann::ordered_json;

namespace {

json toJson(const engine::Vec3& v) { return json::array({v.x, v.y, v.z}); }

const char* kFrameKeys[] = {"anterior", "superior", "left", "pitch", "roll", "yaw", "pivot"};

// A plane field: a frame plane's name, or {"point", "normal"} in the world.
void readPlane(const json& step, engine::Measurement& m) {
  if (!step.contains("plane")) {
    m.plane = "midsagittal";
    return;
  }
  const json& p = step["plane"];
  if (p.is_string()) {
    m.plane = p.get<std::string>() == "frankfort" ? "axial" : p.get<std::string>();
    if (m.plane != "midsagittal" && m.plane != "axial" && m.plane != "coronal")
      throw FieldError("\"plane\" is midsagittal, axial (frankfort), coronal or {\"point\", \"normal\"}");
    return;
  }
  if (!p.is_object()) throw FieldError("\"plane\" is a frame plane's name or {\"point\", \"normal\"}");
  m.plane.clear();
  m.given = {vec3(p, "point"), glm::normalize(direction(p, "normal"))};
}

// The landmark names a measurement's field holds: count of them, each a landmark of the scene.
std::vector<std::string> landmarkNames(const json& field, size_t count, const char* key) {
  std::vector<std::string> out;
  if (field.is_string() && count == 1) return {field.get<std::string>()};
  if (!field.is_array() || field.size() != count)
    throw FieldError(std::string("\"") + key + "\" names " + std::to_string(count) + " landmarks");
  for (const json& n : field) {
    if (!n.is_string()) throw FieldError(std::string("\"") + key + "\" holds landmark names");
    out.push_back(n.get<std::string>());
  }
  return out;
}

engine::Measurement readMeasurement(const json& step) {
  engine::Measurement m;
  m.name = str(step, "name");
  const int kinds = int(step.contains("distance")) + int(step.contains("angle")) + int(step.contains("to_plane"));
  if (step.contains("distance")) {
    m.kind = engine::MeasurementKind::Distance;
    m.landmarks = landmarkNames(step["distance"], 2, "distance");
  } else if (step.contains("angle")) {
    m.kind = engine::MeasurementKind::Angle;
    m.landmarks = landmarkNames(step["angle"], 3, "angle");
  } else if (step.contains("to_plane")) {
    m.kind = engine::MeasurementKind::ToPlane;
    m.landmarks = landmarkNames(step["to_plane"], 1, "to_plane");
    readPlane(step, m);
  }
  if (kinds != 1) throw FieldError("a measurement is one of \"distance\": [A, B], \"angle\": [A, B, C], \"to_plane\": A");
  return m;
}

ordered_json valueJson(const std::optional<double>& v) { return v ? ordered_json(*v) : ordered_json(nullptr); }

}  // namespace

bool PlanSession::isFrameMove(const json& step) {
  for (const char* k : kFrameKeys)
    if (step.contains(k)) return true;
  return false;
}

ordered_json PlanSession::runFrameMove(const json& step) {
  const engine::FragmentId id = fragmentOf(step);
  if (step.contains("translate") || step.contains("rotate"))
    throw FieldError("a move is given in the world (\"translate\", \"rotate\") or in the patient's frame, not both");
  const engine::SceneSnapshot& s = scene_.current();
  const engine::FragmentState& f = scene_.fragment(id);
  engine::Vec3 pivot = f.pose.apply(engine::centroid(f.geometry->mesh()));
  std::optional<engine::Vec3> reference;
  const std::string pivotName = strOr(step, "pivot", "");
  if (!pivotName.empty()) {
    const engine::Landmark* l = s.findLandmark(pivotName);
    if (!l) throw FieldError("no landmark named '" + pivotName + "' to pivot about");
    pivot = *engine::landmarkWorld(s, *l);
    reference = l->fragment == id ? l->local : f.pose.inverse().apply(pivot);
  }
  const engine::FrameAngles angles{number(step, "pitch", 0.0), number(step, "roll", 0.0), number(step, "yaw", 0.0)};
  const engine::Pose pose = engine::movedInFrame(f.pose, s.patientFrame(), pivot, angles, number(step, "anterior", 0.0),
                                                 number(step, "superior", 0.0), number(step, "left", 0.0));
  const std::string name = f.name;
  scene_.moveFragment(id, pose, reference, pivotName, "move " + name);
  const engine::Movement m = engine::movementOf(scene_.current(), scene_.fragment(id));
  return {{"fragment", name},
          {"pivot", pivotName.empty() ? "centroid" : pivotName},
          {"pivot_point", toJson(pivot)},
          {"since_made", {{"anterior_mm", m.anteriorMm}, {"superior_mm", m.superiorMm}, {"left_mm", m.leftMm},
                          {"pitch_deg", m.angles.pitch}, {"roll_deg", m.angles.roll}, {"yaw_deg", m.angles.yaw}}}};
}

ordered_json PlanSession::runPlanningOp(const json& step, const std::string& op) {
  if (op == "landmark") {
    const std::string name = str(step, "name");
    const engine::Vec3 given = vec3(step, "point");
    const engine::FragmentId only = step.contains("fragment") ? fragmentOf(step) : 0;
    const engine::Landmark l = scene_.placeLandmark(name, given, only, "landmark " + name);
    const engine::Vec3 at = *engine::landmarkWorld(scene_.current(), l);
    return {{"name", name}, {"fragment", scene_.fragment(l.fragment).name}, {"point", toJson(at)},
            {"given", toJson(given)}, {"snapped_mm", glm::length(at - given)}};
  }
  if (op == "measure") {
    const engine::Measurement m = readMeasurement(step);
    scene_.setMeasurement(m, "measure " + m.name);
    const engine::SceneSnapshot& s = scene_.current();
    return {{"name", m.name}, {"kind", engine::kindName(m.kind)}, {"unit", engine::unitOf(m.kind)},
            {"initial", valueJson(engine::evaluate(s, m, true))}, {"value", valueJson(engine::evaluate(s, m))}};
  }
  if (op == "frame") {
    if (!step.contains("landmarks") || !step["landmarks"].is_object())
      throw FieldError("needs \"landmarks\": {\"PoL\": name, \"PoR\": name, \"OrL\": name, \"N\": name, \"S\": name}");
    std::map<std::string, engine::Vec3> at;
    for (const char* role : {"PoL", "PoR", "OrL", "N", "S"}) {
      const std::string name = str(step["landmarks"], role);
      const engine::Landmark* l = scene_.current().findLandmark(name);
      if (!l) throw FieldError("no landmark named '" + name + "' (for " + role + ")");
      at[role] = *engine::landmarkWorld(scene_.current(), *l);
    }
    const engine::PatientFrame frame = engine::frameFromLandmarks(at["PoL"], at["PoR"], at["OrL"], at["N"], at["S"]);
    scene_.setFrame(frame, "frame from landmarks");
    return {{"origin", toJson(frame.origin)}, {"anterior", toJson(frame.anterior)}, {"left", toJson(frame.left)},
            {"superior", toJson(frame.superior)}};
  }
  if (op == "move") return runFrameMove(step);
  if (op == "mirror") {
    const engine::FragmentId id = fragmentOf(step);
    engine::FramePlane plane = scene_.current().patientFrame().midsagittal();
    if (step.contains("plane")) {
      const json& p = step["plane"];
      if (!p.is_object()) throw FieldError("\"plane\" is {\"point\", \"normal\"} (default: the midsagittal plane)");
      plane = {vec3(p, "point"), glm::normalize(direction(p, "normal"))};
    }
    const std::string as = strOr(step, "as", "");
    const std::string from = scene_.fragment(id).name;
    const engine::FragmentId made = scene_.mirror(id, plane, as, "mirror " + from + (as.empty() ? "" : " as " + as));
    const engine::FragmentState& f = scene_.fragment(made);
    return {{"fragment", from}, {"as", f.name}, {"plane", {{"point", toJson(plane.point)}, {"normal", toJson(plane.normal)}}},
            {"volume", f.geometry->volume()}};
  }
  throw FieldError("unknown op '" + op + "'");
}

ordered_json planningJson(const engine::SceneSnapshot& s) {
  ordered_json landmarks = ordered_json::array(), measurements = ordered_json::array(), movements = ordered_json::array();
  for (const engine::Landmark& l : s.landmarks) {
    const engine::FragmentState* f = s.find(l.fragment);
    if (!f) continue;
    landmarks.push_back({{"name", l.name}, {"fragment", f->name}, {"point", toJson(f->pose.apply(l.local))}});
  }
  for (const engine::Measurement& m : s.measurements)
    measurements.push_back({{"name", m.name}, {"kind", engine::kindName(m.kind)}, {"unit", engine::unitOf(m.kind)},
                            {"initial", valueJson(engine::evaluate(s, m, true))}, {"value", valueJson(engine::evaluate(s, m))}});
  for (const engine::Movement& m : engine::movements(s))
    movements.push_back({{"fragment", m.fragment}, {"anterior_mm", m.anteriorMm}, {"superior_mm", m.superiorMm},
                         {"left_mm", m.leftMm}, {"pitch_deg", m.angles.pitch}, {"roll_deg", m.angles.roll},
                         {"yaw_deg", m.angles.yaw}});
  return {{"landmarks", landmarks}, {"measurements", measurements}, {"movements", movements}};
}

}  // namespace app
