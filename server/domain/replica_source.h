// ReplicaSource: follows the changes other servers make to a shared PostgreSQL database
// and brings this server's VersionManager to what the store holds.
//
// A thread LISTENs on the store's change channel: for every camera announced it syncs
// that camera, and after every (re)connection of its feed it syncs them all, since
// notifications sent while not listening are lost. SyncCamera and SyncAll may also be
// called from any thread. Destroying the source stops its thread.
#pragma once

#include <atomic>
#include <string>
#include <thread>

#include "common/status.h"
#include "server/domain/engine_observer.h"
#include "server/domain/extrinsics_manager.h"
#include "server/domain/version_manager.h"
#include "storage/store.h"

namespace luxpose::server {

class ReplicaSource {
 public:
  // Follows the database at `db_url`; `store`, `versions`, `extrinsics` and `observer`
  // (told whether the feed is connected) must outlive the source.
  ReplicaSource(std::string db_url, storage::Store& store, VersionManager& versions,
                ExtrinsicsManager& extrinsics, EngineObserver& observer);
  ~ReplicaSource();
  ReplicaSource(const ReplicaSource&) = delete;
  ReplicaSource& operator=(const ReplicaSource&) = delete;

  // Brings the camera's versions, aliases and extrinsics in memory to what the store
  // holds (made or moved by other servers), publishing each change as if made here; a
  // camera deleted elsewhere is forgotten.
  Status SyncCamera(const std::string& camera_id);
  // SyncCamera for every camera with an alias or extrinsics.
  Status SyncAll();

 private:
  void Follow();

  const std::string db_url_;
  storage::Store& store_;
  VersionManager& versions_;
  ExtrinsicsManager& extrinsics_;
  EngineObserver& observer_;
  std::atomic<bool> stopping_{false};
  std::thread follower_;
};

}  // namespace luxpose::server
