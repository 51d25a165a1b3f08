#include "engine/scene.h"

#include <algorithm>

#include "engine/error.h"
#include "engine/planning.h"

namespace engine {

namespace {

// Bone first, then distinct muted colours for the fragments a cut makes (linear RGB).
const glm::vec3 kPalette[] = {{0.89f, 0.85f, 0.79f}, {0.55f, 0.71f, 0.89f}, {0.93f, 0.69f, 0.45f},
                              {0.60f, 0.82f, 0.60f}, {0.86f, 0.58f, 0.66f}, {0.72f, 0.66f, 0.90f},
                              {0.92f, 0.86f, 0.50f}, {0.52f, 0.82f, 0.80f}};

}  // namespace

Scene::Scene(SnapshotChannel* channel) : channel_(channel), current_(std::make_shared<const SceneSnapshot>()) {
  if (channel_) channel_->publish(current_);
}

const FragmentState& Scene::fragment(FragmentId id) const {
  const FragmentState* f = current_->find(id);
  if (!f) throw GeometryError("no fragment with id " + std::to_string(id));
  return *f;
}

FragmentId Scene::idOf(const std::string& name) const {
  const FragmentState* f = current_->findByName(name);
  if (!f) throw GeometryError("no fragment named '" + name + "'");
  return f->id;
}

FragmentState& Scene::find(SceneSnapshot& s, FragmentId id) const {
  for (FragmentState& f : s.fragments)
    if (f.id == id) return f;
  throw GeometryError("no fragment with id " + std::to_string(id));
}

glm::vec3 Scene::nextColour() { return kPalette[colourIndex_++ % std::size(kPalette)]; }

void Scene::publish(std::shared_ptr<const SceneSnapshot> next) {
  current_ = std::move(next);
  if (channel_) channel_->publish(current_);
}

void Scene::commit(const std::string& label, std::shared_ptr<SceneSnapshot> next) {
  next->version = ++version_;
  undo_.push_back({label, current_, next});
  redo_.clear();
  publish(std::move(next));
}

void Scene::apply(const std::string& label, const std::function<void(SceneSnapshot& draft)>& edit) {
  auto draft = std::make_shared<SceneSnapshot>(*current_);
  const FragmentId idsBefore = nextId_;
  const size_t coloursBefore = colourIndex_;
  try {
    edit(*draft);
  } catch (...) {
    nextId_ = idsBefore;
    colourIndex_ = coloursBefore;
    throw;
  }
  commit(label, std::move(draft));
}

FragmentId Scene::add(NewFragment fragment, const std::string& label) {
  return replace(0, {std::move(fragment)}, label).front();
}

std::vector<FragmentId> Scene::replace(FragmentId id, std::vector<NewFragment> pieces, const std::string& label) {
  if (pieces.empty()) throw GeometryError("a step that replaces a fragment needs at least one piece");
  for (const NewFragment& p : pieces)
    if (!p.geometry) throw GeometryError("fragment '" + p.name + "' has no geometry");
  std::vector<FragmentId> ids;
  apply(label, [&](SceneSnapshot& draft) {
    auto at = draft.fragments.end();
    if (id != 0) {
      at = std::find_if(draft.fragments.begin(), draft.fragments.end(), [&](const FragmentState& f) { return f.id == id; });
      if (at == draft.fragments.end()) throw GeometryError("no fragment with id " + std::to_string(id));
    }
    const std::optional<FragmentState> old =
        id != 0 ? std::optional<FragmentState>(*at) : std::optional<FragmentState>();
    if (id != 0) at = draft.fragments.erase(at);
    std::vector<FragmentState> added;
    for (NewFragment& p : pieces) {
      FragmentState f;
      f.id = nextId_++;
      f.name = std::move(p.name);
      f.origin = std::move(p.origin);
      f.geometry = std::move(p.geometry);
      f.pose = p.pose;
      f.colour = p.colour ? *p.colour : nextColour();
      f.visible = p.visible;
      f.made = p.made ? *p.made : old ? old->made : p.pose;
      for (Landmark& l : p.landmarks) {
        std::erase_if(draft.landmarks, [&](const Landmark& o) { return o.name == l.name; });
        l.fragment = f.id;
        draft.landmarks.push_back(std::move(l));
      }
      ids.push_back(f.id);
      added.push_back(std::move(f));
    }
    if (old) handOverLandmarks(draft, *old, added);
    if (!draft.frame) {
      Aabb box;
      for (const FragmentState& f : added) box.extend(f.pose.apply(f.geometry->bounds().center()));
      draft.frame = lpsFrame(box.center());
    }
    draft.fragments.insert(at, added.begin(), added.end());
  });
  if (id != 0 && selected_ == id) selected_ = ids.front();
  return ids;
}

void Scene::setPose(FragmentId id, const Pose& pose, const std::string& label) {
  apply(label, [&](SceneSnapshot& d) { find(d, id).pose = pose; });
}

void Scene::remove(FragmentId id, const std::string& label) {
  apply(label, [&](SceneSnapshot& d) {
    find(d, id);
    std::erase_if(d.fragments, [&](const FragmentState& f) { return f.id == id; });
    std::erase_if(d.landmarks, [&](const Landmark& l) { return l.fragment == id; });
  });
  if (selected_ == id) selected_ = 0;
}

void Scene::setVisible(FragmentId id, bool visible, const std::string& label) {
  apply(label, [&](SceneSnapshot& d) { find(d, id).visible = visible; });
}

void Scene::setColour(FragmentId id, const glm::vec3& colour, const std::string& label) {
  apply(label, [&](SceneSnapshot& d) { find(d, id).colour = colour; });
}

void Scene::rename(FragmentId id, const std::string& name, const std::string& label) {
  if (name.empty()) throw GeometryError("a fragment needs a name");
  apply(label, [&](SceneSnapshot& d) {
    const FragmentState* other = d.findByName(name);
    if (other && other->id != id) throw GeometryError("a fragment named '" + name + "' exists already");
    find(d, id).name = name;
  });
}

void Scene::addAnnotation(Annotation annotation, const std::string& label) {
  apply(label, [&](SceneSnapshot& d) { d.annotations.push_back(std::move(annotation)); });
}

void Scene::undo() {
  if (undo_.empty()) return;
  Step step = std::move(undo_.back());
  undo_.pop_back();
  auto restored = std::make_shared<SceneSnapshot>(*step.before);
  restored->version = ++version_;
  redo_.push_back(std::move(step));
  publish(std::move(restored));
  if (selected_ && !current_->find(selected_)) selected_ = 0;
}

void Scene::redo() {
  if (redo_.empty()) return;
  Step step = std::move(redo_.back());
  redo_.pop_back();
  auto restored = std::make_shared<SceneSnapshot>(*step.after);
  restored->version = ++version_;
  undo_.push_back(std::move(step));
  publish(std::move(restored));
  if (selected_ && !current_->find(selected_)) selected_ = 0;
}

std::vector<std::string> Scene::undoLabels() const {
  std::vector<std::string> out;
  for (const Step& s : undo_) out.push_back(s.label);
  return out;
}

std::vector<std::string> Scene::redoLabels() const {
  std::vector<std::string> out;
  for (const Step& s : redo_) out.push_back(s.label);
  return out;
}

}  // namespace engine
