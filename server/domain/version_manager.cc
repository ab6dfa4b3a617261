#include "server/domain/version_manager.h"

#include <spdlog/spdlog.h>

namespace luxpose::server {

Status VersionManager::LoadServing() {
  LUXPOSE_ASSIGN_OR_RETURN(auto aliases, store_.versions().ListAliases());
  for (const AliasMove& a : aliases) {
    // A version that cannot be read loads quarantined (see Get): the server starts, and
    // a request on its alias says why it is refused.
    auto model = Load(a.camera_id, a.version);
    if (!model.ok()) {
      spdlog::error("camera {}: {} -> version {} not loaded: {}", a.camera_id, a.alias,
                    a.version, model.status().message());
      continue;
    }
    LUXPOSE_RETURN_IF_ERROR(models_.SetAlias(a.camera_id, a.alias, a.version));
    observer_.OnVersion(**model);
    if (a.alias == kProductionAlias) observer_.OnProduction(**model);
  }
  LUXPOSE_ASSIGN_OR_RETURN(auto numbers, store_.versions().ListNumbers());
  {
    std::lock_guard lock(mu_);
    for (const auto& [camera_id, version] : numbers) versions_[camera_id].insert(version);
  }
  spdlog::info("loaded {} aliased model versions", aliases.size());
  return Status::Ok();
}

Result<ModelHandle> VersionManager::Add(ModelVersion model, bool activate) {
  std::lock_guard lock(mu_);
  std::optional<AliasMove> moved;
  LUXPOSE_ASSIGN_OR_RETURN(auto version,
                           store_.versions().Insert(model, activate, &moved));
  model.version = version;
  auto handle = std::make_shared<const ModelVersion>(std::move(model));
  models_.Load(handle);
  versions_[handle->camera_id].insert(handle->version);
  observer_.OnVersion(*handle);
  events_.Publish(
      {ModelEvent::kVersionCreated, handle->camera_id, "", handle->version, 0, 0});
  if (moved) LUXPOSE_RETURN_IF_ERROR(PublishAlias(*moved));
  return handle;
}

Status VersionManager::PublishAlias(const AliasMove& move) {
  LUXPOSE_RETURN_IF_ERROR(models_.SetAlias(move.camera_id, move.alias, move.version));
  events_.Publish({ModelEvent::kAliasMoved, move.camera_id, move.alias, move.version,
                   move.previous_version, 0});
  if (move.alias == kProductionAlias) {
    observer_.OnProduction(*models_.Loaded(move.camera_id, move.version));
  }
  spdlog::info("camera {}: {} -> version {} (was {})", move.camera_id, move.alias,
               move.version, move.previous_version);
  return Status::Ok();
}

Result<ModelHandle> VersionManager::Get(const std::string& camera_id, int64_t version) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  if (version <= 0) {
    return InvalidArgument("version " + std::to_string(version) +
                           " is not a version number; accepted: 1 or more");
  }
  if (ModelHandle loaded = models_.Loaded(camera_id, version)) return loaded;
  LUXPOSE_ASSIGN_OR_RETURN(auto stored, store_.versions().Get(camera_id, version));
  NoteQuarantine(stored);
  return ModelHandle(std::make_shared<const ModelVersion>(std::move(stored)));
}

void VersionManager::NoteQuarantine(const ModelVersion& m) {
  if (m.quarantined.empty()) return;
  {
    std::lock_guard lock(quarantine_mu_);
    if (!quarantined_.emplace(m.camera_id, m.version).second) return;
  }
  spdlog::error("camera {}: stored version {} is quarantined and serves nothing: {}",
                m.camera_id, m.version, m.quarantined);
  observer_.OnQuarantined(m);
}

Result<ModelHandle> VersionManager::Load(const std::string& camera_id, int64_t version) {
  if (ModelHandle loaded = models_.Loaded(camera_id, version)) return loaded;
  LUXPOSE_ASSIGN_OR_RETURN(auto model, Get(camera_id, version));
  models_.Load(model);
  return model;
}

Result<std::vector<ModelVersion>> VersionManager::List(const std::string& camera_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(auto all, store_.versions().List(camera_id));
  for (const ModelVersion& m : all) NoteQuarantine(m);
  return all;
}

Status VersionManager::Delete(const std::string& camera_id, int64_t version) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  std::lock_guard lock(mu_);
  LUXPOSE_RETURN_IF_ERROR(store_.versions().Delete(camera_id, version));
  models_.Unload(camera_id, version);
  versions_[camera_id].erase(version);
  events_.Publish({ModelEvent::kVersionDeleted, camera_id, "", version, 0, 0});
  observer_.OnVersionDeleted(camera_id, version);
  return Status::Ok();
}

Result<AliasMove> VersionManager::Activate(const std::string& camera_id, int64_t version,
                                           const std::string& alias) {
  std::string name = alias.empty() ? kProductionAlias : alias;
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  LUXPOSE_RETURN_IF_ERROR(ValidateId("alias", name));
  // Load before the alias moves: a label may only point at a loaded version.
  LUXPOSE_ASSIGN_OR_RETURN(auto model, Load(camera_id, version));
  if (!model->quarantined.empty()) {
    return FailedPrecondition(
        "version " + std::to_string(version) +
        " is quarantined and cannot serve: " + model->quarantined.substr(0, 160));
  }
  std::lock_guard lock(mu_);
  LUXPOSE_ASSIGN_OR_RETURN(auto move,
                           store_.versions().MoveAlias(camera_id, name, version));
  LUXPOSE_RETURN_IF_ERROR(PublishAlias(move));
  return move;
}

Result<AliasMove> VersionManager::Rollback(const std::string& camera_id,
                                           const std::string& alias) {
  std::string name = alias.empty() ? kProductionAlias : alias;
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  LUXPOSE_RETURN_IF_ERROR(ValidateId("alias", name));
  std::lock_guard lock(mu_);
  LUXPOSE_ASSIGN_OR_RETURN(auto move, store_.versions().RollbackAlias(camera_id, name));
  LUXPOSE_RETURN_IF_ERROR(Load(camera_id, move.version).status());
  LUXPOSE_RETURN_IF_ERROR(PublishAlias(move));
  return move;
}

Result<CameraDeletion> VersionManager::DeleteCamera(const std::string& camera_id) {
  std::lock_guard lock(mu_);
  LUXPOSE_ASSIGN_OR_RETURN(auto deleted, store_.cameras().Delete(camera_id));
  Forget(camera_id);
  return deleted;
}

Result<bool> VersionManager::Sync(const std::string& camera_id) {
  std::lock_guard lock(mu_);
  auto camera = store_.cameras().Get(camera_id);
  if (!camera.ok()) {
    if (camera.status().code() != Code::kNotFound) return camera.status();
    if (!models_.Aliases(camera_id).empty() || versions_.count(camera_id)) {
      Forget(camera_id);
    }
    return false;
  }
  LUXPOSE_RETURN_IF_ERROR(SyncVersions(camera_id));
  LUXPOSE_RETURN_IF_ERROR(SyncAliases(camera_id));
  return true;
}

Status VersionManager::SyncVersions(const std::string& camera_id) {
  LUXPOSE_ASSIGN_OR_RETURN(auto numbers, store_.versions().ListNumbers(camera_id));
  std::set<int64_t> now;
  for (const auto& n : numbers) now.insert(n.second);
  std::set<int64_t>& known = versions_[camera_id];
  for (int64_t v : now) {
    if (!known.count(v))
      events_.Publish({ModelEvent::kVersionCreated, camera_id, "", v, 0, 0});
  }
  for (int64_t v : known) {
    if (now.count(v)) continue;
    models_.Unload(camera_id, v);
    events_.Publish({ModelEvent::kVersionDeleted, camera_id, "", v, 0, 0});
    observer_.OnVersionDeleted(camera_id, v);
  }
  known = std::move(now);
  return Status::Ok();
}

Status VersionManager::SyncAliases(const std::string& camera_id) {
  LUXPOSE_ASSIGN_OR_RETURN(auto stored, store_.versions().ListAliases(camera_id));
  std::map<std::string, int64_t> memory = models_.Aliases(camera_id);
  for (const AliasMove& a : stored) {
    auto it = memory.find(a.alias);
    if (it != memory.end() && it->second == a.version) continue;
    LUXPOSE_ASSIGN_OR_RETURN(auto model, Load(camera_id, a.version));
    if (it == memory.end()) observer_.OnVersion(*model);
    LUXPOSE_RETURN_IF_ERROR(PublishAlias(
        {camera_id, a.alias, a.version, it == memory.end() ? 0 : it->second}));
  }
  return Status::Ok();
}

void VersionManager::Forget(const std::string& camera_id) {
  models_.Forget(camera_id);
  versions_.erase(camera_id);
  if (on_forget_) on_forget_(camera_id);
  events_.Publish({ModelEvent::kCameraDeleted, camera_id, "", 0, 0, 0});
  observer_.OnCameraDeleted(camera_id);
}

}  // namespace luxpose::server
