#pragma once
// SceneSnapshot: an immutable picture of the scene's geometry and poses, published by the app after
// every finished operation and read without locks on the hot paths of the renderer and the 1 kHz
// servo loop (DESIGN.md, data flow). Geometry is shared between snapshots: a move makes a new
// snapshot that points at the same FragmentGeometry; only a cut makes new geometry.

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "engine/aabb_tree.h"
#include "engine/mesh.h"
#include "engine/patient_frame.h"
#include "engine/pose.h"

namespace engine {

// A fragment's mesh in its own (local) frame with its tree, built once and never changed.
// Neither copyable nor movable: the tree refers to the mesh it holds.
class FragmentGeometry {
 public:
  // Builds the tree (about 0.2 s for 1M triangles). The mesh is taken by value.
  static std::shared_ptr<const FragmentGeometry> make(TriMesh mesh);

  const TriMesh& mesh() const { return mesh_; }
  const AabbTree& tree() const { return tree_; }
  Aabb bounds() const { return tree_.bounds(); }
  double volume() const { return volume_; }  // mm^3, signed (positive for an outward closed mesh)
  double area() const { return area_; }      // mm^2

  FragmentGeometry(const FragmentGeometry&) = delete;
  FragmentGeometry& operator=(const FragmentGeometry&) = delete;

 private:
  struct Private {};

 public:
  FragmentGeometry(Private, TriMesh mesh);

 private:
  TriMesh mesh_;
  AabbTree tree_;
  double volume_ = 0.0;
  double area_ = 0.0;
};

using FragmentId = uint64_t;

// One bone fragment as the scene holds it at one moment.
struct FragmentState {
  FragmentId id = 0;
  std::string name;                                  // "skull", "skull.above", ...
  std::string origin;                                // where it came from: a file, or "cut 2 of 7"
  std::shared_ptr<const FragmentGeometry> geometry;  // never null in a published snapshot
  Pose pose;                                         // local to world
  glm::vec3 colour{0.89f, 0.85f, 0.79f};             // linear RGB in [0, 1], bone by default
  bool visible = true;
  // Where the fragment lay in the patient's anatomy: its pose when loaded, passed on to a cut's pieces.
  // pose * made.inverse() is its displacement in the plan (the movements table).
  Pose made{};
  // The point (local frame) whose displacement the movements table gives: the pivot of the last move
  // that named one (referenceName), else none and the table takes the fragment's centroid.
  std::optional<Vec3> reference{};
  std::string referenceName{};
  bool operator==(const FragmentState&) const = default;  // geometry compared by identity
};

// A drawn mark that belongs to the plan: a traced blade contour, a planned cut line, a measurement.
struct Annotation {
  std::string name;
  std::vector<Vec3> points;  // mm, world frame
  bool closed = false;
  glm::vec3 colour{0.1f, 0.45f, 0.95f};
  bool operator==(const Annotation&) const = default;
};

// A named point on bone (N, S, Pog, Go L, ...): it lies on a fragment's surface and moves with it.
struct Landmark {
  std::string name;       // unique in a scene
  FragmentId fragment = 0;
  Vec3 local{0.0};        // on the fragment's surface, in its own frame (mm)
  bool operator==(const Landmark&) const = default;
};

enum class MeasurementKind { Distance, Angle, ToPlane };

// A measurement between landmarks, named by the user ("N-Me", "SNB"), evaluated on demand (planning.h).
struct Measurement {
  std::string name;
  MeasurementKind kind = MeasurementKind::Distance;
  std::vector<std::string> landmarks;  // Distance: 2; Angle: 3, at the middle one; ToPlane: 1
  std::string plane;                   // ToPlane: "midsagittal", "axial", "coronal" (the frame's), or "" for...
  FramePlane given;                    // ...this plane, world mm
  bool operator==(const Measurement&) const = default;
};

struct SceneSnapshot {
  uint64_t version = 0;  // grows by one with every published change (undo included)
  std::vector<FragmentState> fragments;
  std::vector<Annotation> annotations;
  std::vector<Landmark> landmarks;
  std::vector<Measurement> measurements;
  std::optional<PatientFrame> frame;  // set with the first fragment (LPS through its box's centre) or by a plan

  const FragmentState* find(FragmentId id) const;
  const FragmentState* findByName(const std::string& name) const;
  Aabb worldBounds(bool visibleOnly = true) const;  // of the posed meshes' boxes' corners
  const Landmark* findLandmark(const std::string& name) const;
  PatientFrame patientFrame() const { return frame ? *frame : lpsFrame(Vec3(0.0)); }
  // Same fragments, annotations and plan (geometry by identity), whatever the versions.
  bool sameContent(const SceneSnapshot& o) const {
    return fragments == o.fragments && annotations == o.annotations && landmarks == o.landmarks &&
           measurements == o.measurements && frame == o.frame;
  }
};

// Where the app publishes snapshots and the render and servo threads pick them up. publish() and
// acquire() are safe from any thread; version() is one lock-free atomic load, so the servo loop can
// poll it every period and call acquire() (no allocation) only when it changed.
class SnapshotChannel {
 public:
  SnapshotChannel();
  void publish(std::shared_ptr<const SceneSnapshot> snapshot);
  std::shared_ptr<const SceneSnapshot> acquire() const;
  uint64_t version() const { return version_.load(std::memory_order_acquire); }

 private:
  std::atomic<std::shared_ptr<const SceneSnapshot>> current_;
  std::atomic<uint64_t> version_{0};
};

}  // namespace engine
