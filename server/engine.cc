#include "server/engine.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "common/clock.h"
#include "model/trainer.h"
#include "server/vision/dictionary.h"
#include "storage/change_feed.h"
#include "storage/database.h"

namespace luxpose::server {

Result<std::unique_ptr<Engine>> Engine::Open(const EngineOptions& options,
                                             EngineObserver* observer) {
  auto store = storage::Store::Open(options.db_path);
  if (!store.ok()) return store.status();
  std::unique_ptr<Engine> engine(new Engine(options, std::move(store).value(), observer));
  LUXPOSE_RETURN_IF_ERROR(engine->LoadServingModels());
  engine->ReportStoredCounts();
  if (storage::Database::IsPostgresUrl(options.db_path)) {
    Engine* e = engine.get();
    engine->follower_ = std::thread([e] { e->FollowChanges(); });
  }
  return engine;
}

Engine::~Engine() {
  stopping_ = true;
  if (follower_.joinable()) follower_.join();
}

void Engine::FollowChanges() {
  using namespace std::chrono_literals;
  std::unique_ptr<storage::ChangeFeed> feed;
  bool warned = false;
  while (!stopping_) {
    if (!feed) {
      auto opened = storage::ChangeFeed::Open(options_.db_path);
      if (!opened.ok()) {
        if (!warned) spdlog::warn("{}; retrying", opened.status().message());
        warned = true;
        for (int i = 0; i < 5 && !stopping_; ++i) std::this_thread::sleep_for(100ms);
        continue;
      }
      feed = std::move(opened).value();
      warned = false;
      // Notifications sent while not listening are lost: take everything from the store.
      if (Status s = SyncAll(); !s.ok()) spdlog::warn("resync: {}", s.ToString());
      spdlog::info("following the model changes of other servers");
    }
    auto cameras = feed->Wait(200ms);
    if (!cameras.ok()) {
      spdlog::warn("{}; reconnecting", cameras.status().message());
      feed.reset();
      continue;
    }
    std::sort(cameras->begin(), cameras->end());
    cameras->erase(std::unique(cameras->begin(), cameras->end()), cameras->end());
    for (const std::string& camera_id : *cameras) {
      if (Status s = SyncCamera(camera_id); !s.ok())
        spdlog::warn("camera {}: sync: {}", camera_id, s.ToString());
    }
  }
}

Status Engine::SyncCamera(const std::string& camera_id) {
  std::lock_guard lock(aliases_mu_);
  auto camera = store_->GetCamera(camera_id);
  if (!camera.ok()) {
    if (camera.status().code() != Code::kNotFound) return camera.status();
    if (!models_.Aliases(camera_id).empty() || versions_.count(camera_id))
      Forget(camera_id);
    return Status::Ok();
  }
  // Versions made or deleted elsewhere, before the alias moves that may follow them.
  auto numbers = store_->ListVersionNumbers(camera_id);
  if (!numbers.ok()) return numbers.status();
  std::set<int64_t> now;
  for (const auto& n : *numbers) now.insert(n.second);
  std::set<int64_t>& known = versions_[camera_id];
  for (int64_t v : now) {
    if (!known.count(v))
      events_.Publish({ModelEvent::kVersionCreated, camera_id, "", v, 0, 0});
  }
  for (int64_t v : known) {
    if (now.count(v)) continue;
    models_.Unload(camera_id, v);
    events_.Publish({ModelEvent::kVersionDeleted, camera_id, "", v, 0, 0});
    observer_->OnVersionDeleted(camera_id, v);
  }
  known = std::move(now);
  auto stored = store_->ListAliases(camera_id);
  if (!stored.ok()) return stored.status();
  std::map<std::string, int64_t> memory = models_.Aliases(camera_id);
  for (const storage::AliasMove& a : *stored) {
    auto it = memory.find(a.alias);
    if (it != memory.end() && it->second == a.version) continue;
    auto model = LoadVersion(camera_id, a.version);
    if (!model.ok()) return model.status();
    if (it == memory.end()) observer_->OnVersion(**model);
    LUXPOSE_RETURN_IF_ERROR(PublishAlias(
        {camera_id, a.alias, a.version, it == memory.end() ? 0 : it->second}));
  }
  return Status::Ok();
}

Status Engine::SyncAll() {
  auto aliases = store_->ListAliases();
  if (!aliases.ok()) return aliases.status();
  std::vector<std::string> cameras;
  for (const auto& a : *aliases) cameras.push_back(a.camera_id);
  cameras.erase(std::unique(cameras.begin(), cameras.end()), cameras.end());
  for (const std::string& c : cameras) LUXPOSE_RETURN_IF_ERROR(SyncCamera(c));
  return Status::Ok();
}

Status Engine::LoadServingModels() {
  auto aliases = store_->ListAliases();
  if (!aliases.ok()) return aliases.status();
  for (const storage::AliasMove& a : *aliases) {
    auto model = LoadVersion(a.camera_id, a.version);
    if (!model.ok()) return model.status();
    LUXPOSE_RETURN_IF_ERROR(models_.SetAlias(a.camera_id, a.alias, a.version));
    observer_->OnVersion(**model);
    if (a.alias == storage::kProductionAlias) observer_->OnProduction(**model);
  }
  auto numbers = store_->ListVersionNumbers();
  if (!numbers.ok()) return numbers.status();
  {
    std::lock_guard lock(aliases_mu_);
    for (const auto& [camera_id, version] : *numbers)
      versions_[camera_id].insert(version);
  }
  spdlog::info("loaded {} aliased model versions", aliases->size());
  return Status::Ok();
}

void Engine::ReportStoredCounts() {
  auto counts = store_->CountRunsAndSamples();
  if (counts.ok()) observer_->OnStoredCounts(counts->first, counts->second);
}

CameraView Engine::View(Camera camera) const {
  CameraView view;
  view.aliases = models_.Aliases(camera.id);
  auto production = view.aliases.find(storage::kProductionAlias);
  view.serving_version = production == view.aliases.end() ? 0 : production->second;
  view.camera = std::move(camera);
  return view;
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
  std::unique_lock lock(aliases_mu_);
  auto deleted = store_->DeleteCamera(camera_id);
  if (!deleted.ok()) return deleted.status();
  Forget(camera_id);
  lock.unlock();
  ReportStoredCounts();
  spdlog::info("deleted camera {}: {} runs, {} samples, {} versions", camera_id,
               deleted->runs, deleted->samples, deleted->versions);
  return deleted;
}

void Engine::Forget(const std::string& camera_id) {
  models_.Forget(camera_id);
  versions_.erase(camera_id);
  {
    std::lock_guard lock(detectors_mu_);
    detectors_.erase(camera_id);
  }
  {
    std::lock_guard lock(cells_mu_);
    cells_.erase(camera_id);
  }
  events_.Publish({ModelEvent::kCameraDeleted, camera_id, "", 0, 0, 0});
  observer_->OnCameraDeleted(camera_id);
}

Result<std::unique_ptr<RunUpload>> Engine::BeginUpload(const std::string& camera_id,
                                                       const storage::RunMeta& meta,
                                                       bool skip_invalid) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  if (auto c = store_->GetCamera(camera_id); !c.ok()) return c.status();
  return std::make_unique<RunUpload>(*this, *store_, camera_id, meta, skip_invalid);
}

void Engine::RunStored(const std::string& camera_id, const UploadOutcome& out) {
  ReportStoredCounts();
  spdlog::info("camera {}: stored run {} ({} samples, {} rejected)", camera_id,
               out.run.id, out.accepted, out.rejected);
}

Result<std::vector<storage::Run>> Engine::ListRuns(const std::string& camera_id) {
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
  auto trained = TrainModel(set->samples, options);
  if (!trained.ok()) return fail(trained.status());

  ModelVersion model = std::move(trained).value();
  model.camera_id = camera_id;
  model.run_ids = set->run_ids;
  model.server_build = options_.server_build;
  model.trained_at_unix = NowUnix();
  // A caller that gave up (deadline passed, cancelled) gets no version stored behind
  // its back.
  if (abandoned && abandoned()) {
    return fail(Status(Code::kDeadlineExceeded,
                       "the caller's deadline passed or it cancelled; nothing stored"));
  }
  auto handle = StoreVersion(std::move(model), activate);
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
  auto model = ModelFor(camera_id, {version, ""});
  if (!model.ok()) return model.status();
  const ModelVersion& m = **model;
  if (m.origin) {
    return FailedPrecondition("version " + std::to_string(m.version) +
                              " was imported from camera '" + m.origin->camera_id +
                              "' (version " + std::to_string(m.origin->version) +
                              "); its training samples are on the server it came from");
  }
  auto camera = store_->GetCamera(camera_id);
  if (!camera.ok()) return camera.status();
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
  // The same options as the training: its fixed boundaries and what it forced are in
  // its candidates.
  TrainOptions options;
  options.min_samples_per_range = camera->min_samples_per_range;
  options.confidence =
      m.interval.confidence > 0 ? m.interval.confidence : kDefaultConfidence;
  std::vector<double> fixed;
  bool one_method = !m.candidates.empty(), one_features = !m.candidates.empty();
  for (const Candidate& c : m.candidates) {
    if (c.method == Method::kFixed) fixed = c.boundaries;
    one_method = one_method && c.method == m.candidates.front().method;
    one_features = one_features && c.features == m.candidates.front().features;
  }
  if (m.candidates.empty()) fixed = m.light_ranges.boundaries();  // an older version
  auto ranges = LightRanges::Make(fixed);
  if (!ranges.ok()) return ranges.status();
  options.light_ranges = *ranges;
  if (one_method || m.candidates.empty()) options.method = m.method;
  if (one_features || m.candidates.empty()) options.features = m.features;

  CalibrationReport report;
  auto again = TrainModel(set->samples, options, &report.trace);
  if (!again.ok()) return again.status();
  if (again->method != m.method || again->features != m.features ||
      again->light_ranges.boundaries() != m.light_ranges.boundaries()) {
    return Internal("retraining version " + std::to_string(m.version) +
                    " did not choose what it chose (" + MethodName(again->method) + " " +
                    again->features.ToString() + " vs " + MethodName(m.method) + " " +
                    m.features.ToString() + ")");
  }
  report.model = *model;
  report.samples = std::move(set->samples);
  report.fixed_boundaries = std::move(fixed);
  return report;
}

Result<ModelHandle> Engine::StoreVersion(ModelVersion model, bool activate) {
  std::lock_guard lock(aliases_mu_);
  std::optional<storage::AliasMove> moved;
  auto version = store_->InsertModelVersion(model, activate, &moved);
  if (!version.ok()) return version.status();
  model.version = *version;
  auto handle = std::make_shared<const ModelVersion>(std::move(model));
  models_.Load(handle);
  versions_[handle->camera_id].insert(handle->version);
  observer_->OnVersion(*handle);
  events_.Publish(
      {ModelEvent::kVersionCreated, handle->camera_id, "", handle->version, 0, 0});
  if (moved) LUXPOSE_RETURN_IF_ERROR(PublishAlias(*moved));
  return handle;
}

Status Engine::PublishAlias(const storage::AliasMove& move) {
  LUXPOSE_RETURN_IF_ERROR(models_.SetAlias(move.camera_id, move.alias, move.version));
  events_.Publish({ModelEvent::kAliasMoved, move.camera_id, move.alias, move.version,
                   move.previous_version, 0});
  if (move.alias == storage::kProductionAlias) {
    observer_->OnProduction(*models_.Loaded(move.camera_id, move.version));
  }
  spdlog::info("camera {}: {} -> version {} (was {})", move.camera_id, move.alias,
               move.version, move.previous_version);
  return Status::Ok();
}

Result<ModelHandle> Engine::Import(const std::string& camera_id, ModelVersion model,
                                   bool activate) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  auto camera = store_->GetCamera(camera_id);
  if (!camera.ok()) return camera.status();
  if (model.ranges.size() != model.light_ranges.count()) {
    return InvalidArgument("model has " + std::to_string(model.ranges.size()) +
                           " range models for " +
                           std::to_string(model.light_ranges.count()) + " light ranges");
  }
  auto check_fit = [](const LinearFit& f, const std::string& what) -> Status {
    const Coefficients& c = f.coef;
    for (double v : {c.intercept, c.x, c.y, c.z, c.lux, f.span.lux_min, f.span.lux_max,
                     f.span.z_min_mm, f.span.z_max_mm}) {
      if (!std::isfinite(v))
        return InvalidArgument(what + ": coefficients and spans must be finite");
    }
    if (f.span.lux_min > f.span.lux_max || f.span.z_min_mm > f.span.z_max_mm) {
      return InvalidArgument(what + ": its trained span is empty (min above max)");
    }
    return Status::Ok();
  };
  bool any = false;
  for (size_t i = 0; i < model.ranges.size(); ++i) {
    RangeModel& r = model.ranges[i];
    r.index = static_cast<int>(i);
    r.lux_lo = model.light_ranges.lo(r.index);
    r.lux_hi = model.light_ranges.hi(r.index);
    if (!r.fit) continue;
    any = true;
    LUXPOSE_RETURN_IF_ERROR(
        check_fit(*r.fit, "range " + model.light_ranges.Describe(r.index)));
  }
  if (!any) return InvalidArgument("model has no fitted light range");
  LUXPOSE_RETURN_IF_ERROR(check_fit(model.simple, "simple model"));
  if (!model.origin) {
    model.origin = Origin{model.camera_id, model.version, model.server_build,
                          model.trained_at_unix, 0};
  }
  model.origin->imported_at_unix = NowUnix();
  model.camera_id = camera_id;
  auto handle = StoreVersion(std::move(model), activate);
  if (handle.ok()) {
    spdlog::info("camera {}: imported version {} (from {} version {})", camera_id,
                 (*handle)->version, (*handle)->origin->camera_id,
                 (*handle)->origin->version);
  }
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

Result<ModelHandle> Engine::LoadVersion(const std::string& camera_id, int64_t version) {
  if (ModelHandle loaded = models_.Loaded(camera_id, version)) return loaded;
  auto model = GetModel(camera_id, version);
  if (!model.ok()) return model.status();
  models_.Load(*model);
  return model;
}

Status Engine::DeleteModel(const std::string& camera_id, int64_t version) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  std::lock_guard lock(aliases_mu_);
  LUXPOSE_RETURN_IF_ERROR(store_->DeleteModelVersion(camera_id, version));
  models_.Unload(camera_id, version);
  versions_[camera_id].erase(version);
  events_.Publish({ModelEvent::kVersionDeleted, camera_id, "", version, 0, 0});
  observer_->OnVersionDeleted(camera_id, version);
  return Status::Ok();
}

Result<storage::AliasMove> Engine::Activate(const std::string& camera_id, int64_t version,
                                            const std::string& alias) {
  std::string name = alias.empty() ? storage::kProductionAlias : alias;
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  LUXPOSE_RETURN_IF_ERROR(ValidateId("alias", name));
  // Load before the alias moves: a label may only point at a loaded version.
  auto model = LoadVersion(camera_id, version);
  if (!model.ok()) return model.status();
  std::lock_guard lock(aliases_mu_);
  auto move = store_->MoveAlias(camera_id, name, version);
  if (!move.ok()) return move.status();
  LUXPOSE_RETURN_IF_ERROR(PublishAlias(*move));
  return move;
}

Result<storage::AliasMove> Engine::Rollback(const std::string& camera_id,
                                            const std::string& alias) {
  std::string name = alias.empty() ? storage::kProductionAlias : alias;
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  LUXPOSE_RETURN_IF_ERROR(ValidateId("alias", name));
  std::lock_guard lock(aliases_mu_);
  auto move = store_->RollbackAlias(camera_id, name);
  if (!move.ok()) return move.status();
  auto model = LoadVersion(camera_id, move->version);
  if (!model.ok()) return model.status();
  LUXPOSE_RETURN_IF_ERROR(PublishAlias(*move));
  return move;
}

std::map<std::string, int64_t> Engine::Aliases(const std::string& camera_id) const {
  return models_.Aliases(camera_id);
}

std::string Engine::CellOf(const std::string& camera_id) {
  {
    std::lock_guard lock(cells_mu_);
    auto it = cells_.find(camera_id);
    if (it != cells_.end()) return it->second;
  }
  auto camera = store_->GetCamera(camera_id);
  if (!camera.ok()) return "";
  std::lock_guard lock(cells_mu_);
  return cells_.emplace(camera_id, camera->cell_id).first->second;
}

Result<std::vector<storage::AliasMove>> Engine::CurrentAliases(
    const std::string& camera_id, const std::string& cell_id) {
  if (!camera_id.empty()) LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  if (!cell_id.empty()) LUXPOSE_RETURN_IF_ERROR(ValidateId("cell id", cell_id));
  auto all = store_->ListAliases(camera_id);
  if (!all.ok() || cell_id.empty()) return all;
  std::vector<storage::AliasMove> out;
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
  if (choice.version > 0) {
    // An older version is loaded once, on first use, and stays loaded.
    return LoadVersion(camera_id, choice.version);
  }
  const std::string& alias =
      choice.alias.empty() ? storage::kProductionAlias : choice.alias;
  if (ModelHandle model = models_.Aliased(camera_id, alias)) return model;
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  auto camera = store_->GetCamera(camera_id);
  if (!camera.ok()) return camera.status();
  if (choice.alias.empty()) {
    return FailedPrecondition("camera '" + camera_id +
                              "' has no trained model; train it first");
  }
  return NotFound("camera '" + camera_id + "' has no alias '" + choice.alias + "'");
}

Result<PredictOutcome> Engine::CorrectWith(const ModelHandle& model, const Measurement& m,
                                           bool allow_extrapolation, double confidence) {
  auto c = Correct(*model, m, allow_extrapolation, confidence);
  if (!c.ok()) {
    observer_->OnRejection(RefusalReason(*model, m));
    return c.status();
  }
  observer_->OnPrediction(model->camera_id, c->range);
  return PredictOutcome{*c, model->version};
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
