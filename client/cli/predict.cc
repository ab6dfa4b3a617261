// predict, evaluate, detect: corrections of one measurement or frame, of a whole run set
// beside its truth, and the markers of a frame.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <utility>
#include <vector>

#include "client/cli/commands.h"
#include "client/json_output.h"
#include "client/text_output.h"
#include "formats/frame_manifest.h"
#include "formats/run_csv.h"
#include "model/interval.h"
#include "wire/sample.h"

namespace luxpose::cli {
namespace {

using nlohmann::json;

struct PredictOptions {
  std::string camera_id;
  double x = 0, y = 0, z = 0, lux = 0;
  std::string frame;
  int64_t version = 0;
  std::string alias;
  bool allow_extrapolation = false;
  double confidence = 0;
  // Whether --x, --y, --z were given (predict takes them or --frame).
  bool has_pose = false;
};

// Which camera and version answer, and how: the same on a pose and on a frame request.
template <typename Request>
void SetAnswering(const PredictOptions& o, Request* req) {
  req->set_camera_id(o.camera_id);
  req->set_version(o.version);
  req->set_alias(o.alias);
  req->set_allow_extrapolation(o.allow_extrapolation);
  req->set_confidence(o.confidence);
}

int PredictFrame(const PredictOptions& o, const Globals& g, Client& client) {
  if (o.has_pose) return Fail(InvalidArgument("--frame excludes --x, --y and --z"));
  auto frame = FrameFromFile(o.frame);
  if (!frame.ok()) return Fail(frame.status());
  v1::FramePredictRequest req;
  SetAnswering(o, &req);
  *req.mutable_frame() = std::move(frame).value();
  req.set_lux(o.lux);
  auto r = client.PredictFrame(req);
  if (!r.ok()) return Fail(r.status());
  if (g.json) PrintJson(ToJson(*r));
  if (!r->found()) {
    std::cerr << "error: no tracked marker found in " << o.frame << " ("
              << r->rejected_candidates() << " candidates rejected)\n";
    return 1;
  }
  if (g.json) return 0;
  PrintFramePrediction(*r);
  return 0;
}

int Predict(const PredictOptions& o, const Globals& g, Client& client) {
  if (!o.frame.empty()) return PredictFrame(o, g, client);
  if (!o.has_pose)
    return Fail(InvalidArgument("give --x, --y and --z, or --frame IMAGE"));
  v1::PredictRequest req;
  SetAnswering(o, &req);
  wire::ToProto(Measurement{o.x, o.y, o.z, o.lux}, req.mutable_measurement());
  auto r = client.Predict(req);
  if (!r.ok()) return Fail(r.status());
  if (g.json) return PrintJson(ToJson(*r)), 0;
  PrintPrediction(*r);
  return 0;
}

struct EvaluateOptions {
  std::string camera_id;
  std::string file;
  std::string frames_dir;
  size_t every = 1;
  int64_t version = 0;
  bool allow_extrapolation = false;
};

// An answer of the server and the true z it should have given.
using Evaluated = std::vector<std::pair<v1::Prediction, double>>;

Status EvaluatePoses(const EvaluateOptions& o, Client& client, Evaluated& rows) {
  auto samples = ReadRunCsv(o.file);
  if (!samples.ok()) {
    return Status(samples.status().code(), o.file + ": " + samples.status().message());
  }
  v1::PredictBatchRequest req;
  req.set_camera_id(o.camera_id);
  req.set_version(o.version);
  req.set_allow_extrapolation(o.allow_extrapolation);
  std::vector<double> truth;
  for (size_t i = 0; i < samples->size(); i += std::max<size_t>(1, o.every)) {
    const Sample& s = (*samples)[i];
    truth.push_back(s.true_z_mm);
    auto* m = req.add_measurements();
    m->set_x_mm(s.measured.x_mm);
    m->set_y_mm(s.measured.y_mm);
    m->set_z_mm(s.measured.z_mm);
    m->set_lux(s.measured.lux);
  }
  LUXPOSE_ASSIGN_OR_RETURN(auto r, client.PredictBatch(req));
  for (size_t i = 0; i < truth.size(); ++i) {
    rows.emplace_back(r.predictions(static_cast<int>(i)), truth[i]);
  }
  return Status::Ok();
}

// The last frame of each stop (the one autofocus had longest to settle on). Frames in
// which no tracked marker was found go to `missing`.
Status EvaluateFrames(const EvaluateOptions& o, Client& client, Evaluated& rows,
                      std::vector<std::string>& missing) {
  LUXPOSE_ASSIGN_OR_RETURN(auto stops, ReadFrameManifest(o.frames_dir));
  for (size_t i = 0; i < stops.size(); i += std::max<size_t>(1, o.every)) {
    const FrameStop& stop = stops[i];
    LUXPOSE_ASSIGN_OR_RETURN(auto frame, FrameFromFile(stop.frame_paths.back()));
    v1::FramePredictRequest req;
    req.set_camera_id(o.camera_id);
    *req.mutable_frame() = std::move(frame);
    req.set_lux(stop.truth.measured.lux);
    req.set_version(o.version);
    req.set_allow_extrapolation(o.allow_extrapolation);
    auto r = client.PredictFrame(req);
    if (!r.ok()) {
      return Status(r.status().code(),
                    stop.frame_paths.back() + ": " + r.status().message());
    }
    if (!r->found()) {
      missing.push_back(stop.frame_paths.back());
      continue;
    }
    rows.emplace_back(r->markers(0).prediction(), stop.truth.true_z_mm);
  }
  return Status::Ok();
}

// How often the answers' intervals held the truth, overall and by depth third.
struct IntervalCheck {
  std::vector<JudgedAnswer> answers;  // those with an interval
  double confidence = 0;
  double coverage = 0;
  std::vector<CoverageGroup> by_depth;
};

IntervalCheck CheckIntervals(const Evaluated& rows) {
  IntervalCheck check;
  size_t covered = 0;
  for (const auto& [p, true_z] : rows) {
    if (p.confidence() <= 0) continue;
    check.confidence = p.confidence();
    covered += true_z >= p.z_lo_mm() && true_z <= p.z_hi_mm();
    check.answers.push_back({std::abs(p.z_mm() - true_z), p.z_hi_mm() - p.z_mm(), true_z,
                             p.measured().lux()});
  }
  if (check.answers.empty()) return check;
  check.coverage = static_cast<double>(covered) / check.answers.size();
  check.by_depth = CoverageByDepth(check.answers);
  return check;
}

json CoverageGroupsJson(const std::vector<CoverageGroup>& groups) {
  json out = json::array();
  for (const CoverageGroup& g : groups) {
    out.push_back({{"label", g.label},
                   {"lo", g.lo},
                   {"hi", g.hi},
                   {"count", g.count},
                   {"coverage", g.count > 0 ? json(g.coverage) : json(nullptr)},
                   {"mean_half_width_mm", g.mean_half_width_mm}});
  }
  return out;
}

void PrintIntervalCheck(const IntervalCheck& c) {
  if (c.answers.empty()) return;
  std::string line;
  for (const CoverageGroup& g : c.by_depth) {
    if (!line.empty()) line += "; ";
    line += g.count > 0 ? fmt::format("{} {:.1f}% of {} (±{:.1f} mm)", g.label,
                                      100 * g.coverage, g.count, g.mean_half_width_mm)
                        : fmt::format("{} no rows", g.label);
  }
  Print("{:.0f}% intervals held the true z in {:.1f}% of {} rows; by depth: {}\n",
        100 * c.confidence, 100 * c.coverage, c.answers.size(), line);
}

// Predicts every `every`-th row of a CSV run, or stop of a frames folder, and sets the
// answers beside the truth.
int Evaluate(const EvaluateOptions& o, const Globals& g, Client& client) {
  if (o.file.empty() == o.frames_dir.empty()) {
    return Fail(InvalidArgument("give either a CSV file of poses or --frames DIR"));
  }
  Evaluated rows;
  std::vector<std::string> missing;
  Status st = o.frames_dir.empty() ? EvaluatePoses(o, client, rows)
                                   : EvaluateFrames(o, client, rows, missing);
  if (!st.ok()) return Fail(st);
  double raw_sum = 0, corrected_sum = 0;
  json out = json::array();
  if (!g.json) {
    Print("{:>7} {:>6} {:>12} {:>12} {:>10} {:>10} {:>8}\n", "lux", "range", "measured z",
          "corrected z", "true z", "error mm", "version");
  }
  for (const auto& [p, true_z] : rows) {
    double err = p.z_mm() - true_z;
    raw_sum += std::abs(p.measured().z_mm() - true_z);
    corrected_sum += std::abs(err);
    if (g.json) {
      json j = ToJson(p);
      j["true_z_mm"] = true_z;
      j["error_mm"] = err;
      out.push_back(std::move(j));
    } else {
      Print("{:>7.1f} {:>6} {:>12.3f} {:>12.3f} {:>10.3f} {:>+10.3f} {:>8}\n",
            p.measured().lux(), p.range(), p.measured().z_mm(), p.z_mm(), true_z, err,
            p.version());
    }
  }
  double n = std::max<double>(1, rows.size());
  const IntervalCheck intervals = CheckIntervals(rows);
  if (g.json) {
    return PrintJson(
               {{"predictions", out},
                {"raw_mae_mm", raw_sum / n},
                {"corrected_mae_mm", corrected_sum / n},
                {"interval_coverage",
                 intervals.answers.empty() ? json(nullptr) : json(intervals.coverage)},
                {"coverage_by_depth", CoverageGroupsJson(intervals.by_depth)},
                {"frames_without_marker", missing}}),
           0;
  }
  for (const auto& f : missing) Print("no tracked marker found in {}\n", f);
  Print("mean |z error| over these {} rows: raw {:.3f} mm -> corrected {:.3f} mm\n",
        rows.size(), raw_sum / n, corrected_sum / n);
  PrintIntervalCheck(intervals);
  return 0;
}

struct DetectOptions {
  std::string camera_id;
  std::string frame;
};

int Detect(const DetectOptions& o, const Globals& g, Client& client) {
  auto frame = FrameFromFile(o.frame);
  if (!frame.ok()) return Fail(frame.status());
  auto r = client.Detect(o.camera_id, *frame);
  if (!r.ok()) return Fail(r.status());
  if (g.json) {
    PrintJson(ToJson(*r)["markers"]);
    return 0;
  }
  PrintDetections(*r);
  return 0;
}

void AddPredict(CLI::App& app, Globals& g) {
  auto o = std::make_shared<PredictOptions>();
  auto* predict = app.add_subcommand("predict", "correct one measurement");
  predict->add_option("id", o->camera_id)->required();
  auto* px = predict->add_option("--x", o->x, "measured x (mm)");
  auto* py = predict->add_option("--y", o->y, "measured y (mm)");
  auto* pz = predict->add_option("--z", o->z, "measured z (mm)");
  predict->add_option("--frame", o->frame, "an image (PNG/JPEG) instead of --x --y --z");
  predict->callback([o, &g, px, py, pz] {
    o->has_pose = px->count() + py->count() + pz->count() > 0;
    if (o->has_pose && px->count() * py->count() * pz->count() == 0) {
      throw CLI::ValidationError("--x, --y and --z go together");
    }
    g.action = [o, &g](Client& c) { return Predict(*o, g, c); };
  });
  predict->add_option("--lux", o->lux, "light at the marker (lux)")->required();
  predict->add_option("--version", o->version, "model version (default: production)");
  predict->add_option("--alias", o->alias,
                      "the version an alias points at (staging, ...)");
  predict->add_flag("--allow-extrapolation", o->allow_extrapolation,
                    "answer outside the trained span (flagged)");
  predict->add_option("--confidence", o->confidence,
                      "confidence of the z interval, in (0, 1) (default 0.95)");
  predict->add_flag("--json", g.json, "print exactly one JSON document");
}

void AddEvaluate(CLI::App& app, Globals& g) {
  auto o = std::make_shared<EvaluateOptions>();
  auto* evaluate =
      app.add_subcommand("evaluate", "predict the rows of a CSV run next to the truth");
  evaluate->add_option("id", o->camera_id)->required();
  evaluate->add_option("file", o->file, "CSV run of poses");
  evaluate->add_option("--frames", o->frames_dir, "folder of frames with manifest.csv");
  evaluate->add_option("--every", o->every, "every N-th row only")->capture_default_str();
  evaluate->add_option("--version", o->version,
                       "model version (default: the serving one)");
  evaluate->add_flag("--allow-extrapolation", o->allow_extrapolation,
                     "answer outside the trained span");
  OnParsed(evaluate, g, [o, &g](Client& c) { return Evaluate(*o, g, c); });
}

void AddDetect(CLI::App& app, Globals& g) {
  auto o = std::make_shared<DetectOptions>();
  auto* detect =
      app.add_subcommand("detect", "find the markers in a frame, with their poses");
  detect->add_option("id", o->camera_id)->required();
  detect->add_option("--frame", o->frame, "an image (PNG/JPEG)")->required();
  OnParsed(detect, g, [o, &g](Client& c) { return Detect(*o, g, c); });
}

}  // namespace

void AddPredictCommands(CLI::App& app, Globals& g) {
  AddPredict(app, g);
  AddEvaluate(app, g);
  AddDetect(app, g);
}

}  // namespace luxpose::cli
