#include "review_page.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/error.h"
#include "engine/file_write.h"

namespace app {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

std::string readWhole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw engine::IoError(path, "cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string base64(const void* data, size_t size) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (size_t i = 0; i < size; i += 3) {
    const uint32_t n = uint32_t(p[i]) << 16 | (i + 1 < size ? uint32_t(p[i + 1]) << 8 : 0u) | (i + 2 < size ? p[i + 2] : 0u);
    out += kAlphabet[n >> 18 & 63];
    out += kAlphabet[n >> 12 & 63];
    out += i + 1 < size ? kAlphabet[n >> 6 & 63] : '=';
    out += i + 2 < size ? kAlphabet[n & 63] : '=';
  }
  return out;
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// A table cell's number: two decimals (0.01 mm, 0.01 degree), or a dash for none.
std::string fixed(const ordered_json& v) {
  if (!v.is_number()) return "&ndash;";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", v.get<double>());
  return std::string(buf) == "-0.00" ? "0.00" : buf;
}

// The scene's fragments (local positions as float32, indices as uint32, base64) and landmarks, for viewer.js.
std::string reviewData(const ReviewInput& in) {
  ordered_json fragments = ordered_json::array();
  for (const engine::FragmentState& f : in.scene->fragments) {
    const engine::TriMesh& mesh = f.geometry->mesh();
    std::vector<float> positions;
    positions.reserve(mesh.positions.size() * 3);
    for (const engine::Vec3& p : mesh.positions)
      for (int k = 0; k < 3; ++k) positions.push_back(float(p[k]));
    const glm::dquat q = f.pose.rotation;
    fragments.push_back({{"name", f.name},
                         {"colour", {f.colour.x, f.colour.y, f.colour.z}},
                         {"visible", f.visible},
                         {"rotation", {q.x, q.y, q.z, q.w}},
                         {"translation", {f.pose.translation.x, f.pose.translation.y, f.pose.translation.z}},
                         {"positions", base64(positions.data(), positions.size() * sizeof(float))},
                         {"indices", base64(mesh.triangles.data(), mesh.triangles.size() * sizeof(engine::Tri))}});
  }
  const ordered_json data = {{"title", in.title}, {"fragments", fragments},
                             {"landmarks", in.planning.value("landmarks", ordered_json::array())}};
  return "window.SKULLCUT_REVIEW = " + data.dump() + ";\n";
}

void movementsTable(std::ostringstream& h, const ordered_json& movements) {
  h << "<h2>Movements</h2>\n<p>Each moved fragment's displacement since it was made: its reference point (the pivot of "
       "its last move, else its centroid) in mm along the patient's axes, its rotation in degrees (pitch about the left "
       "axis, roll about the anterior axis, yaw about the superior axis, each right-handed).</p>\n"
       "<table id=\"movements\"><tr><th>fragment</th><th>anterior mm</th><th>superior mm</th><th>left mm</th>"
       "<th>pitch &deg;</th><th>roll &deg;</th><th>yaw &deg;</th></tr>\n";
  for (const ordered_json& m : movements) {
    const std::string name = m.value("fragment", "");
    h << "<tr data-fragment=\"" << escape(name) << "\"><td>" << escape(name) << "</td>";
    for (const char* k : {"anterior_mm", "superior_mm", "left_mm", "pitch_deg", "roll_deg", "yaw_deg"})
      h << "<td class=\"" << k << "\">" << fixed(m.value(k, ordered_json())) << "</td>";
    h << "</tr>\n";
  }
  if (movements.empty()) h << "<tr><td colspan=\"7\">nothing moved</td></tr>\n";
  h << "</table>\n";
}

void measurementsTable(std::ostringstream& h, const ordered_json& measurements) {
  h << "<h2>Measurements</h2>\n<table id=\"measurements\"><tr><th>name</th><th>kind</th><th>before</th><th>after</th>"
       "<th>change</th><th>unit</th></tr>\n";
  for (const ordered_json& m : measurements) {
    const ordered_json a = m.value("initial", ordered_json()), b = m.value("value", ordered_json());
    const ordered_json change = a.is_number() && b.is_number() ? ordered_json(b.get<double>() - a.get<double>()) : ordered_json();
    h << "<tr data-measurement=\"" << escape(m.value("name", "")) << "\"><td>" << escape(m.value("name", "")) << "</td><td>"
      << escape(m.value("kind", "")) << "</td><td class=\"initial\">" << fixed(a) << "</td><td class=\"value\">" << fixed(b)
      << "</td><td class=\"change\">" << fixed(change) << "</td><td>" << escape(m.value("unit", "")) << "</td></tr>\n";
  }
  if (measurements.empty()) h << "<tr><td colspan=\"6\">no measurement in the plan</td></tr>\n";
  h << "</table>\n";
}

void landmarksTable(std::ostringstream& h, const ordered_json& landmarks) {
  h << "<h2>Landmarks</h2>\n<table id=\"landmarks\"><tr><th>name</th><th>fragment</th><th>x mm</th><th>y mm</th>"
       "<th>z mm</th></tr>\n";
  for (const ordered_json& l : landmarks) {
    h << "<tr><td>" << escape(l.value("name", "")) << "</td><td>" << escape(l.value("fragment", "")) << "</td>";
    for (size_t k = 0; k < 3; ++k) h << "<td>" << fixed(l["point"][k]) << "</td>";
    h << "</tr>\n";
  }
  h << "</table>\n";
}

// Every cut step's report: the step, the fragments it made, and each scalar the cut measured.
void cutReports(std::ostringstream& h, const ordered_json& steps) {
  h << "<h2>Cuts</h2>\n";
  size_t n = 0;
  for (const ordered_json& s : steps) {
    if (!s.is_object() || !s.contains("cut")) continue;
    ++n;
    std::string made;
    for (const ordered_json& f : s.value("fragments", ordered_json::array()))
      made += (made.empty() ? "" : ", ") + f.value("name", std::string());
    h << "<details class=\"cut\"><summary>step " << s.value("step", 0) << ": " << escape(s.value("op", "")) << " &rarr; "
      << escape(made) << "</summary><table>\n";
    for (auto it = s["cut"].begin(); it != s["cut"].end(); ++it)
      if (it.value().is_primitive()) h << "<tr><td>" << escape(it.key()) << "</td><td>" << escape(it.value().dump()) << "</td></tr>\n";
    h << "</table></details>\n";
  }
  if (n == 0) h << "<p>no cut in the plan</p>\n";
}

std::string page(const ReviewInput& in) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << escape(in.title)
    << "</title>\n<style>body{font-family:sans-serif;margin:1.5em;max-width:1100px}canvas{width:100%;height:520px;"
       "display:block;background:#20242b}table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #bbb;"
       "padding:.2em .6em;text-align:right}td:first-child,th:first-child{text-align:left}img{max-width:48%;margin:.3em;"
       "border:1px solid #ccc}.swatch{display:inline-block;width:1em;height:1em;margin-right:.3em;vertical-align:middle}"
       "</style></head>\n<body>\n<h1>"
    << escape(in.title) << "</h1>\n<canvas id=\"view\" width=\"1100\" height=\"520\"></canvas>\n<p id=\"view-status\">"
    << "The 3D view needs JavaScript and WebGL.</p>\n<p>";
  for (const engine::FragmentState& f : in.scene->fragments) {
    char rgb[16];
    std::snprintf(rgb, sizeof rgb, "#%02x%02x%02x", int(f.colour.x * 255.0f + 0.5f), int(f.colour.y * 255.0f + 0.5f),
                  int(f.colour.z * 255.0f + 0.5f));
    h << "<span><span class=\"swatch\" style=\"background:" << rgb << "\"></span>" << escape(f.name)
      << (f.visible ? "" : " (hidden)") << "</span> &nbsp; ";
  }
  h << "</p>\n";
  movementsTable(h, in.planning.value("movements", ordered_json::array()));
  measurementsTable(h, in.planning.value("measurements", ordered_json::array()));
  landmarksTable(h, in.planning.value("landmarks", ordered_json::array()));
  cutReports(h, in.steps);
  h << "<h2>Images</h2>\n";
  for (const std::string& image : in.images) h << "<img src=\"" << escape(image) << "\" alt=\"" << escape(image) << "\">\n";
  h << "<p>Written by skullcut. Everything this page shows is in its folder; it fetches nothing.</p>\n"
       "<script src=\"three.iife.min.js\"></script>\n<script src=\"review-data.js\"></script>\n"
       "<script src=\"viewer.js\"></script>\n</body></html>\n";
  return h.str();
}

}  // namespace

std::string threeJsPath() {
  if (const char* env = std::getenv("SKULLCUT_THREE_JS")) return env;
  return SKULLCUT_THREE_JS;
}

void writeReviewPage(const std::string& dir, const ReviewInput& in) {
  const std::string three = threeJsPath();
  if (!fs::exists(three))
    throw engine::IoError(three, "three.js is not installed (bash scripts/setup.sh bundles it from npm's three)");
  const std::string viewer = readWhole(std::string(SKULLCUT_ASSETS_DIR) + "/review/viewer.js");
  const std::string threeText = readWhole(three);
  fs::create_directories(dir);
  engine::writeFileAtomically((fs::path(dir) / "three.iife.min.js").string(), threeText);
  engine::writeFileAtomically((fs::path(dir) / "viewer.js").string(), viewer);
  engine::writeFileAtomically((fs::path(dir) / "review-data.js").string(), reviewData(in));
  engine::writeFileAtomically((fs::path(dir) / "index.html").string(), page(in));
}

}  // namespace app
