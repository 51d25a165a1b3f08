#pragma once
// The report.json entries of each cut, shared by the verbs (cut-plane, cut-contour) and the plan steps.

#include <vector>

#include <nlohmann/json.hpp>

#include "cut/contour_cut.h"
#include "cut/plane_cut.h"

namespace app {

// What a plane cut of open input says (surface cut, no caps) in report.json and on stderr.
constexpr const char* kOpenInputWarning = "the mesh is open (it has borders): cut as a surface, without caps; skullcut repair can close it";

// rho, counts, max border distance, shortest new edge, smallest new angle, volumes, and each piece
// (side, size, closed, manifold, volume). The volume error is measured on the pieces' own meshes
// (the cut gives its largest piece the input's volume less the others'). Pieces may be empty when
// the plan reports fragments instead: then measuredVolume is the new fragments' total, mm^3.
nlohmann::ordered_json planeCutReportJson(const cut::PlaneCutReport& report, const std::vector<cut::PlaneCutPiece>& pieces,
                                          double measuredVolume = 0.0);
// tau, upsilon, delta, counts of each step, Hausdorff distance, shortest new edge, smallest new angle,
// region sizes, closedness, volumes.
nlohmann::ordered_json contourCutReportJson(const cut::ContourCutReport& report);

}  // namespace app
