// evaluate: a whole run corrected beside its truth. Every row is tried: a row the model
// refuses (outside what its version was tested on) is listed with the reason and
// counted, not the end of the evaluation.
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "client/answer_json.h"
#include "client/cli/commands.h"
#include "client/text_output.h"
#include "formats/frame_manifest.h"
#include "formats/run_csv.h"
#include "model/interval.h"
#include "model/refusal.h"
#include "wire/sample.h"

namespace luxpose::cli {
namespace {

using nlohmann::json;

struct EvaluateOptions {
  std::string camera_id;
  std::string file;
  std::string frames_dir;
  size_t every = 1;
  int64_t version = 0;
  bool allow_extrapolation = false;
};

// One row of the run: what was measured, the truth, and the server's answer or why it
// refused.
struct EvaluatedRow {
  double lux = 0, true_z_mm = 0;
  std::optional<double> measured_z_mm;  // unknown for a refused frame
  std::optional<v1::Prediction> answer;
  std::string refusal;  // set when the server refused the row
  std::string reason;   // and its reason ("OUTSIDE_DEPTH_SPAN")
};

// The part of a refusal worth a table cell: its code, its short form (ShortRefusal)
// and its reason.
std::string ShortReason(const Status& s) {
  return std::string(CodeName(s.code())) + ": " + ShortRefusal(s.message()) + " [" +
         s.reason() + "]";
}

// A refusal of one row, as opposed to a failure of the whole evaluation (the server
// unreachable, the camera unknown, no model), by its reason.
bool RefusesTheRow(const Status& s) {
  return IsRefusal(s) && s.reason() != ReasonName(Reason::kNoModel) &&
         s.reason() != ReasonName(Reason::kVersionQuarantined);
}

// A refused answer of a batch as the error it stands for.
Status StatusOf(const v1::Prediction& p) {
  return Status(static_cast<Code>(p.error_code()), p.error_message(),
                ErrorInfo{p.error_reason(), {}});
}

v1::PredictRequest RequestOf(const EvaluateOptions& o, const Measurement& m) {
  v1::PredictRequest req;
  req.set_camera_id(o.camera_id);
  req.set_version(o.version);
  req.set_allow_extrapolation(o.allow_extrapolation);
  wire::ToProto(m, req.mutable_measurement());
  return req;
}

// Every `every`-th row in one PredictBatch, each refused row answered in its place.
Status EvaluatePoses(const EvaluateOptions& o, Client& client,
                     std::vector<EvaluatedRow>& rows) {
  auto samples = ReadRunCsv(o.file);
  if (!samples.ok()) {
    return Status(samples.status().code(), o.file + ": " + samples.status().message());
  }
  v1::PredictBatchRequest batch;
  batch.set_camera_id(o.camera_id);
  batch.set_version(o.version);
  batch.set_allow_extrapolation(o.allow_extrapolation);
  batch.set_continue_on_refusal(true);
  for (size_t i = 0; i < samples->size(); i += std::max<size_t>(1, o.every)) {
    const Sample& s = (*samples)[i];
    rows.push_back({s.measured.lux, s.true_z_mm, s.measured.z_mm, std::nullopt, "", ""});
    *batch.add_measurements() = RequestOf(o, s.measured).measurement();
  }
  LUXPOSE_ASSIGN_OR_RETURN(auto all, client.PredictBatch(batch));
  if (static_cast<size_t>(all.predictions_size()) != rows.size())
    return Internal("the server answered " + std::to_string(all.predictions_size()) +
                    " of " + std::to_string(rows.size()) + " measurements");
  for (size_t i = 0; i < rows.size(); ++i) {
    const v1::Prediction& p = all.predictions(static_cast<int>(i));
    if (p.error_code() == 0) {
      rows[i].answer = p;
      continue;
    }
    const Status refused = StatusOf(p);
    if (!RefusesTheRow(refused))
      return refused.Prefixed("row " + std::to_string(i) + ": ");
    rows[i].refusal = ShortReason(refused);
    rows[i].reason = refused.reason();
  }
  return Status::Ok();
}

// The last frame of each stop (the one autofocus had longest to settle on). Frames in
// which no tracked marker was found go to `missing`.
Status EvaluateFrames(const EvaluateOptions& o, Client& client,
                      std::vector<EvaluatedRow>& rows,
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
    EvaluatedRow row{stop.truth.measured.lux,
                     stop.truth.true_z_mm,
                     std::nullopt,
                     std::nullopt,
                     "",
                     ""};
    auto r = client.PredictFrame(req);
    if (!r.ok() && !RefusesTheRow(r.status())) {
      return Status(r.status().code(),
                    stop.frame_paths.back() + ": " + r.status().message());
    }
    if (!r.ok()) {
      row.refusal = ShortReason(r.status());
      row.reason = r.status().reason();
    } else if (!r->found()) {
      missing.push_back(stop.frame_paths.back());
      continue;
    } else {
      row.answer = r->markers(0).prediction();
      row.measured_z_mm = row.answer->measured().z_mm();
    }
    rows.push_back(std::move(row));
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

IntervalCheck CheckIntervals(const std::vector<EvaluatedRow>& rows) {
  IntervalCheck check;
  size_t covered = 0;
  for (const EvaluatedRow& row : rows) {
    if (!row.answer || row.answer->confidence() <= 0) continue;
    const v1::Prediction& p = *row.answer;
    check.confidence = p.confidence();
    covered += row.true_z_mm >= p.z_lo_mm() && row.true_z_mm <= p.z_hi_mm();
    check.answers.push_back({std::abs(p.z_mm() - row.true_z_mm), p.z_hi_mm() - p.z_mm(),
                             row.true_z_mm, p.measured().lux()});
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

// The run's figures: MAE over the answered rows, and the refused and extrapolated ones.
struct Summary {
  size_t answered = 0, refused = 0, extrapolated = 0;
  double raw_sum = 0, corrected_sum = 0;
  double RawMae() const { return answered ? raw_sum / answered : 0; }
  double CorrectedMae() const { return answered ? corrected_sum / answered : 0; }
};

Summary Summarise(const std::vector<EvaluatedRow>& rows) {
  Summary s;
  for (const EvaluatedRow& row : rows) {
    if (!row.answer) {
      ++s.refused;
      continue;
    }
    ++s.answered;
    s.extrapolated += row.answer->extrapolated();
    s.raw_sum += std::abs(row.answer->measured().z_mm() - row.true_z_mm);
    s.corrected_sum += std::abs(row.answer->z_mm() - row.true_z_mm);
  }
  return s;
}

json RowJson(const EvaluatedRow& row) {
  if (!row.answer) {
    return {
        {"lux", row.lux},
        {"measured_z_mm", row.measured_z_mm ? json(*row.measured_z_mm) : json(nullptr)},
        {"true_z_mm", row.true_z_mm},
        {"refused", row.refusal},
        {"refused_reason", row.reason}};
  }
  json j = ToJson(*row.answer);
  j["true_z_mm"] = row.true_z_mm;
  j["error_mm"] = row.answer->z_mm() - row.true_z_mm;
  j["refused"] = nullptr;
  j["refused_reason"] = nullptr;
  return j;
}

json EvaluationJson(const std::vector<EvaluatedRow>& rows,
                    const std::vector<std::string>& missing) {
  json out = json::array();
  for (const EvaluatedRow& row : rows) out.push_back(RowJson(row));
  const Summary s = Summarise(rows);
  const IntervalCheck intervals = CheckIntervals(rows);
  return {{"predictions", out},
          {"answered", s.answered},
          {"refused", s.refused},
          {"extrapolated", s.extrapolated},
          {"raw_mae_mm", s.RawMae()},
          {"corrected_mae_mm", s.CorrectedMae()},
          {"interval_coverage",
           intervals.answers.empty() ? json(nullptr) : json(intervals.coverage)},
          {"coverage_by_depth", CoverageGroupsJson(intervals.by_depth)},
          {"frames_without_marker", missing}};
}

void PrintRow(const EvaluatedRow& row) {
  if (!row.answer) {
    Print("{:>7.1f} {:>6} {:>12} {:>12} {:>10.3f} {:>10} {:>8}  refused: {}\n", row.lux,
          "-", row.measured_z_mm ? fmt::format("{:.3f}", *row.measured_z_mm) : "-", "-",
          row.true_z_mm, "-", "-", row.refusal);
    return;
  }
  const v1::Prediction& p = *row.answer;
  Print("{:>7.1f} {:>6} {:>12.3f} {:>12.3f} {:>10.3f} {:>+10.3f} {:>8}{}\n", row.lux,
        p.range(), p.measured().z_mm(), p.z_mm(), row.true_z_mm, p.z_mm() - row.true_z_mm,
        p.version(), p.extrapolated() ? "  extrapolated" : "");
}

void PrintEvaluation(const std::vector<EvaluatedRow>& rows,
                     const std::vector<std::string>& missing) {
  Print("{:>7} {:>6} {:>12} {:>12} {:>10} {:>10} {:>8}\n", "lux", "range", "measured z",
        "corrected z", "true z", "error mm", "version");
  for (const EvaluatedRow& row : rows) PrintRow(row);
  for (const auto& f : missing) Print("no tracked marker found in {}\n", f);
  const Summary s = Summarise(rows);
  std::string also;
  if (s.refused > 0) also += fmt::format(", {} refused", s.refused);
  if (s.extrapolated > 0) also += fmt::format(", {} extrapolated", s.extrapolated);
  Print("mean |z error| over these {} rows: raw {:.3f} mm -> corrected {:.3f} mm{}\n",
        s.answered, s.RawMae(), s.CorrectedMae(), also);
  PrintIntervalCheck(CheckIntervals(rows));
}

// Predicts every `every`-th row of a CSV run, or stop of a frames folder, and sets the
// answers beside the truth.
int Evaluate(const EvaluateOptions& o, const Globals& g, Client& client) {
  if (o.file.empty() == o.frames_dir.empty()) {
    return Fail(InvalidArgument("give either a CSV file of poses or --frames DIR"));
  }
  std::vector<EvaluatedRow> rows;
  std::vector<std::string> missing;
  Status st = o.frames_dir.empty() ? EvaluatePoses(o, client, rows)
                                   : EvaluateFrames(o, client, rows, missing);
  if (!st.ok()) return Fail(st);
  return Emit(g, EvaluationJson(rows, missing), [&] { PrintEvaluation(rows, missing); });
}

}  // namespace

void AddEvaluateCommand(CLI::App& app, Globals& g) {
  auto o = std::make_shared<EvaluateOptions>();
  auto* evaluate = app.add_subcommand(
      "evaluate", "correct a run (CSV or --frames) beside its truth, row by row");
  evaluate->add_option("id", o->camera_id)->required();
  evaluate->add_option("file", o->file, "CSV run of poses");
  evaluate->add_option("--frames", o->frames_dir, "folder of frames with manifest.csv");
  evaluate->add_option("--every", o->every, "every N-th row only")->capture_default_str();
  evaluate->add_option("--version", o->version,
                       "model version (default: the serving one)");
  evaluate->add_flag("--allow-extrapolation", o->allow_extrapolation,
                     "answer outside the tested span (such rows are marked)");
  OnParsed(evaluate, g, [o, &g](Client& c) { return Evaluate(*o, g, c); });
}

}  // namespace luxpose::cli
