// The calibration plan as JSON: what `luxposectl plan CAMERA ... --json` prints and what
// `luxposectl capture --plan` and `luxpose-rig --plan` read back. One planned run is one
// object of the document's "runs" array, with luxpose-rig's flags as fields.
//
// Pure functions (ReadPlanRuns reads one file); safe from any thread.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/status.h"
#include "model/calibration_plan.h"

namespace luxpose {

// {"x_mm", "y_mm", "z_from_mm", "z_to_mm", "z_step_mm", "lux_from", "lux_to", "why"}
nlohmann::json PlannedRunJson(const PlannedRun& run);

// The runs of a plan document ({"runs": [...], ...}), in order (none when the workspace
// is covered). INVALID_ARGUMENT naming the run and field for a field missing or not a
// number, or a run that is no rail run (accepted: 0 < z_from_mm <= z_to_mm, z_step_mm
// > 0, 0 <= lux_from <= lux_to); NOT_FOUND when the file cannot be read.
Result<std::vector<PlannedRun>> ReadPlanRuns(const std::string& path);

// The folder of run k (from 1) of a plan of `count` runs: "run01", "run02", ... (three
// digits from 100 runs on), as luxpose-rig --plan and luxposectl capture --plan name it.
std::string PlanRunFolder(size_t k, size_t count);

// The true depths of a run's stops, from z_from_mm to z_to_mm inclusive in steps of
// z_step_mm (as luxpose-rig lays them out).
std::vector<double> StopDepths(const PlannedRun& run);

}  // namespace luxpose
