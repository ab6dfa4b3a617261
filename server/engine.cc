#include "server/engine.h"

#include <spdlog/spdlog.h>

#include <chrono>

#include "model/trainer.h"
#include "server/vision/dictionary.h"

namespace luxpose::server {

Result<std::unique_ptr<Engine>> Engine::Open(const EngineOptions& options) {
  auto store = storage::Store::Open(options.db_path);
  if (!store.ok()) return store.status();
  std::unique_ptr<Engine> engine(new Engine(options, std::move(store).value()));
  LUXPOSE_RETURN_IF_ERROR(engine->LoadServingModels());
  return engine;
}

Status Engine::LoadServingModels() {
  auto cameras = store_->ListCameras();
  if (!cameras.ok()) return cameras.status();
  size_t loaded = 0;
  for (const Camera& c : *cameras) {
    auto latest = store_->LatestModelVersion(c.id);
    if (!latest.ok()) return latest.status();
    if (!latest->has_value()) continue;
    models_.Publish(std::make_shared<const ModelVersion>(std::move(**latest)), true);
    ++loaded;
  }
  spdlog::info("loaded {} cameras, {} serving a model", cameras->size(), loaded);
  return Status::Ok();
}

CameraView Engine::View(Camera camera) const {
  ModelHandle serving = models_.Serving(camera.id);
  return {std::move(camera), serving ? serving->version : 0};
}

Result<CameraView> Engine::RegisterCamera(Camera camera) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCamera(camera));
  if (camera.vision) {
    auto dict = vision::DictionaryId(camera.vision->marker.dictionary);
    if (!dict.ok()) return dict.status();
  }
  auto created = store_->CreateCamera(std::move(camera));
  if (!created.ok()) return created.status();
  spdlog::info("registered camera {} (cell '{}', boundaries {})", created->id,
               created->cell_id, FormatBoundaries(created->boundaries_lux));
  return View(std::move(created).value());
}

Result<CameraView> Engine::GetCamera(const std::string& camera_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  auto camera = store_->GetCamera(camera_id);
  if (!camera.ok()) return camera.status();
  return View(std::move(camera).value());
}

Result<std::vector<CameraView>> Engine::ListCameras(const std::string& cell_id) {
  if (!cell_id.empty()) LUXPOSE_RETURN_IF_ERROR(ValidateId("cell id", cell_id));
  auto cameras = store_->ListCameras(cell_id);
  if (!cameras.ok()) return cameras.status();
  std::vector<CameraView> out;
  for (Camera& c : *cameras) out.push_back(View(std::move(c)));
  return out;
}

Result<storage::CameraDeletion> Engine::DeleteCamera(const std::string& camera_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  auto deleted = store_->DeleteCamera(camera_id);
  if (!deleted.ok()) return deleted.status();
  models_.Forget(camera_id);
  {
    std::lock_guard lock(detectors_mu_);
    detectors_.erase(camera_id);
  }
  spdlog::info("deleted camera {}: {} runs, {} samples, {} versions", camera_id,
               deleted->runs, deleted->samples, deleted->versions);
  return deleted;
}

Result<UploadOutcome> Engine::UploadRun(
    const std::string& camera_id, const storage::RunMeta& meta,
    const std::vector<Sample>& samples, bool skip_invalid,
    const std::vector<SampleProblem>& known_problems) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  if (samples.size() > options_.max_samples_per_run) {
    return ResourceExhausted("run has more than " +
                             std::to_string(options_.max_samples_per_run) +
                             " samples, the server's maximum per run");
  }
  UploadOutcome out;
  std::vector<Sample> valid;
  valid.reserve(samples.size());
  auto known = known_problems.begin();
  for (size_t i = 0; i < samples.size(); ++i) {
    std::optional<FieldError> e;
    if (known != known_problems.end() && known->row == i + 1) {
      e = (known++)->error;
    } else {
      e = CheckSample(samples[i]);
    }
    if (e) {
      ++out.rejected;
      if (out.problems.size() < options_.max_listed_errors)
        out.problems.push_back({i + 1, *e});
      continue;
    }
    if (samples[i].detection) out.detected_rows.push_back(i + 1);
    valid.push_back(samples[i]);
  }
  if (out.rejected > 0 && !skip_invalid) {
    std::string msg = "run rejected, nothing stored: " + std::to_string(out.rejected) +
                      " of " + std::to_string(samples.size()) + " samples are invalid";
    for (size_t i = 0; i < out.problems.size() && i < 5; ++i) {
      const auto& p = out.problems[i];
      msg += "; sample " + std::to_string(p.row) + " " + p.error.field + ": " +
             p.error.reason;
    }
    if (out.problems.size() > 5) msg += "; ...";
    return InvalidArgument(msg + " (upload with skip_invalid to drop invalid samples)");
  }
  if (valid.empty()) {
    return InvalidArgument(samples.empty() ? "run has no samples; accepted: at least one"
                                           : "run has no valid samples; nothing stored");
  }
  auto run = store_->InsertRun(camera_id, meta, valid);
  if (!run.ok()) return run.status();
  out.run = std::move(run).value();
  out.accepted = valid.size();
  spdlog::info("camera {}: stored run {} ({} samples, {} rejected)", camera_id,
               out.run.id, out.accepted, out.rejected);
  return out;
}

Result<std::vector<storage::Run>> Engine::ListRuns(const std::string& camera_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  return store_->ListRuns(camera_id);
}

Result<int64_t> Engine::DeleteRun(const std::string& camera_id, int64_t run_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  return store_->DeleteRun(camera_id, run_id);
}

Result<ModelHandle> Engine::Train(const std::string& camera_id,
                                  const std::vector<int64_t>& run_ids,
                                  const std::optional<std::vector<double>>& boundaries) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  auto camera = store_->GetCamera(camera_id);
  if (!camera.ok()) return camera.status();
  auto ranges = LightRanges::Make(boundaries ? *boundaries : camera->boundaries_lux);
  if (!ranges.ok()) return ranges.status();
  auto set = store_->LoadTrainingSet(camera_id, run_ids);
  if (!set.ok()) return set.status();
  if (set->samples.empty()) {
    return FailedPrecondition("camera '" + camera_id +
                              "' has no samples to train on; upload a run first");
  }

  TrainOptions options;
  options.light_ranges = *ranges;
  options.min_samples_per_range = camera->min_samples_per_range;
  auto trained = TrainModel(set->samples, options);
  if (!trained.ok()) return trained.status();

  ModelVersion model = std::move(trained).value();
  model.camera_id = camera_id;
  model.run_ids = set->run_ids;
  model.server_build = options_.server_build;
  model.trained_at_unix = std::chrono::duration_cast<std::chrono::seconds>(
                              std::chrono::system_clock::now().time_since_epoch())
                              .count();
  auto version = store_->InsertModelVersion(model);
  if (!version.ok()) return version.status();
  model.version = *version;
  auto handle = std::make_shared<const ModelVersion>(std::move(model));
  models_.Publish(handle, true);
  spdlog::info(
      "camera {}: trained version {} on {} samples (MAE raw {:.3f} -> ranged {:.3f} mm)",
      camera_id, handle->version, handle->sample_count, handle->raw.mae_mm,
      handle->ranged.mae_mm);
  return handle;
}

Result<std::vector<ModelVersion>> Engine::ListModels(const std::string& camera_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  return store_->ListModelVersions(camera_id);
}

Result<ModelHandle> Engine::GetModel(const std::string& camera_id, int64_t version) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  if (version <= 0) {
    return InvalidArgument("version " + std::to_string(version) +
                           " is not a version number; accepted: 1 or more");
  }
  if (ModelHandle loaded = models_.Loaded(camera_id, version)) return loaded;
  auto stored = store_->GetModelVersion(camera_id, version);
  if (!stored.ok()) return stored.status();
  return ModelHandle(std::make_shared<const ModelVersion>(std::move(stored).value()));
}

Result<ModelHandle> Engine::ModelFor(const std::string& camera_id, int64_t version) {
  if (version < 0) {
    return InvalidArgument(
        "version " + std::to_string(version) +
        " is negative; accepted: 0 (the serving version) or a version number");
  }
  if (version == 0) {
    if (ModelHandle serving = models_.Serving(camera_id)) return serving;
    LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
    auto camera = store_->GetCamera(camera_id);
    if (!camera.ok()) return camera.status();
    return FailedPrecondition("camera '" + camera_id +
                              "' has no trained model; train it first");
  }
  if (ModelHandle loaded = models_.Loaded(camera_id, version)) return loaded;
  // An older version is loaded once, on first use, and stays loaded.
  auto model = GetModel(camera_id, version);
  if (!model.ok()) return model.status();
  models_.Publish(*model, false);
  return model;
}

Result<PredictOutcome> Engine::Predict(const std::string& camera_id, const Measurement& m,
                                       int64_t version, bool allow_extrapolation) {
  auto model = ModelFor(camera_id, version);
  if (!model.ok()) return model.status();
  auto c = Correct(**model, m, allow_extrapolation);
  if (!c.ok()) return c.status();
  return PredictOutcome{*c, (*model)->version};
}

}  // namespace luxpose::server
