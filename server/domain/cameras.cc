#include "server/domain/cameras.h"

#include <spdlog/spdlog.h>

#include "server/domain/operator_hints.h"
#include "vision/dictionary.h"

namespace luxpose::server {

Cameras::Cameras(storage::Store& store, VersionManager& versions,
                 EngineObserver& observer, UploadLimits limits)
    : store_(store), versions_(versions), observer_(observer), limits_(limits) {}

void Cameras::ReportStoredCounts() {
  auto counts = store_.runs().CountRunsAndSamples();
  if (counts.ok()) observer_.OnStoredCounts(counts->first, counts->second);
}

CameraView Cameras::View(Camera camera) const {
  CameraView view;
  view.aliases = versions_.Aliases(camera.id);
  auto production = view.aliases.find(kProductionAlias);
  view.serving_version = production == view.aliases.end() ? 0 : production->second;
  view.camera = std::move(camera);
  return view;
}

Result<CameraView> Cameras::Register(Camera camera) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCamera(camera));
  if (camera.vision)
    LUXPOSE_RETURN_IF_ERROR(vision::CheckMarkerSpec(camera.vision->marker));
  LUXPOSE_ASSIGN_OR_RETURN(auto created, store_.cameras().Create(std::move(camera)));
  spdlog::info("registered camera {} (cell '{}', boundaries {})", created.id,
               created.cell_id, FormatBoundaries(created.boundaries_lux));
  return View(std::move(created));
}

Result<CameraView> Cameras::Get(const std::string& camera_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(auto camera, store_.cameras().Get(camera_id));
  return View(std::move(camera));
}

Result<std::vector<CameraView>> Cameras::List(const std::string& cell_id) {
  if (!cell_id.empty()) LUXPOSE_RETURN_IF_ERROR(ValidateId("cell id", cell_id));
  LUXPOSE_ASSIGN_OR_RETURN(auto cameras, store_.cameras().List(cell_id));
  std::vector<CameraView> out;
  for (Camera& c : cameras) out.push_back(View(std::move(c)));
  return out;
}

Result<CameraDeletion> Cameras::Delete(const std::string& camera_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(auto deleted, versions_.DeleteCamera(camera_id));
  ReportStoredCounts();
  spdlog::info("deleted camera {}: {} runs, {} samples, {} versions", camera_id,
               deleted.runs, deleted.samples, deleted.versions);
  return deleted;
}

void Cameras::Forget(const std::string& camera_id) {
  std::lock_guard lock(cells_mu_);
  cells_.erase(camera_id);
}

Result<std::unique_ptr<RunUpload>> Cameras::BeginUpload(const std::string& camera_id,
                                                        const RunMeta& meta,
                                                        bool skip_invalid) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  LUXPOSE_RETURN_IF_ERROR(CheckTextLength("note", meta.note));
  LUXPOSE_RETURN_IF_ERROR(CheckTextLength("source_file", meta.source_file));
  if (!meta.idempotency_key.empty())
    LUXPOSE_RETURN_IF_ERROR(ValidateId("idempotency_key", meta.idempotency_key));
  LUXPOSE_ASSIGN_OR_RETURN(auto camera, store_.cameras().Get(camera_id));
  UploadPolicy policy{limits_.max_samples_per_run, limits_.max_listed_errors,
                      skip_invalid, RegisteredScaleWithHints(camera),
                      [this, camera_id](const UploadOutcome& out) {
                        ReportStoredCounts();
                        spdlog::info("camera {}: stored run {} ({} samples, {} rejected)",
                                     camera_id, out.run.id, out.accepted, out.rejected);
                        for (const std::string& w : out.warnings)
                          spdlog::warn("camera {}: run {}: {}", camera_id, out.run.id, w);
                      }};
  return std::make_unique<RunUpload>(store_, camera_id, meta, std::move(policy));
}

Result<std::optional<UploadOutcome>> Cameras::PriorUpload(const std::string& camera_id,
                                                          const std::string& key) {
  if (key.empty()) return std::optional<UploadOutcome>();
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  LUXPOSE_RETURN_IF_ERROR(ValidateId("idempotency_key", key));
  LUXPOSE_ASSIGN_OR_RETURN(auto prior, store_.runs().FindByKey(camera_id, key));
  if (!prior) return std::optional<UploadOutcome>();
  return std::optional<UploadOutcome>(ReplayOf(*prior));
}

Result<std::vector<Run>> Cameras::ListRuns(const std::string& camera_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  return store_.runs().List(camera_id);
}

Result<int64_t> Cameras::DeleteRun(const std::string& camera_id, int64_t run_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  auto deleted = store_.runs().Delete(camera_id, run_id);
  if (deleted.ok()) ReportStoredCounts();
  return deleted;
}

std::optional<std::string> Cameras::CellOfKnown(const std::string& camera_id) {
  {
    std::lock_guard lock(cells_mu_);
    auto it = cells_.find(camera_id);
    if (it != cells_.end()) return it->second;
  }
  auto camera = store_.cameras().Get(camera_id);
  if (!camera.ok()) return std::nullopt;
  std::lock_guard lock(cells_mu_);
  return cells_.emplace(camera_id, camera->cell_id).first->second;
}

std::string Cameras::CellOf(const std::string& camera_id) {
  return CellOfKnown(camera_id).value_or("");
}

}  // namespace luxpose::server
