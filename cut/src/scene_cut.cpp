#include "cut/scene_cut.h"

#include <algorithm>
#include <cmath>
#include <mutex>

#include <glm/gtc/quaternion.hpp>

namespace cut {

Plane planeInLocalFrame(const Plane& worldPlane, const engine::Pose& pose) {
  const engine::Pose inv = pose.inverse();
  return Plane{inv.apply(worldPlane.point), inv.applyVector(worldPlane.normal)};
}

std::string uniqueFragmentName(const engine::SceneSnapshot& snapshot, const std::string& base) {
  if (!snapshot.findByName(base)) return base;
  for (int i = 2;; ++i) {
    const std::string name = base + "." + std::to_string(i);
    if (!snapshot.findByName(name)) return name;
  }
}

std::shared_ptr<const CutTarget> cutTargetFor(const std::shared_ptr<const engine::FragmentGeometry>& geometry) {
  // A few recent geometries (the fragments being worked on): an entry whose geometry has gone is
  // dropped, so its target, which refers to the geometry's mesh and tree, is never used after it.
  struct Entry {
    std::weak_ptr<const engine::FragmentGeometry> geometry;
    std::shared_ptr<const CutTarget> target;
  };
  constexpr size_t kKept = 8;
  static std::mutex mutex;
  static std::vector<Entry> entries;  // most recent last
  {
    const std::lock_guard<std::mutex> lock(mutex);
    std::erase_if(entries, [](const Entry& e) { return e.geometry.expired(); });
    for (size_t i = 0; i < entries.size(); ++i) {
      if (entries[i].geometry.lock() != geometry) continue;
      std::rotate(entries.begin() + long(i), entries.begin() + long(i) + 1, entries.end());
      return entries.back().target;
    }
  }
  // Built outside the lock: two threads may both build it; the second keeps the first's.
  auto target = std::make_shared<const CutTarget>(geometry->mesh(), &geometry->tree());
  const std::lock_guard<std::mutex> lock(mutex);
  for (const Entry& e : entries)
    if (e.geometry.lock() == geometry) return e.target;
  if (entries.size() >= kKept) entries.erase(entries.begin());
  entries.push_back({geometry, target});
  return target;
}

SceneCutResult cutFragmentByPlane(engine::Scene& scene, engine::FragmentId id, const Plane& worldPlane,
                                  const PlaneCutParams& params, PieceGrouping grouping,
                                  const std::map<std::string, std::string>& names) {
  const engine::FragmentState& fragment = scene.fragment(id);
  const std::shared_ptr<const engine::FragmentGeometry> geometry = fragment.geometry;  // alive through the cut
  const PlaneCutResult result = cutByPlane(*cutTargetFor(geometry), planeInLocalFrame(worldPlane, fragment.pose), params);

  struct Made {
    std::string name;
    engine::TriMesh mesh;
  };
  std::vector<Made> made;
  if (grouping == PieceGrouping::BySide) {
    for (Side side : {Side::Above, Side::Below}) {
      engine::TriMesh merged = mergePieces(result, side);
      if (!merged.empty()) made.push_back({side == Side::Above ? "above" : "below", std::move(merged)});
    }
  } else {
    size_t nAbove = 0, nBelow = 0;
    for (const PlaneCutPiece& p : result.pieces) (p.side == Side::Above ? nAbove : nBelow) += 1;
    size_t iAbove = 0, iBelow = 0;
    for (const PlaneCutPiece& p : result.pieces) {
      const bool above = p.side == Side::Above;
      const size_t n = above ? nAbove : nBelow;
      const size_t i = ++(above ? iAbove : iBelow);
      std::string name = above ? "above" : "below";
      if (n > 1) name.append(".").append(std::to_string(i));  // not "." + ...: a false -Wrestrict in GCC 12
      made.push_back({std::move(name), p.mesh()});
    }
  }

  // Names are made unique against the scene without the cut fragment, and against each other.
  engine::SceneSnapshot taken = scene.current();
  std::erase_if(taken.fragments, [&](const engine::FragmentState& f) { return f.id == id; });
  for (const auto& [suffix, name] : names) {
    if (std::none_of(made.begin(), made.end(), [&](const Made& m) { return m.name == suffix; }))
      throw CutError("the cut of " + fragment.name + " has no piece '" + suffix + "' to name " + name);
    if (taken.findByName(name)) throw engine::GeometryError("a fragment named '" + name + "' exists already");
    taken.fragments.emplace_back().name = name;
  }
  std::vector<engine::NewFragment> pieces;
  const std::string origin = "plane cut of " + fragment.name;
  for (Made& m : made) {
    engine::NewFragment f;
    const auto given = names.find(m.name);
    if (given != names.end()) {
      f.name = given->second;
    } else {
      f.name = uniqueFragmentName(taken, fragment.name + "." + m.name);
      taken.fragments.emplace_back().name = f.name;
    }
    f.origin = origin;
    f.geometry = engine::FragmentGeometry::make(std::move(m.mesh));
    f.pose = fragment.pose;
    pieces.push_back(std::move(f));
  }
  // The largest piece stays the fragment it was (its colour); the others get new colours.
  size_t largest = 0;
  for (size_t i = 1; i < pieces.size(); ++i)
    if (pieces[i].geometry->volume() > pieces[largest].geometry->volume()) largest = i;
  pieces[largest].colour = fragment.colour;
  const std::string label = "cut " + fragment.name + " by plane";
  SceneCutResult out;
  out.report = result.report;
  out.fragments = scene.replace(id, std::move(pieces), label);
  return out;
}

std::vector<engine::Vec3> circleOnSurface(const engine::FragmentState& f, const engine::Vec3& around, double radius,
                                          int points, engine::Vec3* inward) {
  const engine::AabbTree& tree = f.geometry->tree();
  const engine::Pose inv = f.pose.inverse();
  const auto centre = tree.closestPoint(inv.apply(around));
  if (!centre) throw engine::GeometryError("fragment '" + f.name + "' has no surface");
  const engine::Tri& t = f.geometry->mesh().triangles[centre->triangle];
  const auto& P = f.geometry->mesh().positions;
  const engine::Vec3 n = glm::normalize(glm::cross(P[t[1]] - P[t[0]], P[t[2]] - P[t[0]]));
  const engine::Vec3 helper = std::abs(n.z) < 0.9 ? engine::Vec3(0.0, 0.0, 1.0) : engine::Vec3(1.0, 0.0, 0.0);
  const engine::Vec3 u = glm::normalize(glm::cross(n, helper)), v = glm::cross(n, u);
  std::vector<engine::Vec3> out;
  for (int i = 0; i <= points; ++i) {
    const double a = 2.0 * 3.14159265358979323846 * i / points;
    out.push_back(f.pose.apply(tree.closestPoint(centre->point + (u * std::cos(a) + v * std::sin(a)) * radius)->point));
  }
  if (inward) *inward = -f.pose.applyVector(n);
  return out;
}

SceneContourCutResult cutFragmentByContour(engine::Scene& scene, engine::FragmentId id,
                                           const std::vector<engine::Vec3>& worldPolyline,
                                           const ContourCutParams& params, const std::map<std::string, std::string>& names) {
  const engine::FragmentState& fragment = scene.fragment(id);
  const engine::Pose inv = fragment.pose.inverse();
  std::vector<engine::Vec3> local;
  local.reserve(worldPolyline.size());
  for (const engine::Vec3& p : worldPolyline) local.push_back(inv.apply(p));
  ContourCutParams localParams = params;
  localParams.direction = inv.applyVector(params.direction);
  const engine::FragmentGeometry& g = *fragment.geometry;
  const std::shared_ptr<const CutTarget> target = cutTargetFor(fragment.geometry);
  ContourCutResult r = cutByContour(*target, g.tree(), local, localParams);

  for (const auto& [key, name] : names)
    if (key != "fragment" && key != "remainder")
      throw CutError("a contour cut makes a \"fragment\" and a \"remainder\", not '" + key + "'");
  engine::SceneSnapshot taken = scene.current();
  std::erase_if(taken.fragments, [&](const engine::FragmentState& f) { return f.id == id; });
  auto nameOf = [&](const std::string& key) {
    const auto given = names.find(key);
    if (given != names.end()) {
      if (taken.findByName(given->second))
        throw engine::GeometryError("a fragment named '" + given->second + "' exists already");
      taken.fragments.emplace_back().name = given->second;
      return given->second;
    }
    const std::string name = uniqueFragmentName(taken, fragment.name + "." + key);
    taken.fragments.emplace_back().name = name;
    return name;
  };

  SceneContourCutResult out;
  out.report = r.report;
  const std::string origin = "contour cut of " + fragment.name;
  if (!r.report.separated) {
    // An incision: the same fragment with the contour's vertices in it, and the line kept to go on with.
    compactMesh(r.remainder);
    engine::NewFragment same{fragment.name, fragment.origin, engine::FragmentGeometry::make(std::move(r.remainder)),
                             fragment.pose, fragment.colour, fragment.visible};
    engine::Annotation line;
    line.name = "incision in " + fragment.name;
    for (const engine::Vec3& p : r.vertexContour) line.points.push_back(fragment.pose.apply(p));
    // One step: the mesh with the incision, and the line drawn on it.
    std::vector<engine::FragmentId> ids;
    scene.apply("incise " + fragment.name, [&](engine::SceneSnapshot& draft) {
      for (engine::FragmentState& f : draft.fragments)
        if (f.id == id) {
          f.geometry = same.geometry;
          ids.push_back(f.id);
        }
      draft.annotations.push_back(line);
    });
    out.fragments = ids;
    return out;
  }
  compactMesh(r.fragment);
  compactMesh(r.remainder);
  // The promise checked in full before anything is committed: a solid cut of a closed fragment gives two
  // closed, manifold, oriented solids (O(#T); the cut's own checks are local).
  if (params.solid)
    for (const engine::TriMesh* part : {&r.fragment, &r.remainder}) {
      const engine::MeshAdjacency a(*part);
      if (!a.isClosed() || !a.isManifold() || !a.isConsistentlyOriented())
        throw CutError("the solid cut of " + fragment.name + " would leave a part that is not a closed solid; refused");
    }
  std::vector<engine::NewFragment> pieces(2);
  pieces[0].name = nameOf("fragment");
  pieces[0].geometry = engine::FragmentGeometry::make(std::move(r.fragment));
  pieces[1].name = nameOf("remainder");
  pieces[1].geometry = engine::FragmentGeometry::make(std::move(r.remainder));
  pieces[1].colour = fragment.colour;  // the rest of the bone keeps its colour
  for (engine::NewFragment& p : pieces) {
    p.origin = origin;
    p.pose = fragment.pose;
  }
  out.fragments = scene.replace(id, std::move(pieces), "cut " + fragment.name + " by contour");
  return out;
}

}  // namespace cut
