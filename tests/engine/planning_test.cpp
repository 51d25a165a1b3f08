// Landmarks, measurements, moves in the patient's frame and mirroring, on the phantom and the default
// skull: each promise checked against what the coordinates themselves say.
#include "engine/planning.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/default_data.h"
#include "engine/error.h"
#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"
#include "engine/phantom.h"
#include "engine/scene.h"
#include "test_shapes.h"

namespace {

using namespace engine;

// The bones the promises are checked on, meshed once for the whole suite.
struct Bone {
  std::string name;
  std::shared_ptr<const FragmentGeometry> geometry;
};
const std::vector<Bone>& bones() {
  static const std::vector<Bone> all = {{"phantom", FragmentGeometry::make(skullPhantom())},
                                        {"skull", FragmentGeometry::make(defaultSkullMesh())}};
  return all;
}

FragmentId load(Scene& scene, const Bone& bone, const Pose& pose = {}) {
  return scene.add(NewFragment{bone.name, "test", bone.geometry, pose, std::nullopt}, "load " + bone.name);
}

// The closest surface point by visiting every triangle: the referee for the tree's answer.
Vec3 bruteForceClosest(const TriMesh& mesh, const Vec3& p) {
  Vec3 best(0.0);
  double bestD = 1e300;
  for (const Tri& t : mesh.triangles) {
    const Vec3 c = closestPointOnTriangle(p, mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]);
    if (glm::length(c - p) < bestD) bestD = glm::length(c - p), best = c;
  }
  return best;
}

// Points around and inside the bone's box, some far off the surface.
std::vector<Vec3> probePoints(const Aabb& box, int count) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-0.1, 1.1);
  std::vector<Vec3> out;
  for (int i = 0; i < count; ++i) out.push_back(box.lo + Vec3(u(rng), u(rng), u(rng)) * box.size());
  return out;
}

Vec3 worldOf(const Scene& scene, const std::string& name) { return *landmarkWorld(scene.current(), *scene.current().findLandmark(name)); }

TEST(Landmarks, APointOffTheSurfaceLandsOnTheNearestSurfacePoint) {
  for (const Bone& bone : bones()) {
    SCOPED_TRACE(bone.name);
    Scene scene;
    const Pose pose = Pose::rotationAbout({10.0, 20.0, 30.0}, {1.0, 2.0, 3.0}, 17.0) * Pose::translationBy({5.0, -3.0, 2.0});
    const FragmentId id = load(scene, bone, pose);
    int i = 0;
    for (const Vec3& p : probePoints(scene.current().worldBounds(), 12)) {
      std::string name(1, 'L');  // appended, not "L" + ...: a false -Wrestrict in GCC 12
      name += std::to_string(i++);
      const Landmark& l = scene.placeLandmark(name, p, 0, name);
      EXPECT_EQ(l.fragment, id);
      const Vec3 expected = pose.apply(bruteForceClosest(bone.geometry->mesh(), pose.inverse().apply(p)));
      EXPECT_LE(glm::length(worldOf(scene, name) - expected), 1e-6) << name;
    }
    // Each placement was one step; undo takes the last landmark away again.
    EXPECT_EQ(scene.current().landmarks.size(), 12u);
    scene.undo();
    EXPECT_EQ(scene.current().landmarks.size(), 11u);
    EXPECT_EQ(scene.current().findLandmark("L11"), nullptr);
  }
}

TEST(Measurements, DistancesAnglesAndPlaneDistancesAreThoseOfTheCoordinates) {
  for (const Bone& bone : bones()) {
    SCOPED_TRACE(bone.name);
    Scene scene;
    load(scene, bone);
    const Aabb box = bone.geometry->bounds();
    scene.placeLandmark("a", box.lo, 0, "a");
    scene.placeLandmark("b", box.center() + Vec3(0.0, 0.0, box.size().z), 0, "b");
    scene.placeLandmark("c", box.hi, 0, "c");
    const Vec3 a = worldOf(scene, "a"), b = worldOf(scene, "b"), c = worldOf(scene, "c");
    scene.setMeasurement({"a-b", MeasurementKind::Distance, {"a", "b"}, "", {}}, "measure");
    scene.setMeasurement({"abc", MeasurementKind::Angle, {"a", "b", "c"}, "", {}}, "measure");
    scene.setMeasurement({"c-msp", MeasurementKind::ToPlane, {"c"}, "midsagittal", {}}, "measure");
    const SceneSnapshot& s = scene.current();
    const double dx = b.x - a.x, dy = b.y - a.y, dz = b.z - a.z;
    EXPECT_NEAR(*evaluate(s, s.measurements[0]), std::sqrt(dx * dx + dy * dy + dz * dz), 1e-9);
    const Vec3 u = a - b, v = c - b;
    const double cosine = glm::dot(u, v) / (glm::length(u) * glm::length(v));
    EXPECT_NEAR(*evaluate(s, s.measurements[1]), std::acos(cosine) * 180.0 / M_PI, 1e-9);
    // The default frame is LPS through the loaded bone's box centre: the midsagittal plane is x = centre.
    EXPECT_NEAR(*evaluate(s, s.measurements[2]), c.x - box.center().x, 1e-9);
    // Nothing moved yet: the value at load is the value now.
    for (const Measurement& m : s.measurements) EXPECT_EQ(*evaluate(s, m, true), *evaluate(s, m)) << m.name;
  }
}

TEST(Moves, AnteriorFiveMmMovesTheFragmentAndItsLandmarksByFiveMmAndTheTableSaysFive) {
  for (const Bone& bone : bones()) {
    SCOPED_TRACE(bone.name);
    Scene scene;
    const FragmentId id = load(scene, bone);
    const Aabb box = bone.geometry->bounds();
    scene.placeLandmark("front", box.center() - Vec3(0.0, box.size().y, 0.0), 0, "front");
    const Vec3 before = worldOf(scene, "front");
    const Vec3 corner = scene.fragment(id).pose.apply(bone.geometry->mesh().positions[0]);
    const PatientFrame frame = scene.current().patientFrame();
    scene.moveFragment(id, movedInFrame(scene.fragment(id).pose, frame, before, {}, 5.0, 0.0, 0.0), std::nullopt, "", "move");
    const Vec3 moved = worldOf(scene, "front") - before;
    EXPECT_NEAR(glm::length(moved - 5.0 * frame.anterior), 0.0, 1e-12);
    EXPECT_NEAR(glm::dot(moved, Vec3(0.0, -1.0, 0.0)), 5.0, 1e-12);  // LPS: anterior is -y
    const Vec3 cornerMoved = scene.fragment(id).pose.apply(bone.geometry->mesh().positions[0]) - corner;
    EXPECT_NEAR(glm::length(cornerMoved - 5.0 * frame.anterior), 0.0, 1e-12);
    const std::vector<Movement> table = movements(scene.current());
    ASSERT_EQ(table.size(), 1u);
    EXPECT_EQ(table[0].fragment, bone.name);
    EXPECT_NEAR(table[0].anteriorMm, 5.0, 1e-12);
    EXPECT_NEAR(table[0].superiorMm, 0.0, 1e-12);
    EXPECT_NEAR(table[0].leftMm, 0.0, 1e-12);
    EXPECT_NEAR(table[0].angles.pitch, 0.0, 1e-12);
  }
}

TEST(Moves, PitchAboutAPivotLeavesThePivotInPlaceAndTheTableGivesTheAngles) {
  for (const Bone& bone : bones()) {
    SCOPED_TRACE(bone.name);
    Scene scene;
    const FragmentId id = load(scene, bone);
    const Aabb box = bone.geometry->bounds();
    const Landmark pog = scene.placeLandmark("Pog", box.center() - Vec3(0.0, box.size().y, box.size().z / 3), 0, "Pog");
    scene.placeLandmark("top", box.center() + Vec3(0.0, 0.0, box.size().z), 0, "top");
    const Vec3 pivot = worldOf(scene, "Pog"), top = worldOf(scene, "top");
    const SceneSnapshot before = scene.current();
    const PatientFrame frame = before.patientFrame();
    scene.moveFragment(id, movedInFrame(scene.fragment(id).pose, frame, pivot, {3.0, 0.0, 0.0}, 0.0, 0.0, 0.0), pog.local,
                       "Pog", "pitch");
    EXPECT_LE(glm::length(worldOf(scene, "Pog") - pivot), 1e-12 * glm::length(pivot));
    // The other landmark turned by 3 degrees about the left axis through the pivot.
    const Vec3 r0 = top - pivot, r1 = worldOf(scene, "top") - pivot;
    EXPECT_NEAR(glm::degrees(std::atan2(glm::length(glm::cross(r0, r1)), glm::dot(r0, r1))), 3.0, 1e-9);
    EXPECT_NEAR(glm::dot(r1 - r0, frame.left), 0.0, 1e-9);
    const Movement m = movementOf(scene.current(), scene.fragment(id));
    EXPECT_EQ(m.reference, "Pog");
    EXPECT_NEAR(m.angles.pitch, 3.0, 1e-9);
    EXPECT_NEAR(m.angles.roll, 0.0, 1e-9);
    EXPECT_NEAR(m.angles.yaw, 0.0, 1e-9);
    EXPECT_NEAR(m.anteriorMm, 0.0, 1e-9);
    // Positive pitch takes the front down (ISO 8855): a point in front of the pivot goes inferior.
    const Vec3 ahead = pivot + 10.0 * frame.anterior;
    EXPECT_LT(glm::dot(movedInFrame({}, frame, pivot, {3.0, 0.0, 0.0}, 0, 0, 0).apply(ahead) - ahead, frame.superior), 0.0);
  }
}

TEST(Moves, FrameAnglesRoundTripThroughTheRotation) {
  const PatientFrame frames[] = {lpsFrame(Vec3(0.0)),
                                 frameFromLandmarks({60, 120, 80}, {-60, 122, 79}, {40, 60, 76}, {1, 40, 100}, {0, 110, 95})};
  for (const PatientFrame& f : frames)
    for (const FrameAngles a : {FrameAngles{3, 0, 0}, FrameAngles{0, -7, 0}, FrameAngles{0, 0, 12}, FrameAngles{5, -2, 9}}) {
      const FrameAngles b = f.angles(f.rotation(a));
      EXPECT_NEAR(b.pitch, a.pitch, 1e-9);
      EXPECT_NEAR(b.roll, a.roll, 1e-9);
      EXPECT_NEAR(b.yaw, a.yaw, 1e-9);
    }
}

TEST(Frame, FrankfortFromLandmarksIsRightHandedAndThroughTheEarsAndTheEye) {
  const Vec3 poL(60, 120, 80), poR(-60, 122, 79), orL(40, 60, 76), n(1, 40, 100), s(0, 110, 95);
  const PatientFrame f = frameFromLandmarks(poL, poR, orL, n, s);
  EXPECT_NEAR(glm::length(glm::cross(f.anterior, f.left) - f.superior), 0.0, 1e-12);
  EXPECT_NEAR(f.axial().signedDistance(poR), 0.0, 1e-9);
  EXPECT_NEAR(f.axial().signedDistance(orL), 0.0, 1e-9);
  EXPECT_NEAR(f.midsagittal().signedDistance(n), 0.0, 1e-9);
  EXPECT_NEAR(f.midsagittal().signedDistance(s), 0.0, 1e-9);
  EXPECT_GT(f.superior.z, 0.9);   // up
  EXPECT_LT(f.anterior.y, -0.9);  // the face is at small y here, as in the CT
  EXPECT_GT(f.left.x, 0.9);
  EXPECT_THROW(frameFromLandmarks(poL, poL, poL, n, s), GeometryError);
}

TEST(Mirror, TwiceGivesBackTheInputAndOnceAClosedOutwardSolidOfTheSameVolume) {
  for (const Bone& bone : bones()) {
    SCOPED_TRACE(bone.name);
    Scene scene;
    const FragmentId id = load(scene, bone);
    scene.placeLandmark("PoR", bone.geometry->bounds().lo, 0, "PoR");
    const Vec3 por = worldOf(scene, "PoR");
    const FramePlane plane = scene.current().patientFrame().midsagittal();
    const FragmentId once = scene.mirror(id, plane, "mirrored", "mirror");
    const FragmentState& m = scene.fragment(once);
    const MeshAdjacency adjacency(m.geometry->mesh());
    EXPECT_TRUE(adjacency.isClosed());
    EXPECT_TRUE(adjacency.isManifold());
    EXPECT_TRUE(adjacency.isConsistentlyOriented());
    EXPECT_GT(m.geometry->volume(), 0.0);  // outward
    EXPECT_NEAR(m.geometry->volume(), bone.geometry->volume(), 1e-9 * bone.geometry->volume());
    // The landmark came along, reflected and renamed; the original keeps its own.
    const Landmark* pol = scene.current().findLandmark("PoL");
    ASSERT_NE(pol, nullptr);
    EXPECT_EQ(pol->fragment, once);
    EXPECT_NEAR(glm::length(worldOf(scene, "PoL") - reflected(por, plane)), 0.0, 1e-12);
    EXPECT_NE(scene.current().findLandmark("PoR"), nullptr);

    const FragmentId twice = scene.mirror(once, plane, "", "mirror back");
    EXPECT_EQ(twice, once);
    const TriMesh& back = scene.fragment(twice).geometry->mesh();
    const TriMesh& input = bone.geometry->mesh();
    ASSERT_EQ(back.triangles, input.triangles);
    double worst = 0.0;
    for (size_t i = 0; i < input.positions.size(); ++i) worst = std::max(worst, glm::length(back.positions[i] - input.positions[i]));
    EXPECT_LE(worst, 1e-12);
    // In place, the name came back to PoR, made unique against the original's.
    EXPECT_EQ(scene.current().landmarks.back().name, "PoR (mirrored)");
  }
}

TEST(Landmarks, FollowThePieceTheyLieOnWhenAFragmentIsReplacedAndGoWithADeletedOne) {
  // Two boxes as one fragment, replaced by each box as a piece: a cut into two pieces, by hand.
  TriMesh both = test::box(Vec3(0.0), Vec3(10.0));
  const TriMesh far = test::box(Vec3(20.0, 0.0, 0.0), Vec3(30.0, 10.0, 10.0));
  const uint32_t offset = uint32_t(both.positions.size());
  both.positions.insert(both.positions.end(), far.positions.begin(), far.positions.end());
  for (Tri t : far.triangles) both.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  Scene scene;
  const Pose pose = Pose::translationBy({1.0, 2.0, 3.0});
  const FragmentId id = scene.add(NewFragment{"both", "test", FragmentGeometry::make(both), pose, std::nullopt}, "load");
  scene.placeLandmark("near", pose.apply({-1.0, 5.0, 5.0}), 0, "near");
  scene.placeLandmark("far", pose.apply({31.0, 5.0, 5.0}), 0, "far");
  const Vec3 nearBefore = worldOf(scene, "near"), farBefore = worldOf(scene, "far");
  const std::vector<FragmentId> pieces = scene.replace(
      id, {NewFragment{"first", "cut", FragmentGeometry::make(test::box(Vec3(0.0), Vec3(10.0))), pose, std::nullopt},
           NewFragment{"second", "cut", FragmentGeometry::make(far), pose, std::nullopt}},
      "cut");
  EXPECT_EQ(scene.current().findLandmark("near")->fragment, pieces[0]);
  EXPECT_EQ(scene.current().findLandmark("far")->fragment, pieces[1]);
  EXPECT_EQ(worldOf(scene, "near"), nearBefore);  // exactly: the pieces keep the pose
  EXPECT_EQ(worldOf(scene, "far"), farBefore);
  // The pieces were made where the fragment was: moving one is a movement of that piece only.
  EXPECT_EQ(scene.fragment(pieces[1]).made, pose);
  scene.moveFragment(pieces[1], Pose::translationBy({0.0, -5.0, 0.0}) * pose, std::nullopt, "", "move");
  EXPECT_EQ(movements(scene.current()).size(), 1u);
  EXPECT_NEAR(movements(scene.current())[0].anteriorMm, 5.0, 1e-12);
  scene.remove(pieces[1], "delete");
  EXPECT_EQ(scene.current().findLandmark("far"), nullptr);
  scene.undo();
  scene.undo();
  scene.undo();
  EXPECT_EQ(scene.current().findLandmark("far")->fragment, id);
}

TEST(Names, LeftAndRightSwapInEveryUsualSpelling) {
  EXPECT_EQ(mirroredName("PoL"), "PoR");
  EXPECT_EQ(mirroredName("OrR"), "OrL");
  EXPECT_EQ(mirroredName("Go L"), "Go R");
  EXPECT_EQ(mirroredName("zygoma_R"), "zygoma_L");
  EXPECT_EQ(mirroredName("left orbit"), "right orbit");
  EXPECT_EQ(mirroredName("Right Zygoma"), "Left Zygoma");
  EXPECT_EQ(mirroredName("PNS"), "PNS");  // no side
  EXPECT_EQ(mirroredName("N"), "N");
  EXPECT_EQ(landmarkKind("Go L"), "cephalometric");
  EXPECT_EQ(landmarkKind("Pog"), "cephalometric");
  EXPECT_EQ(landmarkKind("screw hole"), "custom");
}

}  // namespace
