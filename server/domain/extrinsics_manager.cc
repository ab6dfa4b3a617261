#include "server/domain/extrinsics_manager.h"

#include <spdlog/spdlog.h>

namespace luxpose::server {
namespace {

// Stored extrinsics that fail the checks a new transform passes (a hand-edited row, a
// build before them) are not put in force: answers then carry no robot frame rather
// than one made of non-finite numbers.
bool Sound(const std::string& camera_id, const Extrinsics& e) {
  Status s = ValidateTransform(e.transform);
  if (s.ok()) return true;
  spdlog::error("camera {}: stored extrinsics {} are not put in force: {}", camera_id,
                e.id, s.message());
  return false;
}

}  // namespace

ExtrinsicsManager::ExtrinsicsManager(storage::Store& store, ModelEvents& events)
    : store_(store), events_(events), snapshot_(std::make_shared<const Snapshot>()) {}

Status ExtrinsicsManager::LoadAll() {
  LUXPOSE_ASSIGN_OR_RETURN(auto all, store_.extrinsics().AllCurrent());
  auto next = std::make_shared<Snapshot>();
  for (auto& [camera_id, e] : all) {
    if (Sound(camera_id, e))
      (*next)[camera_id] = std::make_shared<const Extrinsics>(std::move(e));
  }
  std::lock_guard lock(write_mu_);
  snapshot_.store(std::move(next), std::memory_order_release);
  return Status::Ok();
}

ExtrinsicsHandle ExtrinsicsManager::Of(const std::string& camera_id) const {
  auto snap = snapshot_.load(std::memory_order_acquire);
  auto it = snap->find(camera_id);
  return it == snap->end() ? nullptr : it->second;
}

void ExtrinsicsManager::Install(const std::string& camera_id,
                                const std::optional<Extrinsics>& e) {
  auto next = std::make_shared<Snapshot>(*snapshot_.load());
  auto& slot = (*next)[camera_id];
  const int64_t before = slot ? slot->id : 0;
  const bool sound = e && Sound(camera_id, *e);
  const int64_t now = sound ? e->id : 0;
  if (sound) {
    slot = std::make_shared<const Extrinsics>(*e);
  } else {
    next->erase(camera_id);
  }
  snapshot_.store(std::move(next), std::memory_order_release);
  if (before != now)
    events_.Publish({ModelEvent::kExtrinsicsChanged, camera_id, "", now, before, 0});
}

Result<std::optional<Extrinsics>> ExtrinsicsManager::Set(
    const std::string& camera_id, const std::optional<Extrinsics>& e,
    const std::string& set_by) {
  std::lock_guard lock(write_mu_);
  LUXPOSE_ASSIGN_OR_RETURN(auto stored, store_.extrinsics().Set(camera_id, e, set_by));
  Install(camera_id, stored);
  return stored;
}

Result<std::optional<Extrinsics>> ExtrinsicsManager::Rollback(
    const std::string& camera_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  std::lock_guard lock(write_mu_);
  LUXPOSE_ASSIGN_OR_RETURN(auto now, store_.extrinsics().Rollback(camera_id));
  Install(camera_id, now);
  return now;
}

Status ExtrinsicsManager::Sync(const std::string& camera_id) {
  std::lock_guard lock(write_mu_);
  LUXPOSE_ASSIGN_OR_RETURN(auto now, store_.extrinsics().Current(camera_id));
  Install(camera_id, now);
  return Status::Ok();
}

std::vector<std::string> ExtrinsicsManager::Cameras() const {
  std::vector<std::string> out;
  for (const auto& [camera_id, e] : *snapshot_.load(std::memory_order_acquire))
    out.push_back(camera_id);
  return out;
}

void ExtrinsicsManager::Forget(const std::string& camera_id) {
  std::lock_guard lock(write_mu_);
  auto next = std::make_shared<Snapshot>(*snapshot_.load());
  next->erase(camera_id);
  snapshot_.store(std::move(next), std::memory_order_release);
}

Result<std::optional<Extrinsics>> ExtrinsicsManager::FitFromPairs(
    const std::string& camera_id, const std::vector<PointPair>& pairs, bool with_scale,
    const std::string& set_by) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(auto fit, luxpose::FitExtrinsics(pairs, with_scale));
  LUXPOSE_RETURN_IF_ERROR(ValidateTransform(fit.transform));
  Extrinsics e;
  e.transform = fit.transform;
  e.source = "pairs";
  e.pairs = static_cast<int64_t>(pairs.size());
  e.rms_mm = fit.rms_mm;
  e.max_residual_mm = fit.max_residual_mm;
  e.residuals_mm = std::move(fit.residuals_mm);
  LUXPOSE_ASSIGN_OR_RETURN(auto stored, Set(camera_id, e, set_by));
  spdlog::info("camera {}: extrinsics {} from {} pairs (RMS {:.3f} mm, max {:.3f} mm)",
               camera_id, stored->id, pairs.size(), fit.rms_mm, fit.max_residual_mm);
  return stored;
}

Result<std::optional<Extrinsics>> ExtrinsicsManager::SetTransform(
    const std::string& camera_id, const std::optional<RigidTransform>& t,
    const std::string& set_by) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  std::optional<Extrinsics> e;
  if (t) {
    LUXPOSE_RETURN_IF_ERROR(ValidateTransform(*t));
    e.emplace();
    e->transform = *t;
    e->source = "matrix";
  }
  LUXPOSE_ASSIGN_OR_RETURN(auto stored, Set(camera_id, e, set_by));
  spdlog::info("camera {}: extrinsics {}", camera_id,
               stored ? "set from a matrix (" + std::to_string(stored->id) + ")"
                      : std::string("cleared"));
  return stored;
}

Result<std::optional<Extrinsics>> ExtrinsicsManager::Current(
    const std::string& camera_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  return store_.extrinsics().Current(camera_id);
}

Result<std::vector<ExtrinsicsChange>> ExtrinsicsManager::History(
    const std::string& camera_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  return store_.extrinsics().History(camera_id);
}

}  // namespace luxpose::server
