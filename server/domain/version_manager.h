// VersionManager: the lifecycle of a server's model versions. It stores new versions,
// loads them, moves their aliases (activate, rollback), deletes them, and publishes
// every change to the ModelEvents and the observer.
//
// In memory it keeps the ModelManager (what is loaded, where aliases point) in step with
// the store: alias moves are serialized, so memory and the store move in the same order,
// and a version is always loaded before an alias moves to it. Thread-safe.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "common/status.h"
#include "model/model_version.h"
#include "server/domain/engine_observer.h"
#include "server/domain/model_events.h"
#include "server/domain/model_manager.h"
#include "storage/store.h"

namespace luxpose::server {

class VersionManager {
 public:
  // `store` and `observer` must outlive the manager. `on_forget` is called whenever a
  // camera is forgotten (deleted here or elsewhere), so that caches of it can go too.
  VersionManager(storage::Store& store, EngineObserver& observer,
                 std::function<void(const std::string&)> on_forget)
      : store_(store), observer_(observer), on_forget_(std::move(on_forget)) {}

  // Loads every version an alias points at, and learns every stored version number. A
  // stored version that cannot be read or fails its checks loads quarantined (logged,
  // reported to the observer): it never stops the server from starting.
  Status LoadServing();

  // Stores a new version (its number is the camera's next), loads it, and publishes it;
  // it becomes production when `activate` or when it is the camera's first.
  Result<ModelHandle> Add(ModelVersion model, bool activate);
  // The version, from memory or else from the store (not loaded).
  Result<ModelHandle> Get(const std::string& camera_id, int64_t version);
  // The version, from memory or else from the store, then loaded.
  Result<ModelHandle> Load(const std::string& camera_id, int64_t version);
  Result<std::vector<ModelVersion>> List(const std::string& camera_id);
  // FAILED_PRECONDITION while an alias points at it.
  Status Delete(const std::string& camera_id, int64_t version);

  // Loads the version, then points the alias ("" : production) at it.
  // FAILED_PRECONDITION for a quarantined version.
  Result<AliasMove> Activate(const std::string& camera_id, int64_t version,
                             const std::string& alias);
  // Points the alias ("": production) back where it pointed before.
  Result<AliasMove> Rollback(const std::string& camera_id, const std::string& alias);
  std::map<std::string, int64_t> Aliases(const std::string& camera_id) const {
    return models_.Aliases(camera_id);
  }
  // The loaded version an alias points at, or null.
  ModelHandle Aliased(const std::string& camera_id, const std::string& alias) const {
    return models_.Aliased(camera_id, alias);
  }
  // Every alias of the camera and its loaded model, from one snapshot.
  std::map<std::string, ModelHandle> AliasedModels(const std::string& camera_id) const {
    return models_.AliasedModels(camera_id);
  }

  // Deletes the camera with its runs and versions from the store, then forgets it.
  Result<CameraDeletion> DeleteCamera(const std::string& camera_id);

  // Brings memory to what the store holds for the camera, as other servers left it:
  // versions made or deleted there, then the alias moves that may follow them, each
  // published as if made here. A camera deleted there is forgotten. Returns whether
  // the camera is still stored. Serialized with the alias moves made here.
  Result<bool> Sync(const std::string& camera_id);

  ModelEvents& events() { return events_; }

 private:
  // After an alias moved in the store: the same in memory, then events and metrics.
  // Called with mu_ held.
  Status PublishAlias(const AliasMove& move);
  // Drops the camera from memory and says so; called with mu_ held.
  void Forget(const std::string& camera_id);
  // Sync's stages, called with mu_ held.
  Status SyncVersions(const std::string& camera_id);
  Status SyncAliases(const std::string& camera_id);
  // Logs and reports a quarantined version the first time this server meets it.
  void NoteQuarantine(const ModelVersion& m);

  storage::Store& store_;
  EngineObserver& observer_;
  std::function<void(const std::string&)> on_forget_;
  ModelManager models_;
  ModelEvents events_;
  // Serializes alias moves, so that memory and the store move in the same order.
  std::mutex mu_;
  // The version numbers of every camera this server knows of (guarded by mu_), so that
  // a sync can tell versions made or deleted by other servers.
  std::map<std::string, std::set<int64_t>> versions_;
  std::mutex quarantine_mu_;
  std::set<std::pair<std::string, int64_t>> quarantined_;  // guarded by quarantine_mu_
};

}  // namespace luxpose::server
