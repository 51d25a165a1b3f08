#pragma once
// Scene: the bone fragments being planned on, with an undo/redo history in which every operation
// (load, cut, move, delete, hide, recolour, annotate) is one step, and a selection.
//
// Each step replaces the current SceneSnapshot by a new immutable one and publishes it on the
// channel, so the renderer and the servo loop never see a half-made change. A step that throws
// (an invalid id, a cut the caller refused) leaves the scene and its history exactly as they were.
// Undo and redo restore the earlier snapshots' fragments bit for bit (geometry is shared, not copied).
// Not thread-safe: one thread (the app's) edits the scene; others read the channel.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/scene_snapshot.h"

namespace engine {

// A fragment to add: the geometry (shared, immutable) and how it is shown.
struct NewFragment {
  std::string name;
  std::string origin;
  std::shared_ptr<const FragmentGeometry> geometry;
  Pose pose;
  std::optional<glm::vec3> colour;  // default: the next colour of the fragment palette
  bool visible = true;
};

class Scene {
 public:
  // channel: where every change is published (may be null, e.g. in a headless plan).
  explicit Scene(SnapshotChannel* channel = nullptr);

  const SceneSnapshot& current() const { return *current_; }
  std::shared_ptr<const SceneSnapshot> snapshot() const { return current_; }
  const FragmentState& fragment(FragmentId id) const;  // throws GeometryError for an unknown id
  FragmentId idOf(const std::string& name) const;      // throws GeometryError naming the fragment

  // === Steps (each one undoable; labels are shown in the history, e.g. "cut skull by plane")
  FragmentId add(NewFragment fragment, const std::string& label);
  // Replaces fragment id by pieces in one step (a cut); returns their ids in order. Throws if pieces is empty.
  std::vector<FragmentId> replace(FragmentId id, std::vector<NewFragment> pieces, const std::string& label);
  void setPose(FragmentId id, const Pose& pose, const std::string& label);
  void remove(FragmentId id, const std::string& label);
  void setVisible(FragmentId id, bool visible, const std::string& label);
  void setColour(FragmentId id, const glm::vec3& colour, const std::string& label);
  void rename(FragmentId id, const std::string& name, const std::string& label);
  void addAnnotation(Annotation annotation, const std::string& label);
  // A general step: edit works on a copy of the current snapshot; if it throws nothing changes.
  void apply(const std::string& label, const std::function<void(SceneSnapshot& draft)>& edit);

  // === History
  bool canUndo() const { return !undo_.empty(); }
  bool canRedo() const { return !redo_.empty(); }
  void undo();  // no-op when there is nothing to undo
  void redo();
  std::vector<std::string> undoLabels() const;  // oldest first
  std::vector<std::string> redoLabels() const;  // next redo last

  // === Selection (not part of the history)
  void select(FragmentId id) { selected_ = id; }  // 0 clears
  FragmentId selected() const { return selected_; }

 private:
  struct Step {
    std::string label;
    std::shared_ptr<const SceneSnapshot> before, after;
  };
  void commit(const std::string& label, std::shared_ptr<SceneSnapshot> next);
  void publish(std::shared_ptr<const SceneSnapshot> next);
  FragmentState& find(SceneSnapshot& s, FragmentId id) const;
  glm::vec3 nextColour();

  SnapshotChannel* channel_;
  std::shared_ptr<const SceneSnapshot> current_;
  std::vector<Step> undo_, redo_;
  uint64_t version_ = 0;
  FragmentId nextId_ = 1;
  size_t colourIndex_ = 0;
  FragmentId selected_ = 0;
};

}  // namespace engine
