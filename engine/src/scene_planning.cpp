// Scene's planning steps: landmarks, measurements, the patient's frame, moves with a reference point,
// mirroring. Each is one undoable step made through Scene::apply, so a step that throws changes nothing.

#include <algorithm>

#include "engine/error.h"
#include "engine/planning.h"
#include "engine/scene.h"

namespace engine {

namespace {

// The name a mirrored landmark takes: left and right swapped, made unique against draft by the fragment's name.
std::string mirroredLandmarkName(const SceneSnapshot& draft, const std::string& name, const std::string& fragment) {
  std::string to = mirroredName(name);
  if (!draft.findLandmark(to)) return to;
  to += " (" + fragment + ")";
  for (int i = 2; draft.findLandmark(to); ++i) to = mirroredName(name) + " (" + fragment + " " + std::to_string(i) + ")";
  return to;
}

}  // namespace

const Landmark& Scene::placeLandmark(const std::string& name, const Vec3& world, FragmentId only,
                                     const std::string& label) {
  if (name.empty()) throw GeometryError("a landmark needs a name");
  if (only != 0) fragment(only);
  const auto at = closestBonePoint(*current_, world, only);
  if (!at) throw GeometryError("no bone surface to put landmark '" + name + "' on");
  apply(label, [&](SceneSnapshot& d) {
    std::erase_if(d.landmarks, [&](const Landmark& l) { return l.name == name; });
    d.landmarks.push_back(Landmark{name, at->fragment, at->local});
  });
  return *current_->findLandmark(name);
}

void Scene::removeLandmark(const std::string& name, const std::string& label) {
  if (!current_->findLandmark(name)) throw GeometryError("no landmark named '" + name + "'");
  apply(label, [&](SceneSnapshot& d) { std::erase_if(d.landmarks, [&](const Landmark& l) { return l.name == name; }); });
}

void Scene::setMeasurement(Measurement m, const std::string& label) {
  if (m.name.empty()) throw GeometryError("a measurement needs a name");
  for (const std::string& l : m.landmarks)
    if (!current_->findLandmark(l)) throw GeometryError("no landmark named '" + l + "'");
  apply(label, [&](SceneSnapshot& d) {
    auto same = std::find_if(d.measurements.begin(), d.measurements.end(), [&](const Measurement& o) { return o.name == m.name; });
    if (same != d.measurements.end())
      *same = m;
    else
      d.measurements.push_back(m);
  });
}

void Scene::setFrame(const PatientFrame& frame, const std::string& label) {
  apply(label, [&](SceneSnapshot& d) { d.frame = frame; });
}

void Scene::moveFragment(FragmentId id, const Pose& pose, std::optional<Vec3> reference, const std::string& referenceName,
                         const std::string& label) {
  apply(label, [&](SceneSnapshot& d) {
    FragmentState& f = find(d, id);
    f.pose = pose;
    if (reference) {
      f.reference = reference;
      f.referenceName = referenceName;
    }
  });
}

FragmentId Scene::mirror(FragmentId id, const FramePlane& plane, const std::string& asName, const std::string& label) {
  const FragmentState source = fragment(id);
  if (!asName.empty() && current_->findByName(asName)) throw GeometryError("a fragment named '" + asName + "' exists already");
  const std::shared_ptr<const FragmentGeometry> geometry =
      FragmentGeometry::make(reflectedMesh(source.geometry->mesh(), source.pose, plane));
  FragmentId made = id;
  apply(label, [&](SceneSnapshot& d) {
    FragmentState f = source;  // in the world: identity pose, made where it now is
    f.geometry = geometry;
    f.pose = f.made = Pose{};
    f.reference.reset();
    f.referenceName.clear();
    if (!asName.empty()) {
      f.id = made = nextId_++;
      f.name = asName;
      f.colour = nextColour();
    }
    std::vector<Landmark> mirrored;
    for (const Landmark& l : d.landmarks) {
      if (l.fragment != id) continue;
      mirrored.push_back(Landmark{l.name, f.id, reflected(source.pose.apply(l.local), plane)});
    }
    if (asName.empty()) {
      find(d, id) = f;
      std::erase_if(d.landmarks, [&](const Landmark& l) { return l.fragment == id; });
    } else {
      auto at = std::find_if(d.fragments.begin(), d.fragments.end(), [&](const FragmentState& g) { return g.id == id; });
      d.fragments.insert(at + 1, f);
    }
    for (Landmark& l : mirrored) {
      l.name = mirroredLandmarkName(d, l.name, f.name);
      d.landmarks.push_back(l);
    }
  });
  return made;
}

}  // namespace engine
