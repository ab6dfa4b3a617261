// ExtrinsicsTable: each camera's extrinsics (robot_T_camera) with their history. Every
// set or clear is a row; the camera's extrinsics in force are its latest row not
// rolled back (none when that row is a clear, or no row is left).
//
// Thread-safe: every call takes the store's one connection in turn (SharedDatabase);
// each write is one transaction, and tells the other servers (NotifyModelsChanged).
// Handed out by Store::extrinsics(). NOT_FOUND for an unknown camera.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "model/extrinsics.h"
#include "model/records.h"
#include "storage/shared_database.h"

namespace luxpose::storage {

class ExtrinsicsTable {
 public:
  explicit ExtrinsicsTable(SharedDatabase& shared) : mu_(shared.mu), db_(shared.db) {}
  ExtrinsicsTable(const ExtrinsicsTable&) = delete;
  ExtrinsicsTable& operator=(const ExtrinsicsTable&) = delete;

  // Stores `e` (none: a clear) as the camera's latest change, with set_by and now, and
  // returns what was stored (id and time set).
  Result<std::optional<Extrinsics>> Set(const std::string& camera_id,
                                        const std::optional<Extrinsics>& e,
                                        const std::string& set_by);
  // Undoes the latest change still in force: the camera's extrinsics are then what
  // they were before it (FAILED_PRECONDITION when nothing is left to undo).
  Result<std::optional<Extrinsics>> Rollback(const std::string& camera_id);
  Result<std::optional<Extrinsics>> Current(const std::string& camera_id);
  // Every camera's extrinsics in force (cameras without have no entry).
  Result<std::vector<std::pair<std::string, Extrinsics>>> AllCurrent();
  // Every change of the camera, oldest first.
  Result<std::vector<ExtrinsicsChange>> History(const std::string& camera_id);

 private:
  Result<std::optional<Extrinsics>> CurrentLocked(const std::string& camera_id);
  // The row of a set or clear; its id.
  Result<int64_t> InsertChange(const std::string& camera_id,
                               const std::optional<Extrinsics>& e,
                               const std::string& set_by, int64_t now);

  std::mutex& mu_;
  Database& db_;
};

}  // namespace luxpose::storage
