#pragma once
// Cuts of scene fragments as single undoable steps: what the app's plane tool, the
// `plan` verb and the haptic plane tool call. The plane is given in world coordinates and taken into
// the fragment's frame; the pieces keep the fragment's pose. On any failure (CutError, a plane that
// misses) the scene is exactly as before: nothing is committed until every piece is made.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cut/contour_cut.h"
#include "cut/plane_cut.h"
#include "engine/scene.h"

namespace cut {

enum class PieceGrouping {
  Separate,  // every connected piece becomes its own fragment ("skull.above", "skull.below.2", ...)
  BySide,    // the pieces of each side are merged: at most two fragments, "above" and "below"
};

struct SceneCutResult {
  std::vector<engine::FragmentId> fragments;  // the new fragments, above first
  PlaneCutReport report;
};

// names: new names by piece suffix ("above", "below", "above.2", ...); other pieces are called
// "FRAGMENT.SUFFIX", made unique. Throws CutError (plane misses, input not manifold, ...) or
// GeometryError (unknown id, a name taken); then the scene and its history are unchanged.
SceneCutResult cutFragmentByPlane(engine::Scene& scene, engine::FragmentId id, const Plane& worldPlane,
                                  const PlaneCutParams& params = {}, PieceGrouping grouping = PieceGrouping::Separate,
                                  const std::map<std::string, std::string>& names = {});

struct SceneContourCutResult {
  std::vector<engine::FragmentId> fragments;  // separated: {fragment, remainder}; an incision: {the fragment}
  ContourCutReport report;
};

// Cuts fragment id along a traced blade path given in world coordinates (params.direction too), as one
// undoable step. Separated: the fragment is replaced by "NAME.fragment" (the smaller region) and
// "NAME.remainder" (names may rename them, keys "fragment" and "remainder"). Not separated: the
// fragment is replaced by itself with the incision's vertex contour inserted, and the contour is kept as
// an annotation the user can continue. On CutError the scene is unchanged.
SceneContourCutResult cutFragmentByContour(engine::Scene& scene, engine::FragmentId id,
                                           const std::vector<engine::Vec3>& worldPolyline,
                                           const ContourCutParams& params = {},
                                           const std::map<std::string, std::string>& names = {});

// A blade path drawn around a point of a fragment's surface (world frame): the closest surface point to
// around, a circle of radius mm in the tangent plane there, every one of points + 1 samples taken to its
// closest surface point (the last closes the loop). inward: the surface's inward normal at the centre.
// Throws GeometryError for a fragment without triangles.
std::vector<engine::Vec3> circleOnSurface(const engine::FragmentState& fragment, const engine::Vec3& around,
                                          double radius, int points, engine::Vec3* inward = nullptr);

// The cut target (plane_cut.h) of a fragment's geometry, with the geometry's tree: built on first use
// (O(#T), about 0.3 s at 1M triangles) and kept while the geometry lives, so every later cut of the
// same fragment pays only for its section and its smaller side. Thread-safe; the app may call it in
// the background to have the target ready before the first cut.
std::shared_ptr<const CutTarget> cutTargetFor(const std::shared_ptr<const engine::FragmentGeometry>& geometry);

// The plane in a fragment's own frame, given the plane in the world and the fragment's pose.
Plane planeInLocalFrame(const Plane& worldPlane, const engine::Pose& pose);

// A name not used by any fragment of snapshot: base, or base.2, base.3, ...
std::string uniqueFragmentName(const engine::SceneSnapshot& snapshot, const std::string& base);

}  // namespace cut
