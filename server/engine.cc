#include "server/engine.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "common/clock.h"
#include "common/text.h"
#include "model/retrain.h"
#include "model/trainer.h"
#include "model/version_checks.h"
#include "storage/database.h"
#include "vision/dictionary.h"

namespace luxpose::server {

Engine::Engine(EngineOptions options, std::unique_ptr<storage::Store> store,
               EngineObserver* observer)
    : options_(std::move(options)),
      store_(std::move(store)),
      observer_(observer ? observer : &no_observer_),
      versions_(*store_, *observer_, [this](const std::string& c) { ForgetCaches(c); }),
      extrinsics_(*store_, versions_.events()) {}

Engine::~Engine() = default;

Result<std::unique_ptr<Engine>> Engine::Open(const EngineOptions& options,
                                             EngineObserver* observer) {
  LUXPOSE_ASSIGN_OR_RETURN(auto store, storage::Store::Open(options.db_path));
  std::unique_ptr<Engine> engine(new Engine(options, std::move(store), observer));
  LUXPOSE_RETURN_IF_ERROR(engine->versions_.LoadServing());
  LUXPOSE_RETURN_IF_ERROR(engine->extrinsics_.LoadAll());
  engine->ReportStoredCounts();
  if (storage::Database::IsPostgresUrl(options.db_path)) {
    engine->replicas_ = std::make_unique<ReplicaSource>(
        options.db_path, *engine->store_, engine->versions_, engine->extrinsics_);
  }
  return engine;
}

void Engine::ReportStoredCounts() {
  auto counts = store_->CountRunsAndSamples();
  if (counts.ok()) observer_->OnStoredCounts(counts->first, counts->second);
}

CameraView Engine::View(Camera camera) const {
  CameraView view;
  view.aliases = versions_.Aliases(camera.id);
  auto production = view.aliases.find(kProductionAlias);
  view.serving_version = production == view.aliases.end() ? 0 : production->second;
  view.camera = std::move(camera);
  return view;
}

Result<CameraView> Engine::RegisterCamera(Camera camera) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCamera(camera));
  if (camera.vision)
    LUXPOSE_RETURN_IF_ERROR(vision::CheckMarkerSpec(camera.vision->marker));
  LUXPOSE_ASSIGN_OR_RETURN(auto created, store_->CreateCamera(std::move(camera)));
  spdlog::info("registered camera {} (cell '{}', boundaries {})", created.id,
               created.cell_id, FormatBoundaries(created.boundaries_lux));
  return View(std::move(created));
}

Result<CameraView> Engine::GetCamera(const std::string& camera_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(auto camera, store_->GetCamera(camera_id));
  return View(std::move(camera));
}

Result<std::vector<CameraView>> Engine::ListCameras(const std::string& cell_id) {
  if (!cell_id.empty()) LUXPOSE_RETURN_IF_ERROR(ValidateId("cell id", cell_id));
  LUXPOSE_ASSIGN_OR_RETURN(auto cameras, store_->ListCameras(cell_id));
  std::vector<CameraView> out;
  for (Camera& c : cameras) out.push_back(View(std::move(c)));
  return out;
}

Result<CameraDeletion> Engine::DeleteCamera(const std::string& camera_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(auto deleted, versions_.DeleteCamera(camera_id));
  ReportStoredCounts();
  spdlog::info("deleted camera {}: {} runs, {} samples, {} versions", camera_id,
               deleted.runs, deleted.samples, deleted.versions);
  return deleted;
}

void Engine::ForgetCaches(const std::string& camera_id) {
  extrinsics_.Forget(camera_id);
  {
    std::lock_guard lock(detectors_mu_);
    detectors_.erase(camera_id);
  }
  std::lock_guard lock(cells_mu_);
  cells_.erase(camera_id);
}

Result<std::unique_ptr<RunUpload>> Engine::BeginUpload(const std::string& camera_id,
                                                       const RunMeta& meta,
                                                       bool skip_invalid) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  LUXPOSE_RETURN_IF_ERROR(CheckTextLength("note", meta.note));
  LUXPOSE_RETURN_IF_ERROR(CheckTextLength("source_file", meta.source_file));
  if (!meta.idempotency_key.empty())
    LUXPOSE_RETURN_IF_ERROR(ValidateId("idempotency_key", meta.idempotency_key));
  if (auto c = store_->GetCamera(camera_id); !c.ok()) return c.status();
  return std::make_unique<RunUpload>(*this, *store_, camera_id, meta, skip_invalid);
}

Result<std::optional<UploadOutcome>> Engine::PriorUpload(const std::string& camera_id,
                                                         const std::string& key) {
  if (key.empty()) return std::optional<UploadOutcome>();
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  LUXPOSE_RETURN_IF_ERROR(ValidateId("idempotency_key", key));
  LUXPOSE_ASSIGN_OR_RETURN(auto prior, store_->FindRunByKey(camera_id, key));
  if (!prior) return std::optional<UploadOutcome>();
  return std::optional<UploadOutcome>(ReplayOf(*prior));
}

void Engine::RunStored(const std::string& camera_id, const UploadOutcome& out) {
  ReportStoredCounts();
  spdlog::info("camera {}: stored run {} ({} samples, {} rejected)", camera_id,
               out.run.id, out.accepted, out.rejected);
}

Result<std::vector<Run>> Engine::ListRuns(const std::string& camera_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  return store_->ListRuns(camera_id);
}

Result<int64_t> Engine::DeleteRun(const std::string& camera_id, int64_t run_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  auto deleted = store_->DeleteRun(camera_id, run_id);
  if (deleted.ok()) ReportStoredCounts();
  return deleted;
}

Result<ModelHandle> Engine::Train(const std::string& camera_id,
                                  const std::vector<int64_t>& run_ids,
                                  const std::optional<std::vector<double>>& boundaries,
                                  bool activate, const std::function<bool()>& abandoned,
                                  const TrainChoice& choice) {
  auto start = std::chrono::steady_clock::now();
  auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
        .count();
  };
  auto fail = [&](Status s) {
    observer_->OnTraining(seconds(), false);
    return s;
  };
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  auto camera = store_->GetCamera(camera_id);
  if (!camera.ok()) return fail(camera.status());
  auto ranges = LightRanges::Make(boundaries ? *boundaries : camera->boundaries_lux);
  if (!ranges.ok()) return fail(ranges.status());
  auto set = store_->LoadTrainingSet(camera_id, run_ids);
  if (!set.ok()) return fail(set.status());
  if (set->samples.empty()) {
    return fail(FailedPrecondition("camera '" + camera_id +
                                   "' has no samples to train on; upload a run first"));
  }

  TrainOptions options;
  options.light_ranges = *ranges;
  options.min_samples_per_range = camera->min_samples_per_range;
  options.method = choice.method;
  options.features = choice.features;
  options.confidence = choice.confidence;
  options.interval_scale = choice.interval_scale;
  auto trained = TrainModel(set->samples, options);
  if (!trained.ok()) return fail(trained.status());

  ModelVersion model = std::move(trained).value();
  model.camera_id = camera_id;
  model.run_ids = set->run_ids;
  model.server_build = options_.server_build;
  model.trained_at_unix = NowUnix();
  // The identity set here is checked too (TrainModel checked the rest).
  if (Status checked = CheckVersion(model); !checked.ok())
    return fail(FailedPrecondition("nothing stored: " + checked.message()));
  // A caller that gave up (deadline passed, cancelled) gets no version stored behind
  // its back.
  if (abandoned && abandoned()) {
    return fail(Status(Code::kDeadlineExceeded,
                       "the caller's deadline passed or it cancelled; nothing stored"));
  }
  auto handle = versions_.Add(std::move(model), activate);
  if (!handle.ok()) return fail(handle.status());
  observer_->OnTraining(seconds(), true);
  spdlog::info(
      "camera {}: trained version {} on {} samples, serving {} ({}): MAE raw {:.3f} -> "
      "{:.3f} mm, nested held-out {:.3f} mm",
      camera_id, (*handle)->version, (*handle)->sample_count,
      MethodName((*handle)->method), (*handle)->features.ToString(),
      (*handle)->raw.mae_mm, (*handle)->ranged.mae_mm, (*handle)->holdout.nested.mae_mm);
  return handle;
}

Result<CalibrationReport> Engine::Report(const std::string& camera_id, int64_t version) {
  LUXPOSE_ASSIGN_OR_RETURN(auto model, ModelFor(camera_id, {version, ""}));
  const ModelVersion& m = *model;
  if (m.origin) {
    return FailedPrecondition("version " + std::to_string(m.version) +
                              " was imported from camera '" + m.origin->camera_id +
                              "' (version " + std::to_string(m.origin->version) +
                              "); its training samples are on the server it came from");
  }
  LUXPOSE_ASSIGN_OR_RETURN(auto camera, store_->GetCamera(camera_id));
  auto set = store_->LoadTrainingSet(camera_id, m.run_ids);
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

  CalibrationReport report;
  LUXPOSE_ASSIGN_OR_RETURN(auto again, TrainModel(set->samples, options, &report.trace));
  if (again.method != m.method || again.features != m.features ||
      again.light_ranges.boundaries() != m.light_ranges.boundaries()) {
    return Internal("retraining version " + std::to_string(m.version) +
                    " did not choose what it chose (" + MethodName(again.method) + " " +
                    again.features.ToString() + " vs " + MethodName(m.method) + " " +
                    m.features.ToString() + ")");
  }
  report.model = model;
  report.samples = std::move(set->samples);
  report.fixed_boundaries = options.light_ranges.boundaries();
  LUXPOSE_ASSIGN_OR_RETURN(
      report.verifications,
      store_->ListVerifications(camera_id, 0, kMaxReportVerifications, true));
  LUXPOSE_ASSIGN_OR_RETURN(report.extrinsics, store_->CurrentExtrinsics(camera_id));
  return report;
}

Result<ModelHandle> Engine::Import(const std::string& camera_id, ModelVersion model,
                                   bool activate) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  LUXPOSE_RETURN_IF_ERROR(store_->GetCamera(camera_id).status());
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

std::optional<std::string> Engine::CellOfKnown(const std::string& camera_id) {
  {
    std::lock_guard lock(cells_mu_);
    auto it = cells_.find(camera_id);
    if (it != cells_.end()) return it->second;
  }
  auto camera = store_->GetCamera(camera_id);
  if (!camera.ok()) return std::nullopt;
  std::lock_guard lock(cells_mu_);
  return cells_.emplace(camera_id, camera->cell_id).first->second;
}

std::string Engine::CellOf(const std::string& camera_id) {
  return CellOfKnown(camera_id).value_or("");
}

Result<std::vector<AliasMove>> Engine::CurrentAliases(
    const std::string& camera_id, const std::string& cell_id) {
  if (!camera_id.empty()) LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  if (!cell_id.empty()) LUXPOSE_RETURN_IF_ERROR(ValidateId("cell id", cell_id));
  auto all = store_->ListAliases(camera_id);
  if (!all.ok() || cell_id.empty()) return all;
  std::vector<AliasMove> out;
  for (auto& a : *all) {
    if (CellOf(a.camera_id) == cell_id) out.push_back(std::move(a));
  }
  return out;
}

Result<ModelHandle> Engine::ModelFor(const std::string& camera_id,
                                     const ModelChoice& choice) {
  if (choice.version < 0) {
    return InvalidArgument("version " + std::to_string(choice.version) +
                           " is negative; accepted: 0 (production) or a version number");
  }
  if (choice.version > 0 && !choice.alias.empty()) {
    return InvalidArgument("give a version or an alias, not both");
  }
  if (!choice.alias.empty()) LUXPOSE_RETURN_IF_ERROR(ValidateId("alias", choice.alias));
  if (choice.version > 0) {
    // An older version is loaded once, on first use, and stays loaded.
    return versions_.Load(camera_id, choice.version);
  }
  const std::string& alias =
      choice.alias.empty() ? kProductionAlias : choice.alias;
  if (ModelHandle model = versions_.Aliased(camera_id, alias)) return model;
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  LUXPOSE_RETURN_IF_ERROR(store_->GetCamera(camera_id).status());
  if (choice.alias.empty()) {
    return FailedPrecondition("camera '" + camera_id +
                              "' has no trained model; train it first");
  }
  return NotFound("camera '" + camera_id + "' has no alias " + Quoted(choice.alias));
}

Result<PredictOutcome> Engine::CorrectWith(const ModelHandle& model, const Measurement& m,
                                           bool allow_extrapolation, double confidence) {
  return CorrectWith(model, extrinsics_.Of(model->camera_id), m, allow_extrapolation,
                     confidence);
}

Result<PredictOutcome> Engine::CorrectWith(const ModelHandle& model,
                                           const ExtrinsicsHandle& extrinsics,
                                           const Measurement& m, bool allow_extrapolation,
                                           double confidence) {
  auto c = Correct(*model, m, allow_extrapolation, confidence);
  if (!c.ok()) {
    observer_->OnRejection(RefusalReason(*model, m));
    return c.status();
  }
  observer_->OnPrediction(model->camera_id, c->range);
  return PredictOutcome{*c, model->version, extrinsics};
}

Result<PredictOutcome> Engine::Predict(const std::string& camera_id, const Measurement& m,
                                       const ModelChoice& choice,
                                       bool allow_extrapolation, double confidence) {
  auto model = ModelFor(camera_id, choice);
  if (!model.ok()) {
    if (model.status().code() == Code::kFailedPrecondition)
      observer_->OnRejection("no_model");
    return model.status();
  }
  return CorrectWith(*model, m, allow_extrapolation, confidence);
}

}  // namespace luxpose::server
