#include "plan.h"

#include <cmath>
#include <filesystem>

#include "cli.h"
#include "ct_input.h"
#include "cut/mesh_repair.h"
#include "cut/scene_cut.h"
#include "engine/default_data.h"
#include "engine/error.h"
#include "engine/file_write.h"
#include "engine/isosurface.h"
#include "engine/mesh_io.h"
#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"
#include "engine/scene_io.h"
#include "engine/volume_io.h"
#include "plan_fields.h"
#include "reports.h"

namespace app {

namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;

namespace {

json toJson(const engine::Vec3& v) { return json::array({v.x, v.y, v.z}); }

ordered_json fragmentJson(const engine::FragmentState& f) {
  const engine::MeshAdjacency adjacency(f.geometry->mesh());
  const glm::dquat q = f.pose.rotation;
  return {{"name", f.name},
          {"origin", f.origin},
          {"triangles", f.geometry->mesh().nTriangles()},
          {"closed", adjacency.isClosed()},
          {"manifold", adjacency.isManifold()},
          {"volume", f.geometry->volume()},
          {"visible", f.visible},
          {"pose", {{"rotation_wxyz", {q.w, q.x, q.y, q.z}}, {"translation", toJson(f.pose.translation)}}}};
}

std::pair<int, int> imageSize(const json& step) {
  if (!step.contains("size")) return {1280, 960};
  const json& s = step["size"];
  if (!s.is_array() || s.size() != 2 || !s[0].is_number_integer() || !s[1].is_number_integer())
    throw FieldError("\"size\" must be [width, height]");
  const int w = s[0].get<int>(), h = s[1].get<int>();
  if (w < 16 || h < 16 || w > 8192 || h > 8192) throw FieldError("\"size\" wants 16 to 8192 pixels a side");
  return {w, h};
}

}  // namespace

PlanSession::PlanSession(std::string outputDir, std::string baseDir, engine::SnapshotChannel* channel)
    : outputDir_(std::move(outputDir)), baseDir_(std::move(baseDir)), scene_(channel) {}

PlanSession::~PlanSession() {
  if (context_) context_->makeCurrent();
  renderer_.reset();
}

std::string PlanSession::outputPath(const std::string& file) const {
  if (file.empty() || file.find("..") != std::string::npos || fs::path(file).is_absolute())
    throw FieldError("\"file\" must be a plain name inside the output folder (got '" + file + "')");
  return (fs::path(outputDir_) / file).string();
}

std::string PlanSession::inputPath(const std::string& file) const {
  if (fs::path(file).is_absolute() || (engine::isNamedInput(file) && !fs::exists(fs::path(baseDir_) / file))) return file;
  return (fs::path(baseDir_) / file).string();
}

engine::FragmentId PlanSession::fragmentOf(const json& step) const {
  const std::string name = str(step, "fragment");
  const engine::FragmentState* f = scene_.current().findByName(name);
  if (!f) {
    std::string known;
    for (const engine::FragmentState& g : scene_.current().fragments) known += (known.empty() ? "" : ", ") + g.name;
    throw FieldError("no fragment named '" + name + "' (the scene has: " + (known.empty() ? "nothing" : known) + ")");
  }
  return f->id;
}

json PlanSession::plan() const {
  json steps = json::array();
  for (const json& s : applied_) steps.push_back(s);
  return {{"skullcut_plan", 1}, {"steps", steps}};
}

void PlanSession::undo() {
  if (!scene_.canUndo() || applied_.empty()) return;
  scene_.undo();
  undone_.push_back(applied_.back());
  applied_.pop_back();
}

void PlanSession::redo() {
  if (!scene_.canRedo() || undone_.empty()) return;
  scene_.redo();
  applied_.push_back(undone_.back());
  undone_.pop_back();
}

engine::Image PlanSession::render(const engine::Camera& camera, const engine::Overlay& overlay, int width, int height) {
  if (!context_) {
    context_ = std::make_unique<engine::OffscreenContext>(width, height);
    renderer_ = std::make_unique<engine::Renderer>(&engine::OffscreenContext::procAddress);
  } else if (context_->width() != width || context_->height() != height) {
    context_->resize(width, height);
  }
  context_->makeCurrent();
  renderer_->draw(scene_.current(), camera, overlay, width, height, {scene_.selected()});
  return renderer_->readPixels(width, height);
}

ordered_json PlanSession::run(const json& step) {
  const size_t index = ++stepsRun_;
  std::string op = "?";
  try {
    if (!step.is_object()) throw FieldError("a step must be a JSON object");
    op = str(step, "op");
    const size_t historyBefore = scene_.undoLabels().size();
    Stopwatch clock;
    ordered_json report = runOp(step, op);
    report["ms"] = clock.ms();
    if (scene_.undoLabels().size() > historyBefore) {
      applied_.push_back(step);
      undone_.clear();
    }
    ordered_json entry = {{"step", index}, {"op", op}};
    for (auto it = report.begin(); it != report.end(); ++it) entry[it.key()] = it.value();
    reports_.push_back(entry);
    return entry;
  } catch (const std::exception& e) {
    std::string what = "step " + std::to_string(index) + " (" + op;
    if (step.is_object() && step.contains("fragment") && step["fragment"].is_string())
      what += " of '" + step["fragment"].get<std::string>() + "'";
    throw StepError(what + "): " + e.what());
  }
}

ordered_json PlanSession::runOp(const json& step, const std::string& op) {
  if (op == "landmark" || op == "measure" || op == "frame" || op == "mirror" || (op == "move" && isFrameMove(step)))
    return runPlanningOp(step, op);
  if (op == "load") {
    const std::string input = str(step, "input");
    const std::string path = inputPath(input);
    engine::LoadedScene loaded;
    std::vector<std::string> notes;  // which DICOM series was read and why, repairs, the iso found
    const bool isVolume = (input == "skull-ct" && !fs::exists(path)) || (fs::exists(path) && engine::isVolumePath(path));
    if (isVolume || step.contains("iso")) {
      const bool isoAuto = step.contains("iso") && step["iso"] == "auto";
      double iso = isoAuto ? 0.0 : number(step, "iso", input == "skull-ct" ? engine::kDefaultSkullIso : NAN);
      if (std::isnan(iso)) throw FieldError("a CT volume needs \"iso\" (a number, or \"auto\")");
      const int upsample = int(number(step, "upsample", 1));
      if (upsample < 1 || upsample > 8) throw FieldError("\"upsample\" wants 1 to 8");
      std::string series;  // a DICOM SeriesNumber or SeriesInstanceUID; "" picks the bone CT series
      if (step.contains("series") && step["series"].is_number_integer()) series = std::to_string(step["series"].get<int>());
      else if (step.contains("series")) series = str(step, "series");
      CtInput ct = loadCtInput(path, series);
      engine::Volume v = std::move(ct.volume);
      notes = ct.notes;
      if (isoAuto) {
        const IsoChoice choice = chooseIso("auto", 0.0, v);
        iso = choice.iso;
        notes.push_back(choice.note);
      }
      if (upsample > 1) v = engine::resampleTrilinear(v, (v.nx - 1) * upsample + 1, (v.ny - 1) * upsample + 1, (v.nz - 1) * upsample + 1);
      engine::TriMesh mesh = engine::extractIsosurface(v, {iso, 2});
      if (mesh.empty()) throw engine::GeometryError("no voxel reaches iso value " + std::to_string(iso));
      engine::NewFragment f;
      f.name = fs::path(input).stem().string();
      f.origin = input;
      f.geometry = engine::FragmentGeometry::make(std::move(mesh));
      loaded.fragments.push_back(std::move(f));
    } else {
      loaded = engine::loadSceneInput(path);
    }
    if (step.contains("name")) {
      if (loaded.fragments.size() != 1) throw FieldError("\"name\" names one fragment; the file holds " + std::to_string(loaded.fragments.size()));
      loaded.fragments[0].name = str(step, "name");
    }
    // One step for the whole file (a glTF scene may hold many fragments).
    std::vector<engine::NewFragment> fragments;
    for (engine::NewFragment& f : loaded.fragments) {
      if (scene_.current().findByName(f.name)) throw FieldError("a fragment named '" + f.name + "' exists already");
      fragments.push_back(f);
    }
    const std::vector<engine::FragmentId> ids = scene_.replace(0, std::move(fragments), "load " + input);
    ordered_json list = ordered_json::array();
    for (engine::FragmentId id : ids) list.push_back(fragmentJson(scene_.fragment(id)));
    ordered_json report = {{"input", input}, {"fragments", list}};
    if (!notes.empty()) report["notes"] = notes;
    return report;
  }
  if (op == "cut-plane") {
    const engine::FragmentId id = fragmentOf(step);
    cut::PlaneCutParams params;
    params.rho = number(step, "rho", params.rho);
    if (!(params.rho > 0.0)) throw FieldError("\"rho\" must be positive");
    params.open = step.contains("open") && step["open"].is_boolean() && step["open"].get<bool>();
    const std::string grouping = strOr(step, "grouping", "separate");
    if (grouping != "separate" && grouping != "by-side") throw FieldError("\"grouping\" is separate or by-side");
    std::map<std::string, std::string> names;
    if (step.contains("names")) {
      if (!step["names"].is_object()) throw FieldError("\"names\" must map piece suffixes to names");
      for (auto it = step["names"].begin(); it != step["names"].end(); ++it) {
        if (!it.value().is_string()) throw FieldError("\"names\" values must be strings");
        names[it.key()] = it.value().get<std::string>();
      }
    }
    const cut::Plane plane{vec3(step, "point"), direction(step, "normal")};
    const cut::SceneCutResult r = cut::cutFragmentByPlane(
        scene_, id, plane, params, grouping == "by-side" ? cut::PieceGrouping::BySide : cut::PieceGrouping::Separate, names);
    ordered_json list = ordered_json::array();
    double measured = 0.0;  // each new fragment's volume, from its own mesh
    for (engine::FragmentId f : r.fragments) {
      list.push_back(fragmentJson(scene_.fragment(f)));
      measured += scene_.fragment(f).geometry->volume();
    }
    ordered_json report = {{"point", toJson(plane.point)}, {"normal", toJson(plane.normal)}, {"fragments", list}};
    if (!r.report.capped && !params.open) report["warnings"] = ordered_json::array({kOpenInputWarning});
    report["cut"] = planeCutReportJson(r.report, {}, measured);
    report["cut"]["timings_ms"] = r.report.timingsMs;
    return report;
  }
  if (op == "cut-contour") {
    const engine::FragmentId id = fragmentOf(step);
    cut::ContourCutParams params;
    params.tau = number(step, "tau", params.tau);
    if (!(params.tau > 0.0)) throw FieldError("\"tau\" must be positive");
    params.closeDistance = number(step, "close", params.closeDistance);
    params.solid = step.contains("solid") && step["solid"].is_boolean() && step["solid"].get<bool>();
    std::vector<engine::Vec3> polyline;
    engine::Vec3 inward(0.0);
    if (step.contains("circle")) {
      // A circle traced on the surface: around a point (taken to the surface), in its tangent plane,
      // every point taken to the closest surface point, as a blade tip drawn around would be.
      const json& c = step["circle"];
      if (!c.is_object()) throw FieldError("\"circle\" is {\"around\": [x, y, z], \"radius\": mm, \"points\": n}");
      const double radius = number(c, "radius", 10.0);
      const int count = int(number(c, "points", 96));
      if (!(radius > 0.0) || count < 8 || count > 100000) throw FieldError("a circle wants radius > 0 and 8 or more points");
      polyline = cut::circleOnSurface(scene_.fragment(id), vec3(c, "around"), radius, count, &inward);
    } else {
      if (!step.contains("polyline") || !step["polyline"].is_array() || step["polyline"].size() < 2)
        throw FieldError("needs \"polyline\" (the traced points, [[x, y, z], ...]) or \"circle\"");
      for (const json& p : step["polyline"]) polyline.push_back(vec3(json{{"point", p}}, "point"));
    }
    if (params.solid) {
      if (step.contains("direction")) {
        params.direction = direction(step, "direction");
      } else if (glm::length(inward) > 0.0) {
        params.direction = inward;  // into the bone, under the circle's centre
      } else {
        throw FieldError("a solid cut needs \"direction\": the blade's, into the bone");
      }
    }
    std::map<std::string, std::string> names;
    if (step.contains("names")) {
      if (!step["names"].is_object()) throw FieldError("\"names\" maps fragment and remainder to names");
      for (auto it = step["names"].begin(); it != step["names"].end(); ++it)
        if (it.value().is_string()) names[it.key()] = it.value().get<std::string>();
    }
    const cut::SceneContourCutResult r = cut::cutFragmentByContour(scene_, id, polyline, params, names);
    ordered_json list = ordered_json::array();
    for (engine::FragmentId f : r.fragments) list.push_back(fragmentJson(scene_.fragment(f)));
    ordered_json report = {{"points", polyline.size()}, {"separated", r.report.separated}, {"fragments", list}};
    report["cut"] = contourCutReportJson(r.report);
    report["cut"]["timings_ms"] = r.report.timingsMs;
    return report;
  }
  if (op == "repair") {
    // A dirty segmentation made closed and manifold (docs/repair.md), as one step.
    const engine::FragmentId id = fragmentOf(step);
    const engine::FragmentState& f = scene_.fragment(id);
    cut::RepairParams params;
    params.forceWrap = step.contains("wrap") && step["wrap"].is_boolean() && step["wrap"].get<bool>();
    params.alpha = number(step, "alpha", 0.0);
    params.offset = number(step, "offset", 0.0);
    if (params.alpha < 0.0 || params.offset < 0.0) throw FieldError("\"alpha\" and \"offset\" are mm, not negative");
    cut::RepairResult r = cut::repairMesh(f.geometry->mesh(), params);
    ordered_json steps = ordered_json::array();
    for (const cut::RepairStep& s : r.report.steps)
      if (s.count > 0) steps.push_back({{"step", s.name}, {"count", s.count}, {"words", s.words}});
    if (steps.empty()) return {{"repaired", false}, {"words", "nothing to repair"}};
    engine::NewFragment same{f.name, f.origin, engine::FragmentGeometry::make(std::move(r.mesh)), f.pose, f.colour,
                             f.visible};
    const engine::FragmentId now = scene_.replace(id, {same}, "repair " + f.name).front();
    return {{"repaired", true}, {"wrapped", r.report.wrapped}, {"steps", steps},
            {"stated_distance_mm", r.report.statedDistance}, {"output_to_input_mm", r.report.outputToInput},
            {"fragment", fragmentJson(scene_.fragment(now))}};
  }
  if (op == "move") {
    const engine::FragmentId id = fragmentOf(step);
    const engine::FragmentState& f = scene_.fragment(id);
    engine::Pose delta;
    if (step.contains("rotate")) {
      const json& r = step["rotate"];
      if (!r.is_object()) throw FieldError("\"rotate\" must be {\"axis\": [x, y, z], \"angle_deg\": a, \"centre\": [x, y, z]}");
      const engine::Vec3 centre = r.contains("centre") ? vec3(r, "centre") : f.pose.apply(f.geometry->bounds().center());
      delta = engine::Pose::rotationAbout(centre, direction(r, "axis"), number(r, "angle_deg", 0.0));
    }
    if (step.contains("translate")) delta = engine::Pose::translationBy(vec3(step, "translate")) * delta;
    if (!step.contains("rotate") && !step.contains("translate")) throw FieldError("needs \"translate\" or \"rotate\"");
    scene_.setPose(id, delta * f.pose, "move " + f.name);
    return {{"fragment", fragmentJson(scene_.fragment(id))}};
  }
  if (op == "delete") {
    const engine::FragmentId id = fragmentOf(step);
    const std::string name = scene_.fragment(id).name;
    scene_.remove(id, "delete " + name);
    return {{"deleted", name}};
  }
  if (op == "hide" || op == "show") {
    const engine::FragmentId id = fragmentOf(step);
    scene_.setVisible(id, op == "show", op + " " + scene_.fragment(id).name);
    return {};
  }
  if (op == "colour") {
    const engine::FragmentId id = fragmentOf(step);
    const engine::Vec3 c = vec3(step, "rgb");
    if (c.x < 0 || c.y < 0 || c.z < 0 || c.x > 1 || c.y > 1 || c.z > 1) throw FieldError("\"rgb\" values are 0 to 1");
    scene_.setColour(id, glm::vec3(c), "colour " + scene_.fragment(id).name);
    return {};
  }
  if (op == "rename") {
    const engine::FragmentId id = fragmentOf(step);
    const std::string to = str(step, "to");
    scene_.rename(id, to, "rename " + scene_.fragment(id).name + " to " + to);
    return {};
  }
  if (op == "select") {
    scene_.select(step.contains("fragment") ? fragmentOf(step) : 0);
    return {};
  }
  if (op == "annotate") {
    engine::Annotation a;
    a.name = strOr(step, "name", "annotation");
    if (!step.contains("points") || !step["points"].is_array() || step["points"].size() < 2)
      throw FieldError("needs \"points\": at least two [x, y, z]");
    for (const json& p : step["points"]) a.points.push_back(vec3(json{{"p", p}}, "p"));
    a.closed = step.contains("closed") && step["closed"].is_boolean() && step["closed"].get<bool>();
    scene_.addAnnotation(a, "annotate " + a.name);
    return {};
  }
  if (op == "render") {
    const std::string file = outputPath(str(step, "file"));
    const auto [width, height] = imageSize(step);
    const std::string viewName = strOr(step, "view", "front");
    const auto view = engine::viewPresetFromName(viewName);
    if (!view) throw FieldError("unknown view '" + viewName + "'");
    engine::Aabb box = scene_.current().worldBounds();
    if (step.contains("fit")) {
      box = engine::Aabb{};
      if (!step["fit"].is_array()) throw FieldError("\"fit\" must be a list of fragment names");
      for (const json& n : step["fit"]) {
        const engine::FragmentId id = fragmentOf(json{{"fragment", n}});
        engine::SceneSnapshot one;
        one.fragments.push_back(scene_.fragment(id));
        box.extend(one.worldBounds(false));
      }
    }
    engine::Camera camera = engine::Camera::framing(box, *view);
    camera.zoom(number(step, "zoom", 1.0));
    engine::Overlay overlay;
    if (step.contains("planes")) {
      if (!step["planes"].is_array()) throw FieldError("\"planes\" must be a list of {point, normal}");
      for (const json& p : step["planes"]) {
        engine::PlaneOverlay plane;
        plane.point = vec3(p, "point");
        plane.normal = direction(p, "normal");
        plane.halfSize = number(p, "half_size", 0.35 * glm::length(box.size()));
        overlay.planes.push_back(plane);
      }
    }
    const engine::FragmentId selectedBefore = scene_.selected();
    if (step.contains("highlight")) scene_.select(fragmentOf(json{{"fragment", step["highlight"]}}));
    engine::Image image;
    try {
      image = render(camera, overlay, width, height);
    } catch (...) {
      scene_.select(selectedBefore);
      throw;
    }
    scene_.select(selectedBefore);
    engine::writePng(file, image);
    return {{"file", file}, {"view", viewName}, {"size", {width, height}}};
  }
  if (op == "export") {
    const std::string file = outputPath(str(step, "file"));
    const engine::MeshFormat format = engine::meshFormatFromPath(file);
    if (step.contains("fragment")) {
      // One fragment in world coordinates, e.g. STL for 3D printing.
      const engine::FragmentState& f = scene_.fragment(fragmentOf(step));
      engine::writeMesh(engine::transformed(f.geometry->mesh(), f.pose), file, format);
      return {{"file", file}, {"fragment", f.name}, {"triangles", f.geometry->mesh().nTriangles()}};
    }
    if (format != engine::MeshFormat::Glb && format != engine::MeshFormat::Gltf)
      throw FieldError("the whole scene is exported as .glb or .gltf (name a \"fragment\" for other formats)");
    const json extras = {{"skullcut", {{"plan", plan()}, {"reports", reports_}, {"review", planningJson(scene_.current())}}}};
    engine::writeSceneGltf(file, scene_.current(), extras.dump());
    return {{"file", file}, {"fragments", scene_.current().fragments.size()}};
  }
  throw FieldError("unknown op '" + op +
                   "' (load, repair, cut-plane, cut-contour, landmark, measure, frame, move, mirror, delete, hide, show, colour, "
                   "rename, select, annotate, render, export)");
}

void runPlan(const json& plan, const std::string& dir, const std::string& baseDir,
             const std::function<void(PlanSession&)>& finished) {
  if (!plan.is_object() || !plan.contains("steps") || !plan["steps"].is_array())
    throw StepError("a plan is {\"skullcut_plan\": 1, \"steps\": [...]}");
  if (plan.contains("skullcut_plan") && plan["skullcut_plan"] != 1)
    throw StepError("plan format version " + plan["skullcut_plan"].dump() + " (this skullcut reads version 1)");
  fs::create_directories(dir);
  PlanSession session(dir, baseDir);
  Stopwatch clock;
  std::string error;
  for (const json& step : plan["steps"]) {
    try {
      const ordered_json r = session.run(step);
      progress("plan", "step " + std::to_string(r["step"].get<size_t>()) + " " + r["op"].get<std::string>() + " (" +
                           std::to_string(int(r["ms"].get<double>())) + " ms)");
    } catch (const StepError& e) {
      error = e.what();
      break;
    }
  }
  ordered_json report;
  report["plan_steps"] = plan["steps"].size();
  report["steps_done"] = session.reports().size();
  report["ok"] = error.empty();
  if (!error.empty()) report["error"] = error;
  report["steps"] = session.reports();
  ordered_json fragments = ordered_json::array();
  double total = 0.0;
  for (const engine::FragmentState& f : session.scene().current().fragments) {
    fragments.push_back(fragmentJson(f));
    total += f.geometry->volume();
  }
  report["fragments"] = fragments;
  report["total_volume"] = total;
  const ordered_json planning = planningJson(session.scene().current());
  for (const char* key : {"landmarks", "measurements", "movements"}) report[key] = planning[key];
  report["timings_ms"] = {{"plan", clock.ms()}};
  engine::writeFileAtomically((fs::path(dir) / "report.json").string(), report.dump(2) + "\n");
  if (!error.empty()) throw StepError(error);
  if (finished) finished(session);
}

}  // namespace app
