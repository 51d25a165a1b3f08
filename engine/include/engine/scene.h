#pragma once
// Scene: the bone fragments being planned on, with an undo/redo history in which every operation
// (load, cut, move, delete, hide, recolour, annotate) is one step, and a selection.
//
// Landmarks belong to fragments: a cut's pieces take over the landmarks of the fragment they replace
// (each goes to the piece whose surface is nearest), a deleted fragment takes its landmarks with it.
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
  std::optional<Pose> made{};  // default: a loaded fragment's pose; a cut's piece, its fragment's made pose
  std::vector<Landmark> landmarks{};  // on this fragment (local points; fragment ids are set by the scene)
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
  // The fragment's landmarks go to the nearest piece; the first fragment of a scene sets its default frame.
  std::vector<FragmentId> replace(FragmentId id, std::vector<NewFragment> pieces, const std::string& label);
  void setPose(FragmentId id, const Pose& pose, const std::string& label);
  void remove(FragmentId id, const std::string& label);
  void setVisible(FragmentId id, bool visible, const std::string& label);
  void setColour(FragmentId id, const glm::vec3& colour, const std::string& label);
  void rename(FragmentId id, const std::string& name, const std::string& label);
  void addAnnotation(Annotation annotation, const std::string& label);

  // === Planning steps (scene_planning.cpp)
  // A landmark at the closest surface point to world (of fragment only, else of any fragment); one of the
  // same name is replaced. Throws GeometryError when there is no surface (or no such fragment).
  const Landmark& placeLandmark(const std::string& name, const Vec3& world, FragmentId only, const std::string& label);
  void removeLandmark(const std::string& name, const std::string& label);
  void setMeasurement(Measurement measurement, const std::string& label);  // replaces one of the same name
  void setFrame(const PatientFrame& frame, const std::string& label);
  // A new pose, with the point (local) the movements table follows from now on (unchanged when empty).
  void moveFragment(FragmentId id, const Pose& pose, std::optional<Vec3> reference, const std::string& referenceName,
                    const std::string& label);
  // The fragment reflected across the world plane, as a copy named asName (empty: in place, same name).
  // Its landmarks are reflected too and renamed left <-> right. Returns the mirrored fragment's id.
  FragmentId mirror(FragmentId id, const FramePlane& plane, const std::string& asName, const std::string& label);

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
