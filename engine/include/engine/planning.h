#pragma once
// The surgeon's quantities on a scene snapshot: landmarks snapped to bone and placed in the world,
// measurements between them at load and now, each fragment's displacement in the patient's frame, and
// the left <-> right names of mirrored landmarks. All in world mm and degrees; nothing here changes a
// scene (the steps are Scene's).
//
//   Sections: landmarks | measurements | movements | names

#include <optional>
#include <string>
#include <vector>

#include "engine/scene_snapshot.h"

namespace engine {

// === Landmarks

// The closest surface point to world on fragment only (0: on any fragment of the snapshot).
struct SurfacePoint {
  FragmentId fragment = 0;
  Vec3 local{0.0}, world{0.0};
  double distance = 0.0;  // mm, from the given point
};
std::optional<SurfacePoint> closestBonePoint(const SceneSnapshot& snapshot, const Vec3& world, FragmentId only = 0);

// Where a landmark is now (its fragment's pose), and where it was in the patient's anatomy (its fragment's
// made pose). Empty when its fragment is not in the snapshot.
std::optional<Vec3> landmarkWorld(const SceneSnapshot& snapshot, const Landmark& landmark);
std::optional<Vec3> landmarkInitial(const SceneSnapshot& snapshot, const Landmark& landmark);

// The landmarks of fragment old, given to the pieces that replace it in draft: each to the piece whose
// surface is nearest (its world point unchanged; its local point exact when the piece keeps the pose).
void handOverLandmarks(SceneSnapshot& draft, const FragmentState& old, const std::vector<FragmentState>& pieces);

// === Measurements

const char* kindName(MeasurementKind kind);  // "distance", "angle", "to_plane"
const char* unitOf(MeasurementKind kind);    // "mm" or "deg"
// The value with every landmark where it is now, or (initial) where it was in the anatomy. Empty when a
// landmark it names is gone. Angles in [0, 180] degrees; to_plane signed, positive on the normal's side.
std::optional<double> evaluate(const SceneSnapshot& snapshot, const Measurement& m, bool initial = false);
// The plane a ToPlane measurement names, in the snapshot's frame (or its given plane).
FramePlane planeOf(const SceneSnapshot& snapshot, const Measurement& m);

// === Movements

// A fragment's displacement since it was made, in the patient's frame: its reference point (a pivot
// landmark, else the centroid) moved by anterior/superior/left mm, and its rotation as pitch/roll/yaw.
struct Movement {
  std::string fragment;
  std::string reference;  // the pivot's name, or "centroid"
  Vec3 from{0.0}, to{0.0};  // the reference point, world mm
  double anteriorMm = 0.0, superiorMm = 0.0, leftMm = 0.0;
  FrameAngles angles;
};
Movement movementOf(const SceneSnapshot& snapshot, const FragmentState& fragment);
// pose followed by a move in the frame: the rotation (angles, degrees) about pivot (world), then the
// translation (mm along the frame's axes). The pivot ends up moved by exactly the translation.
Pose movedInFrame(const Pose& pose, const PatientFrame& frame, const Vec3& pivot, const FrameAngles& angles,
                  double anteriorMm, double superiorMm, double leftMm);
// The fragments whose pose is not their made pose, in the snapshot's order.
std::vector<Movement> movements(const SceneSnapshot& snapshot);

// Volume centroid of a closed mesh (area centroid when it encloses no volume), mm.
Vec3 centroid(const TriMesh& mesh);

// === Names

// Left and right swapped: "Po L" <-> "Po R", "PoL" <-> "PoR", "left" <-> "right" ("Left", "LEFT" alike).
std::string mirroredName(const std::string& name);
// The usual cephalometric landmarks, with L/R where they come in pairs: what the workbench offers.
const std::vector<std::string>& cephalometricNames();
// "cephalometric" for one of those names (with or without the side's separator), else "custom".
std::string landmarkKind(const std::string& name);

}  // namespace engine
