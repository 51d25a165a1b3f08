// What the verbs and the plan steps write into report.json about a cut.

#include "reports.h"

#include <cmath>

#include "engine/mesh_measures.h"
#include "engine/mesh_topology.h"

namespace app {

nlohmann::ordered_json planeCutReportJson(const cut::PlaneCutReport& p,
                                          const std::vector<cut::PlaneCutPiece>& pieceList, double measuredVolume) {
  nlohmann::ordered_json j;
  j["rho"] = p.rho;
  j["capped"] = p.capped;
  j["straddling_triangles"] = p.straddlingTriangles;
  j["new_vertices"] = p.splitEdges;
  j["new_triangles"] = p.newTriangles;
  j["cap_triangles"] = p.capTriangles;
  j["border_loops"] = p.borderLoops;
  j["parts"] = {{"above", p.piecesAbove}, {"below", p.piecesBelow}};
  j["max_border_distance"] = p.maxBorderDistance;
  j["shortest_new_edge"] = p.shortestNewEdge;
  j["smallest_new_angle_deg"] = p.smallestNewAngleDeg;
  j["new_vertices_near_input"] = p.newVerticesNearInput;
  j["unavoidably_near_input"] = p.unavoidablyNearInput;
  j["volume_input"] = p.inputVolume;
  j["volume_above"] = p.volumeAbove;
  j["volume_below"] = p.volumeBelow;
  j["area_input"] = p.inputArea;
  j["area_cap"] = p.capArea;
  // What the heuristics that keep new vertices off input ones did (PlaneCutDiagnostics).
  j["diagnostics"] = {
      {"clean_vertices", p.diagnostics.cleanVertices},
      {"released_vertices", p.diagnostics.releasedVertices},
      {"settled_vertices", p.diagnostics.settledVertices},
      {"settled_with_new_fan", p.diagnostics.settledWithNewFan},
      {"chords_kept_whole", p.diagnostics.chordsKeptWhole},
      {"chords_flipped", p.diagnostics.chordsFlipped},
      {"flat_ears_moved", p.diagnostics.flatEarsMoved},
      {"cap_flips", p.diagnostics.capFlips},
      {"cap_regions", p.diagnostics.capRegions},
      {"collapsed_edges", p.diagnostics.collapsedEdges},
      {"attempts", p.diagnostics.attempts},
      {"searched_triangles", p.diagnostics.searchedTriangles}
  };
  double measured = pieceList.empty() ? measuredVolume : 0.0;
  nlohmann::ordered_json pieces = nlohmann::ordered_json::array();
  for (const cut::PlaneCutPiece& piece : pieceList) {
    measured += engine::signedVolume(piece.mesh());
    const engine::MeshAdjacency a(piece.mesh());
    pieces.push_back({{"side", piece.side == cut::Side::Above ? "above" : "below"},
                      {"vertices", piece.mesh().nVertices()},
                      {"triangles", piece.mesh().nTriangles()},
                      {"closed", a.isClosed()},
                      {"manifold", a.isManifold()},
                      {"volume", piece.volume}});
  }
  j["pieces"] = pieces;
  j["volume_relative_error"] = p.inputVolume != 0 ? std::abs(measured - p.inputVolume) / std::abs(p.inputVolume) : 0.0;
  return j;
}

nlohmann::ordered_json contourCutReportJson(const cut::ContourCutReport& p) {
  nlohmann::ordered_json j;
  j["tau"] = p.tau;
  j["upsilon"] = p.upsilon;
  j["delta"] = p.delta;
  j["solid"] = p.solid;
  j["closed"] = p.closed;
  j["separated"] = p.separated;
  j["traced_points"] = p.tracedPoints;
  j["refinement_splits"] = p.refinementSplits;
  j["intersection_points"] = p.intersectionPoints;
  j["snapped_to_vertex"] = p.snappedToVertex;
  j["samples"] = p.samples;
  j["vertex_contour_points"] = p.vertexContourPoints;
  j["affected_triangles"] = p.affectedTriangles;
  j["hausdorff"] = p.hausdorff;
  j["shortest_new_edge"] = p.shortestNewEdge;
  j["new_edges_shorter_than_tau"] = p.newEdgesShorterThanTau;
  j["smallest_new_angle_deg"] = p.smallestNewAngleDeg;
  j["regions"] = {{"fragment_triangles", p.fragmentTriangles}, {"remainder_triangles", p.remainderTriangles}};
  j["strip_triangles"] = p.stripTriangles;
  j["fragment_closed"] = p.fragmentClosed;
  j["remainder_closed"] = p.remainderClosed;
  j["volume_input"] = p.inputVolume;
  j["volume_fragment"] = p.fragmentVolume;
  j["volume_remainder"] = p.remainderVolume;
  j["volume_relative_error"] =
      p.inputVolume != 0 ? std::abs(p.fragmentVolume + p.remainderVolume - p.inputVolume) / std::abs(p.inputVolume)
                         : 0.0;
  j["diagnostics"] = {{"rewalks", p.diagnostics.rewalks}, {"strip_reroutes", p.diagnostics.stripReroutes}};
  return j;
}

}  // namespace app
