// SharedDatabase: the one connection the tables of a Store share, with the mutex that
// serializes every use of it, and the checks and notices more than one table needs.
// Internal to storage/: callers see Store and its tables.
#pragma once

#include <mutex>
#include <string>
#include <utility>

#include "common/status.h"
#include "storage/database.h"

namespace luxpose::storage {

struct SharedDatabase {
  explicit SharedDatabase(Database database) : db(std::move(database)) {}
  std::mutex mu;
  Database db;
};

// How RequireCamera reads the camera's row.
enum class CameraLock {
  // On PostgreSQL the row is locked for the rest of the transaction, so that writes to
  // one camera from several replicas (versions, alias moves, runs) take turns. SQLite's
  // BEGIN IMMEDIATE already lets one writer in at a time.
  kForUpdate,
  // A plain read: writers that need not take turns (verifications).
  kNone,
};

// NOT_FOUND (CAMERA_NOT_FOUND) unless the camera is registered. Called with mu held.
Status RequireCamera(Database& db, const std::string& camera_id,
                     CameraLock lock = CameraLock::kForUpdate);
// On PostgreSQL, tells the other servers sharing the database that the camera's
// versions, aliases or extrinsics changed (NOTIFY on kModelsChannel, sent at commit).
// Called with mu held, inside the transaction of the change.
Status NotifyModelsChanged(Database& db, const std::string& camera_id);

}  // namespace luxpose::storage
