// VersionTable: the model versions of each camera, written once and never updated,
// and the aliases (production, staging, ...) that point at them with the history that
// rollback walks. A version is stored as its row, its range models, its figures and
// its details document; this table (version_table.cc, with version_details.cc for the
// document) is the one place that writes and reads that form.
//
// Thread-safe: every call takes the store's one connection in turn (SharedDatabase);
// each write is one transaction, and tells the other servers (NotifyModelsChanged).
// Handed out by Store::versions().
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "model/model_version.h"
#include "model/records.h"
#include "storage/shared_database.h"

namespace luxpose::storage {

class VersionTable {
 public:
  explicit VersionTable(SharedDatabase& shared) : mu_(shared.mu), db_(shared.db) {}
  VersionTable(const VersionTable&) = delete;
  VersionTable& operator=(const VersionTable&) = delete;

  // Writes `model` as the camera's next version number and returns that number. In the
  // same transaction the version becomes production when `activate`, or when the camera
  // has no production version yet (then `*production_moved` is set).
  Result<int64_t> Insert(const ModelVersion& model, bool activate = false,
                         std::optional<AliasMove>* production_moved = nullptr);
  // FAILED_PRECONDITION naming the aliases that point at it; NOT_FOUND if unknown.
  Status Delete(const std::string& camera_id, int64_t version);
  // A version that cannot be read whole, or fails its checks, comes back quarantined
  // (with why) rather than hiding the others.
  Result<ModelVersion> Get(const std::string& camera_id, int64_t version);
  // Ordered by version.
  Result<std::vector<ModelVersion>> List(const std::string& camera_id);
  // (camera, version) of every stored version (or one camera's), ordered.
  Result<std::vector<std::pair<std::string, int64_t>>> ListNumbers(
      const std::string& camera_id = "");

  // Points the alias at an existing version (NOT_FOUND otherwise).
  Result<AliasMove> MoveAlias(const std::string& camera_id, const std::string& alias,
                              int64_t version);
  // Back to the version before the alias's last live move; FAILED_PRECONDITION when it
  // has none.
  Result<AliasMove> RollbackAlias(const std::string& camera_id, const std::string& alias);
  // Every alias of every camera (or one camera), ordered by camera and name.
  Result<std::vector<AliasMove>> ListAliases(const std::string& camera_id = "");

 private:
  Status RequireVersion(const std::string& camera_id, int64_t version);
  // Inside a transaction: sets the alias and records the move.
  Result<AliasMove> SetAliasLocked(const std::string& camera_id, const std::string& alias,
                                   int64_t version);
  Result<std::vector<ModelVersion>> SelectVersions(const std::string& camera_id,
                                                   const std::string& where, int64_t arg);
  // Pieces of Insert; called with mu_ held, inside its transaction.
  Result<int64_t> NextVersionNumber(const std::string& camera_id);
  Status InsertVersionRow(const ModelVersion& model, int64_t version);
  Status InsertRangeModels(const ModelVersion& model, int64_t version);
  Status InsertFigures(const ModelVersion& model, int64_t version);
  Result<bool> HasProduction(const std::string& camera_id);
  // The names of the aliases pointing at the version, comma-separated.
  Result<std::string> AliasesAt(const std::string& camera_id, int64_t version);

  std::mutex& mu_;
  Database& db_;
};

}  // namespace luxpose::storage
