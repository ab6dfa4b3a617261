// plan: which rail runs to add so that the camera's corrections hold over a workspace.
#include <cstdio>

#include "client/cli/commands.h"
#include "client/text_output.h"
#include "formats/plan_json.h"
#include "model/calibration_plan.h"
#include "wire/model_version.h"

namespace luxpose::cli {
namespace {

using nlohmann::json;

struct PlanOptions {
  std::string camera_id;
  std::string x, y, z, lux;
  double z_step = 20;
};

// "LO,HI" as two numbers.
Result<std::pair<double, double>> Pair(const char* flag, const std::string& text) {
  double lo = 0, hi = 0;
  char rest = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf%c", &lo, &hi, &rest) != 2)
    return InvalidArgument(std::string(flag) + " takes LO,HI (two numbers and a comma)");
  return std::pair{lo, hi};
}

Result<Workspace> WorkspaceOf(const PlanOptions& o) {
  Workspace w;
  LUXPOSE_ASSIGN_OR_RETURN(auto x, Pair("--x-mm", o.x));
  LUXPOSE_ASSIGN_OR_RETURN(auto y, Pair("--y-mm", o.y));
  LUXPOSE_ASSIGN_OR_RETURN(auto z, Pair("--z-mm", o.z));
  LUXPOSE_ASSIGN_OR_RETURN(auto lux, Pair("--lux", o.lux));
  std::tie(w.x_lo_mm, w.x_hi_mm) = x;
  std::tie(w.y_lo_mm, w.y_hi_mm) = y;
  std::tie(w.z_lo_mm, w.z_hi_mm) = z;
  std::tie(w.lux_lo, w.lux_hi) = lux;
  return w;
}

// The camera's production version, or none when it has not been trained.
Result<std::optional<ModelVersion>> Serving(Client& client,
                                            const std::string& camera_id) {
  LUXPOSE_ASSIGN_OR_RETURN(auto camera, client.GetCamera(camera_id));
  if (camera.serving_version() == 0) return std::optional<ModelVersion>();
  LUXPOSE_ASSIGN_OR_RETURN(auto proto,
                           client.GetModel(camera_id, camera.serving_version()));
  if (!proto.quarantined().empty()) return std::optional<ModelVersion>();
  LUXPOSE_ASSIGN_OR_RETURN(auto version, wire::FromProto(proto));
  return std::optional<ModelVersion>(std::move(version));
}

json PlanJson(const std::string& camera_id, int64_t version, const CalibrationPlan& p) {
  json gaps = json::array(), runs = json::array();
  for (const CoverageGap& g : p.gaps)
    gaps.push_back({{"what", g.what}, {"lo", g.lo}, {"hi", g.hi}, {"why", g.why}});
  for (const PlannedRun& r : p.runs) runs.push_back(PlannedRunJson(r));
  return {{"camera_id", camera_id},
          {"version", version == 0 ? json(nullptr) : json(version)},
          {"gaps", gaps},
          {"runs", runs},
          {"stops", p.stops}};
}

// The command that printed this plan, with --json: it saves the plan for the rig.
std::string PlanCommand(const PlanOptions& o) {
  return fmt::format(
      "luxposectl plan {} --x-mm {} --y-mm {} --z-mm {} --lux {} --z-step {}",
      o.camera_id, o.x, o.y, o.z, o.lux, o.z_step);
}

void PrintPlan(const PlanOptions& o, int64_t version, const CalibrationPlan& p) {
  const std::string& camera_id = o.camera_id;
  Print("camera {}: {} tested by {}\n", camera_id,
        p.gaps.empty() ? "the whole workspace is" : "the workspace is not all",
        version == 0 ? std::string("no version") : "version " + std::to_string(version));
  for (const CoverageGap& g : p.gaps)
    Print("  gap in {}: [{:g}, {:g}]; {}\n", g.what, g.lo, g.hi, g.why);
  if (p.runs.empty()) return;
  Print("add {} rail run(s), {} stops in all, each with its own light per stop:\n",
        p.runs.size(), p.stops);
  // Named by the folder luxpose-rig and capture put each run in.
  for (size_t k = 1; k <= p.runs.size(); ++k) {
    const PlannedRun& r = p.runs[k - 1];
    Print(
        "  {} at x {:g}, y {:g} mm: z {:g} to {:g} mm by {:g}, light {:g} to {:g} lux   "
        "# {}\n",
        PlanRunFolder(k, p.runs.size()), r.x_mm, r.y_mm, r.z_from_mm, r.z_to_mm,
        r.z_step_mm, r.lux_from, r.lux_to, r.why);
  }
  Print(
      "save the plan, render the runs (or capture them on the rail), upload them and "
      "train on them together with the runs you have (camera.yaml: the camera's "
      "calibration file):\n");
  Print("  {} --json > plan.json\n", PlanCommand(o));
  Print(
      "  luxpose-rig --plan plan.json --out runs/ --intrinsics camera.yaml   (or: "
      "luxposectl capture {0} --plan plan.json --out runs/ with a real camera)\n"
      "  luxposectl upload {0} --frames runs/*\n"
      "  luxposectl train {0} --activate-if-better\n",
      camera_id);
}

int Plan(const PlanOptions& o, const Globals& g, Client& client) {
  auto w = WorkspaceOf(o);
  if (!w.ok()) return Fail(w.status());
  auto serving = Serving(client, o.camera_id);
  if (!serving.ok()) return Fail(serving.status());
  const ModelVersion* v = *serving ? &**serving : nullptr;
  auto plan = PlanCalibration(v, *w, o.z_step);
  if (!plan.ok()) return Fail(plan.status());
  const int64_t version = v ? v->version : 0;
  return Emit(g, PlanJson(o.camera_id, version, *plan),
              [&] { PrintPlan(o, version, *plan); });
}

}  // namespace

void AddPlanCommand(CLI::App& app, Globals& g) {
  auto o = std::make_shared<PlanOptions>();
  auto* plan = app.add_subcommand(
      "plan",
      "which rail runs to add so that the camera's corrections hold over a workspace");
  plan->add_option("camera", o->camera_id)->required();
  plan->add_option("--x-mm", o->x, "the workspace's x: LO,HI mm (camera frame)")
      ->required();
  plan->add_option("--y-mm", o->y, "its y: LO,HI mm")->required();
  plan->add_option("--z-mm", o->z, "its z (depth): LO,HI mm")->required();
  plan->add_option("--lux", o->lux, "its light: LO,HI lux")->required();
  plan->add_option("--z-step", o->z_step, "the rail step of the planned runs, mm")
      ->capture_default_str();
  OnParsed(plan, g, [o, &g](Client& c) { return Plan(*o, g, c); });
}

}  // namespace luxpose::cli
