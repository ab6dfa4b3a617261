// train, report: a new model version, and a version's calibration report.
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "client/answer_json.h"
#include "client/cli/commands.h"
#include "client/report.h"
#include "client/report_document.h"
#include "client/text_output.h"
#include "model/features.h"
#include "model/light_ranges.h"
#include "model/records.h"

namespace luxpose::cli {
namespace {

using nlohmann::json;

struct TrainOptions {
  std::string camera_id;
  std::string run_ids;  // "1,3"
  std::string ranges;
  bool single_range = false;
  std::string method;
  std::string features;
  std::string interval_scale;
  double confidence = 0;
  bool activate = false;
  bool activate_if_better = false;
};

// --runs "1,3" into the request.
Status SetRunIds(const std::string& run_ids, v1::TrainRequest& req) {
  if (run_ids.empty()) return Status::Ok();
  std::stringstream in(run_ids);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    long long id = std::strtoll(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0') {
      return InvalidArgument("--runs: '" + item +
                             "' is not a run id; accepted: ids such as 1,3");
    }
    req.add_run_ids(id);
  }
  return Status::Ok();
}

// The request of `train`, or the first bad option.
Result<v1::TrainRequest> TrainRequestOf(const TrainOptions& o) {
  v1::TrainRequest req;
  req.set_camera_id(o.camera_id);
  req.set_activate(o.activate);
  req.set_activate_if_better(o.activate_if_better);
  LUXPOSE_RETURN_IF_ERROR(SetRunIds(o.run_ids, req));
  if (o.single_range && !o.ranges.empty()) {
    return InvalidArgument("--single-range and --ranges exclude each other");
  }
  if (o.single_range || !o.ranges.empty()) {
    LUXPOSE_ASSIGN_OR_RETURN(auto b, ParseBoundaries(o.ranges));
    auto* override_ranges = req.mutable_boundaries();
    for (double v : b) override_ranges->add_boundaries_lux(v);
  }
  req.set_method(o.method);
  req.set_interval_scale(o.interval_scale);
  if (!o.features.empty()) {
    LUXPOSE_ASSIGN_OR_RETURN(auto f, FeatureSet::Parse(o.features));
    for (const std::string& n : f.Names()) req.add_features(n);
  }
  req.set_confidence(o.confidence);
  return req;
}

// Where each of the camera's aliases points after the call, by alias.
Result<std::map<std::string, int64_t>> AliasesOf(Client& client,
                                                 const std::string& camera_id) {
  LUXPOSE_ASSIGN_OR_RETURN(v1::Camera camera, client.GetCamera(camera_id));
  return std::map<std::string, int64_t>(camera.aliases().begin(), camera.aliases().end());
}

// "production -> v1 (v2 is not serving: luxposectl models activate cam 2)".
void PrintAliases(const std::map<std::string, int64_t>& aliases,
                  const std::string& camera, int64_t trained) {
  for (const auto& [alias, version] : aliases) {
    Print("  {} -> v{}{}\n", alias, version, version == trained ? " (this version)" : "");
  }
  auto production = aliases.find(std::string(kProductionAlias));
  if (production == aliases.end() || production->second != trained) {
    Print(
        "  v{} does not serve production; to serve it: luxposectl models activate {} "
        "{}\n",
        trained, camera, trained);
  }
}

int Train(const TrainOptions& o, const Globals& g, Client& client) {
  auto req = TrainRequestOf(o);
  if (!req.ok()) return Fail(req.status());
  auto r = client.Train(*req);
  if (!r.ok()) return Fail(r.status());
  auto aliases = AliasesOf(client, o.camera_id);
  if (!aliases.ok()) return Fail(aliases.status());
  auto production = aliases->find(std::string(kProductionAlias));
  const bool activated =
      production != aliases->end() && production->second == r->version();
  json extra = {{"activated", activated}, {"aliases", *aliases}};
  if (r->has_activation()) extra["activation_reason"] = r->activation().reason();
  return Emit(g, *r, extra, [&] {
    PrintModel(*r);
    if (r->has_activation()) {
      Print("  {}: {}\n", r->activation().activated() ? "activated" : "not activated",
            r->activation().reason());
    }
    PrintAliases(*aliases, o.camera_id, r->version());
  });
}

struct ReportOptions {
  std::string camera_id;
  int64_t version = 0;
  std::string out_file;
};

int Report(const ReportOptions& o, const Globals& g, Client& client) {
  auto r = client.GetReport(o.camera_id, o.version);
  if (!r.ok()) return Fail(r.status());
  std::string html = RenderReportHtml(ReportDocument(*r));
  std::ofstream out(o.out_file, std::ios::binary | std::ios::trunc);
  out << html;
  out.close();
  if (!out) {
    return Fail(Status(Code::kUnavailable, "cannot write " + o.out_file));
  }
  const json written = {{"camera_id", r->model().camera_id()},
                        {"version", r->model().version()},
                        {"out", o.out_file},
                        {"bytes", html.size()},
                        {"samples", r->samples_size()}};
  return Emit(g, written, [&] {
    Print("wrote {}: camera {} version {}, {} samples, {} bytes\n", o.out_file,
          r->model().camera_id(), r->model().version(), r->samples_size(), html.size());
  });
}

void AddTrain(CLI::App& app, Globals& g) {
  auto o = std::make_shared<TrainOptions>();
  auto* train = app.add_subcommand("train", "train a new model version");
  train->add_option("id", o->camera_id)->required();
  train->add_option("--runs", o->run_ids, "run ids to train on, e.g. 1,3 (default: all)");
  train->add_option("--ranges", o->ranges,
                    "light-range boundaries for this training, e.g. 165,200");
  train->add_flag("--single-range", o->single_range, "train one range for all lux");
  train->add_option("--method", o->method,
                    "force the method: simple, fixed (the camera's ranges), "
                    "fixed-fallback (a short range served by the one-range fit) or "
                    "auto (searched); default: the lowest nested held-out MAE");
  train->add_option("--interval-scale", o->interval_scale,
                    "force what the interval's width follows: constant, z, z2 or lux; "
                    "default: the valid scale of the lowest held-out interval score");
  train->add_option("--features", o->features,
                    "force the features: z and any of x,y,lux,z2,lux_z (the published: "
                    "x,y,z,lux); default: chosen by held-out MAE among those the runs "
                    "moved beyond noise");
  train->add_option(
      "--confidence", o->confidence,
      "confidence whose held-out interval coverage to report (default 0.95)");
  train->add_flag("--activate", o->activate,
                  "make the new version production (the first version always is)");
  train
      ->add_flag("--activate-if-better", o->activate_if_better,
                 "make it production only when its nested MAE is no worse than "
                 "production's recipe on the same samples and it answers everything "
                 "production answers")
      ->excludes("--activate");
  OnParsed(train, g, [o, &g](Client& c) { return Train(*o, g, c); });
}

void AddReport(CLI::App& app, Globals& g) {
  auto o = std::make_shared<ReportOptions>();
  auto* report = app.add_subcommand(
      "report", "write a version's calibration report: one HTML file that works offline");
  report->add_option("id", o->camera_id)->required();
  report->add_option("--version", o->version, "model version (default: production)");
  report->add_option("--out", o->out_file, "the HTML file to write")->required();
  OnParsed(report, g, [o, &g](Client& c) { return Report(*o, g, c); });
}

}  // namespace

void AddTrainCommands(CLI::App& app, Globals& g) {
  AddTrain(app, g);
  AddReport(app, g);
}

}  // namespace luxpose::cli
