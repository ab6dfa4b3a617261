#include "formats/plan_json.h"

#include <algorithm>
#include <cmath>

#include "formats/csv.h"

namespace luxpose {

using nlohmann::json;

json PlannedRunJson(const PlannedRun& r) {
  return {{"x_mm", r.x_mm},           {"y_mm", r.y_mm},
          {"z_from_mm", r.z_from_mm}, {"z_to_mm", r.z_to_mm},
          {"z_step_mm", r.z_step_mm}, {"lux_from", r.lux_from},
          {"lux_to", r.lux_to},       {"why", r.why}};
}

namespace {

// One planned run of the document; `where` names it in messages ("PLAN.json: run 2").
Result<PlannedRun> RunOf(const json& j, const std::string& where) {
  if (!j.is_object()) return InvalidArgument(where + " is not an object");
  PlannedRun r;
  const std::pair<const char*, double*> fields[] = {
      {"x_mm", &r.x_mm},       {"y_mm", &r.y_mm},           {"z_from_mm", &r.z_from_mm},
      {"z_to_mm", &r.z_to_mm}, {"z_step_mm", &r.z_step_mm}, {"lux_from", &r.lux_from},
      {"lux_to", &r.lux_to}};
  for (const auto& [name, value] : fields) {
    auto it = j.find(name);
    if (it == j.end() || !it->is_number() || !std::isfinite(it->get<double>()))
      return InvalidArgument(where + ": '" + name + "' is missing or not a number");
    *value = it->get<double>();
  }
  if (auto why = j.find("why"); why != j.end() && why->is_string()) r.why = *why;
  if (!(r.z_from_mm > 0 && r.z_from_mm <= r.z_to_mm && r.z_step_mm > 0 &&
        r.lux_from >= 0 && r.lux_from <= r.lux_to)) {
    return InvalidArgument(where +
                           " is no rail run; accepted: 0 < z_from_mm <= z_to_mm, "
                           "z_step_mm > 0, 0 <= lux_from <= lux_to");
  }
  return r;
}

}  // namespace

Result<std::vector<PlannedRun>> ReadPlanRuns(const std::string& path) {
  LUXPOSE_ASSIGN_OR_RETURN(auto text, ReadFile(path));
  json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object() || !doc.contains("runs") ||
      !doc["runs"].is_array()) {
    return InvalidArgument(path +
                           ": not a plan; expected the JSON document `luxposectl plan "
                           "CAMERA ... --json` prints, with its \"runs\" array");
  }
  std::vector<PlannedRun> runs;
  for (const json& j : doc["runs"]) {
    LUXPOSE_ASSIGN_OR_RETURN(auto run,
                             RunOf(j, path + ": run " + std::to_string(runs.size() + 1)));
    runs.push_back(std::move(run));
  }
  return runs;
}

std::string PlanRunFolder(size_t k, size_t count) {
  const std::string number = std::to_string(k);
  const size_t digits = std::max<size_t>(2, std::to_string(count).size());
  return "run" + std::string(digits > number.size() ? digits - number.size() : 0, '0') +
         number;
}

std::vector<double> StopDepths(const PlannedRun& run) {
  const int count = static_cast<int>(
      std::floor((run.z_to_mm - run.z_from_mm) / run.z_step_mm + 1e-9) + 1);
  std::vector<double> depths;
  for (int i = 0; i < count; ++i) depths.push_back(run.z_from_mm + i * run.z_step_mm);
  return depths;
}

}  // namespace luxpose
