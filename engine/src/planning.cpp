#include "engine/planning.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "engine/error.h"

namespace engine {

// === Landmarks

std::optional<SurfacePoint> closestBonePoint(const SceneSnapshot& snapshot, const Vec3& world, FragmentId only) {
  std::optional<SurfacePoint> best;
  for (const FragmentState& f : snapshot.fragments) {
    if ((only != 0 && f.id != only) || !f.geometry) continue;
    const Vec3 local = f.pose.inverse().apply(world);
    const auto c = f.geometry->tree().closestPoint(local, best ? best->distance : AabbTree::kInfinity);
    if (!c || (best && c->distance >= best->distance)) continue;
    best = SurfacePoint{f.id, c->point, f.pose.apply(c->point), c->distance};
  }
  return best;
}

std::optional<Vec3> landmarkWorld(const SceneSnapshot& snapshot, const Landmark& landmark) {
  const FragmentState* f = snapshot.find(landmark.fragment);
  if (!f) return std::nullopt;
  return f->pose.apply(landmark.local);
}

std::optional<Vec3> landmarkInitial(const SceneSnapshot& snapshot, const Landmark& landmark) {
  const FragmentState* f = snapshot.find(landmark.fragment);
  if (!f) return std::nullopt;
  return f->made.apply(landmark.local);
}

void handOverLandmarks(SceneSnapshot& draft, const FragmentState& old, const std::vector<FragmentState>& pieces) {
  for (Landmark& l : draft.landmarks) {
    if (l.fragment != old.id || pieces.empty()) continue;
    const Vec3 world = old.pose.apply(l.local);
    double nearest = AabbTree::kInfinity;
    const FragmentState* to = &pieces.front();
    for (const FragmentState& p : pieces) {
      const auto c = p.geometry->tree().closestPoint(p.pose.inverse().apply(world), nearest);
      if (c && c->distance < nearest) nearest = c->distance, to = &p;
    }
    l.fragment = to->id;
    if (!(to->pose == old.pose)) l.local = to->pose.inverse().apply(world);
  }
}

// === Measurements

const char* kindName(MeasurementKind kind) {
  switch (kind) {
    case MeasurementKind::Distance: return "distance";
    case MeasurementKind::Angle: return "angle";
    case MeasurementKind::ToPlane: return "to_plane";
  }
  return "?";
}

const char* unitOf(MeasurementKind kind) { return kind == MeasurementKind::Angle ? "deg" : "mm"; }

FramePlane planeOf(const SceneSnapshot& snapshot, const Measurement& m) {
  const PatientFrame frame = snapshot.patientFrame();
  if (m.plane == "midsagittal") return frame.midsagittal();
  if (m.plane == "axial") return frame.axial();
  if (m.plane == "coronal") return frame.coronal();
  return m.given;
}

std::optional<double> evaluate(const SceneSnapshot& snapshot, const Measurement& m, bool initial) {
  std::vector<Vec3> p;
  for (const std::string& name : m.landmarks) {
    const Landmark* l = snapshot.findLandmark(name);
    if (!l) return std::nullopt;
    const auto at = initial ? landmarkInitial(snapshot, *l) : landmarkWorld(snapshot, *l);
    if (!at) return std::nullopt;
    p.push_back(*at);
  }
  switch (m.kind) {
    case MeasurementKind::Distance:
      if (p.size() != 2) return std::nullopt;
      return glm::length(p[1] - p[0]);
    case MeasurementKind::Angle: {
      if (p.size() != 3) return std::nullopt;
      const Vec3 u = p[0] - p[1], v = p[2] - p[1];
      return glm::degrees(std::atan2(glm::length(glm::cross(u, v)), glm::dot(u, v)));
    }
    case MeasurementKind::ToPlane:
      if (p.size() != 1) return std::nullopt;
      return planeOf(snapshot, m).signedDistance(p[0]);
  }
  return std::nullopt;
}

// === Movements

Vec3 centroid(const TriMesh& mesh) {
  Vec3 weighted(0.0), areaWeighted(0.0);
  double volume = 0.0, area = 0.0;
  const Vec3 o = mesh.positions.empty() ? Vec3(0.0) : mesh.positions.front();  // near the mesh: less cancellation
  for (const Tri& t : mesh.triangles) {
    const Vec3 a = mesh.positions[t[0]] - o, b = mesh.positions[t[1]] - o, c = mesh.positions[t[2]] - o;
    const double v = glm::dot(a, glm::cross(b, c)) / 6.0;  // the tetrahedron (o, a, b, c)
    weighted += v * (a + b + c) / 4.0;
    volume += v;
    const double s = 0.5 * glm::length(glm::cross(b - a, c - a));
    areaWeighted += s * (a + b + c) / 3.0;
    area += s;
  }
  if (std::abs(volume) > 1e-12 * std::max(1.0, area * std::sqrt(area))) return o + weighted / volume;
  return area > 0.0 ? o + areaWeighted / area : o;
}

Movement movementOf(const SceneSnapshot& snapshot, const FragmentState& f) {
  const PatientFrame frame = snapshot.patientFrame();
  Movement m;
  m.fragment = f.name;
  const Vec3 local = f.reference ? *f.reference : centroid(f.geometry->mesh());
  m.reference = f.reference ? f.referenceName : "centroid";
  m.from = f.made.apply(local);
  m.to = f.pose.apply(local);
  const Vec3 d = m.to - m.from;
  m.anteriorMm = glm::dot(d, frame.anterior);
  m.superiorMm = glm::dot(d, frame.superior);
  m.leftMm = glm::dot(d, frame.left);
  m.angles = frame.angles(f.pose.rotation * glm::conjugate(f.made.rotation));
  return m;
}

Pose movedInFrame(const Pose& pose, const PatientFrame& frame, const Vec3& pivot, const FrameAngles& angles,
                  double anteriorMm, double superiorMm, double leftMm) {
  const glm::dquat q = frame.rotation(angles);
  const Pose turn{q, pivot - q * pivot};
  return Pose::translationBy(frame.displacement(anteriorMm, superiorMm, leftMm)) * (turn * pose);
}

std::vector<Movement> movements(const SceneSnapshot& snapshot) {
  std::vector<Movement> out;
  for (const FragmentState& f : snapshot.fragments)
    if (!(f.pose == f.made)) out.push_back(movementOf(snapshot, f));
  return out;
}

// === Names

namespace {

bool isSideSeparator(char c) { return c == ' ' || c == '_' || c == '-' || c == '.'; }

// "left" -> "right" and back, in the case of the word found.
std::string swapSideWords(const std::string& name) {
  std::string lower = name;
  for (char& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
  std::string out;
  for (size_t i = 0; i < name.size();) {
    const bool isLeft = lower.compare(i, 4, "left") == 0, isRight = lower.compare(i, 5, "right") == 0;
    if (!isLeft && !isRight) {
      out += name[i++];
      continue;
    }
    const std::string word = name.substr(i, isLeft ? 4 : 5);
    std::string to = isLeft ? "right" : "left";
    const bool allUpper = std::all_of(word.begin(), word.end(), [](char c) { return std::isupper(static_cast<unsigned char>(c)); });
    if (allUpper) {
      for (char& c : to) c = char(std::toupper(static_cast<unsigned char>(c)));
    } else if (std::isupper(static_cast<unsigned char>(word[0]))) {
      to[0] = char(std::toupper(static_cast<unsigned char>(to[0])));
    }
    out += to;
    i += word.size();
  }
  return out;
}

}  // namespace

std::string mirroredName(const std::string& name) {
  std::string out = swapSideWords(name);
  if (out != name || name.size() < 2) return out;
  // A side letter at the end: after a separator ("Po L", "Go_R") or after a lower-case letter ("PoL").
  const char last = name.back(), before = name[name.size() - 2];
  if ((last == 'L' || last == 'R') && (isSideSeparator(before) || std::islower(static_cast<unsigned char>(before))))
    out.back() = last == 'L' ? 'R' : 'L';
  return out;
}

const std::vector<std::string>& cephalometricNames() {
  static const std::vector<std::string> names = {"N",   "S",   "OrL", "OrR", "PoL", "PoR", "ANS", "PNS",
                                                 "A",   "B",   "Pog", "Gn",  "Me",  "GoL", "GoR"};
  return names;
}

std::string landmarkKind(const std::string& name) {
  std::string compact;
  for (char c : name)
    if (!isSideSeparator(c)) compact += c;
  const auto& names = cephalometricNames();
  return std::find(names.begin(), names.end(), compact) != names.end() ? "cephalometric" : "custom";
}

}  // namespace engine
