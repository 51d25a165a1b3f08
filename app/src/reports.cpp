// What the verbs and the plan steps write into report.json about a cut.

#include "reports.h"

#include "engine/mesh_topology.h"

namespace app {

nlohmann::ordered_json planeCutReportJson(const cut::PlaneCutReport& p, const std::vector<cut::PlaneCutPiece>& pieceList) {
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
  j["released_vertices"] = p.releasedVertices;
  j["attempts"] = p.attempts;
  j["volume_input"] = p.inputVolume;
  j["volume_above"] = p.volumeAbove;
  j["volume_below"] = p.volumeBelow;
  j["volume_relative_error"] =
      p.inputVolume != 0 ? std::abs(p.volumeAbove + p.volumeBelow - p.inputVolume) / std::abs(p.inputVolume) : 0.0;
  j["area_input"] = p.inputArea;
  j["area_cap"] = p.capArea;
  nlohmann::ordered_json pieces = nlohmann::ordered_json::array();
  for (const cut::PlaneCutPiece& piece : pieceList) {
    const engine::MeshAdjacency a(piece.mesh);
    pieces.push_back({{"side", piece.side == cut::Side::Above ? "above" : "below"},
                      {"vertices", piece.mesh.nVertices()},
                      {"triangles", piece.mesh.nTriangles()},
                      {"closed", a.isClosed()},
                      {"manifold", a.isManifold()},
                      {"volume", piece.volume}});
  }
  j["pieces"] = pieces;
  return j;
}

}  // namespace app
