#include "server/domain/training.h"

#include <spdlog/spdlog.h>

#include <chrono>

#include "common/clock.h"
#include "model/retrain.h"
#include "model/scale_check.h"
#include "model/version_checks.h"
#include "server/domain/model_choice.h"
#include "server/domain/operator_hints.h"

namespace luxpose::server {

Training::Training(storage::Store& store, VersionManager& versions, Cameras& cameras,
                   EngineObserver& observer, std::string server_build)
    : store_(store),
      versions_(versions),
      cameras_(cameras),
      observer_(observer),
      server_build_(std::move(server_build)) {}

TrainOptions Training::OptionsOf(const Camera& camera, const LightRanges& ranges,
                                 const TrainChoice& choice) {
  TrainOptions options;
  options.light_ranges = ranges;
  options.min_samples_per_range = camera.min_samples_per_range;
  options.method = choice.method;
  options.features = choice.features;
  options.confidence = choice.confidence;
  options.interval_scale = choice.interval_scale;
  return options;
}

Result<ModelVersion> Training::Fit(const std::string& camera_id, const Camera& camera,
                                   const LightRanges& ranges, const TrainingSet& set,
                                   const TrainChoice& choice) {
  LUXPOSE_ASSIGN_OR_RETURN(ModelVersion model,
                           TrainModel(set.samples, OptionsOf(camera, ranges, choice)));
  model.camera_id = camera_id;
  model.run_ids = set.run_ids;
  model.server_build = server_build_;
  model.trained_at_unix = NowUnix();
  if (auto scale = RegisteredScaleWithHints(camera))
    model.warnings = ScaleWarnings(set.samples, *scale);
  // The identity set here is checked too (TrainModel checked the rest).
  if (Status checked = CheckVersion(model); !checked.ok())
    return FailedPrecondition("nothing stored: " + checked.message());
  return model;
}

ActivationVerdict Training::Judge(const std::string& camera_id, const Camera& camera,
                                  const LightRanges& ranges, const TrainingSet& set,
                                  const TrainChoice& choice, const ModelVersion& model) {
  ModelHandle production = versions_.Aliased(camera_id, kProductionAlias);
  if (!production) return {true, "the camera had no production version"};
  const std::string theirs =
      "production (version " + std::to_string(production->version) + ")'s training";
  auto options = RetrainOptionsOf(*production, camera.min_samples_per_range);
  if (!options.ok())
    return {false, theirs + " cannot be redone (" + options.status().message() + ")"};
  // The same choices on the same samples: the same nested figure, without a retraining.
  if (SameTraining(*options, OptionsOf(camera, ranges, choice)))
    return JudgeActivation(model, *production, model.holdout.nested.mae_mm);
  auto again = TrainModel(set.samples, *options);
  if (!again.ok()) {
    return {false, theirs + " cannot be held out on the same samples (" +
                       again.status().message() + "): not activated"};
  }
  return JudgeActivation(model, *production, again->holdout.nested.mae_mm);
}

Result<Trained> Training::Train(const std::string& camera_id,
                                const std::vector<int64_t>& run_ids,
                                const std::optional<std::vector<double>>& boundaries,
                                Activation activate,
                                const std::function<bool()>& abandoned,
                                const TrainChoice& choice) {
  auto start = std::chrono::steady_clock::now();
  auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
        .count();
  };
  auto fail = [&](Status s) {
    observer_.OnTraining(seconds(), false);
    return s;
  };
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  auto camera = store_.cameras().Get(camera_id);
  if (!camera.ok()) return fail(camera.status());
  auto ranges = LightRanges::Make(boundaries ? *boundaries : camera->boundaries_lux);
  if (!ranges.ok()) return fail(ranges.status());
  auto set = store_.runs().LoadTrainingSet(camera_id, run_ids);
  if (!set.ok()) return fail(set.status());
  if (set->samples.empty()) {
    return fail(FailedPrecondition("camera '" + camera_id +
                                   "' has no samples to train on; upload a run first"));
  }
  auto model = Fit(camera_id, *camera, *ranges, *set, choice);
  if (!model.ok()) return fail(model.status());
  std::optional<ActivationVerdict> verdict;
  if (activate == Activation::kIfBetter)
    verdict = Judge(camera_id, *camera, *ranges, *set, choice, *model);
  // A caller that gave up (deadline passed, cancelled) gets no version stored behind
  // its back.
  if (abandoned && abandoned()) {
    return fail(Status(Code::kDeadlineExceeded,
                       "the caller's deadline passed or it cancelled; nothing stored"));
  }
  const bool now = activate == Activation::kYes || (verdict && verdict->activate);
  auto handle = versions_.Add(std::move(model).value(), now);
  if (!handle.ok()) return fail(handle.status());
  observer_.OnTraining(seconds(), true);
  const ModelVersion& m = **handle;
  spdlog::info(
      "camera {}: trained version {} on {} samples, serving {} ({}): MAE raw {:.3f} -> "
      "{:.3f} mm, nested held-out {:.3f} mm",
      camera_id, m.version, m.sample_count, MethodName(m.method), m.features.ToString(),
      m.raw.mae_mm, m.ranged.mae_mm, m.holdout.nested.mae_mm);
  if (verdict)
    spdlog::info("camera {}: version {}: {}", camera_id, m.version, verdict->why);
  return Trained{*handle, verdict};
}

Status Training::Retrace(const std::string& camera_id, const ModelVersion& m,
                         CalibrationReport& report) {
  LUXPOSE_ASSIGN_OR_RETURN(auto camera, store_.cameras().Get(camera_id));
  auto set = store_.runs().LoadTrainingSet(camera_id, m.run_ids);
  if (!set.ok()) {
    return FailedPrecondition(
        "the runs version " + std::to_string(m.version) +
        " was trained on cannot be loaded: " + set.status().message());
  }
  if (set->samples.size() != m.sample_count) {
    return FailedPrecondition("version " + std::to_string(m.version) +
                              " was trained on " + std::to_string(m.sample_count) +
                              " samples; its runs now hold " +
                              std::to_string(set->samples.size()));
  }
  LUXPOSE_ASSIGN_OR_RETURN(auto options,
                           RetrainOptionsOf(m, camera.min_samples_per_range));
  LUXPOSE_ASSIGN_OR_RETURN(auto again, TrainModel(set->samples, options, &report.trace));
  if (again.method != m.method || again.features != m.features ||
      again.light_ranges.boundaries() != m.light_ranges.boundaries()) {
    return Internal("retraining version " + std::to_string(m.version) +
                    " did not choose what it chose (" + MethodName(again.method) + " " +
                    again.features.ToString() + " vs " + MethodName(m.method) + " " +
                    m.features.ToString() + ")");
  }
  report.samples = std::move(set->samples);
  report.fixed_boundaries = options.light_ranges.boundaries();
  return Status::Ok();
}

Result<CalibrationReport> Training::Report(const std::string& camera_id,
                                           int64_t version) {
  LUXPOSE_ASSIGN_OR_RETURN(auto model,
                           ChooseModel(versions_, store_, camera_id, {version, ""}));
  const ModelVersion& m = *model;
  if (m.origin) {
    return FailedPrecondition("version " + std::to_string(m.version) +
                              " was imported from camera '" + m.origin->camera_id +
                              "' (version " + std::to_string(m.origin->version) +
                              "); its training samples are on the server it came from");
  }
  CalibrationReport report;
  LUXPOSE_RETURN_IF_ERROR(Retrace(camera_id, m, report));
  report.model = model;
  LUXPOSE_ASSIGN_OR_RETURN(
      report.verifications,
      store_.verifications().List(camera_id, 0, kMaxReportVerifications, true));
  LUXPOSE_ASSIGN_OR_RETURN(report.extrinsics, store_.extrinsics().Current(camera_id));
  return report;
}

Result<ModelHandle> Training::Import(const std::string& camera_id, ModelVersion model,
                                     bool activate) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  LUXPOSE_RETURN_IF_ERROR(store_.cameras().Get(camera_id).status());
  LUXPOSE_RETURN_IF_ERROR(ValidateImported(model));
  for (size_t i = 0; i < model.ranges.size(); ++i) {
    RangeModel& r = model.ranges[i];
    r.index = static_cast<int>(i);
    r.lux_lo = model.light_ranges.lo(r.index);
    r.lux_hi = model.light_ranges.hi(r.index);
  }
  if (!model.origin) {
    model.origin = Origin{model.camera_id, model.version, model.server_build,
                          model.trained_at_unix, 0};
  }
  model.origin->imported_at_unix = NowUnix();
  model.camera_id = camera_id;
  auto handle = versions_.Add(std::move(model), activate);
  if (handle.ok()) {
    spdlog::info("camera {}: imported version {} (from {} version {})", camera_id,
                 (*handle)->version, (*handle)->origin->camera_id,
                 (*handle)->origin->version);
  }
  return handle;
}

Result<std::vector<AliasMove>> Training::CurrentAliases(const std::string& camera_id,
                                                        const std::string& cell_id) {
  if (!camera_id.empty()) LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  if (!cell_id.empty()) LUXPOSE_RETURN_IF_ERROR(ValidateId("cell id", cell_id));
  auto all = store_.versions().ListAliases(camera_id);
  if (!all.ok() || cell_id.empty()) return all;
  std::vector<AliasMove> out;
  for (auto& a : *all) {
    if (cameras_.CellOf(a.camera_id) == cell_id) out.push_back(std::move(a));
  }
  return out;
}

}  // namespace luxpose::server
