// The registry of luxpose: cameras, calibration runs with their samples, and model
// versions, in SQLite (a file, the default) or PostgreSQL (a postgresql:// URL). Knows
// SQL and nothing of gRPC.
//
// Every query is scoped by camera. Thread-safe: one connection, serialized by a mutex;
// each write is one transaction. A written model version is never updated.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "model/camera.h"
#include "model/extrinsics.h"
#include "model/model_version.h"
#include "model/records.h"
#include "model/sample.h"
#include "model/verification.h"
#include "storage/database.h"

namespace luxpose::storage {

// The PostgreSQL channel on which a store announces a camera whose versions or aliases
// changed; the payload is the camera id.
inline constexpr const char* kModelsChannel = "luxpose_models";

class Store {
 public:
  // Opens the database at `path` (an SQLite file, created when missing, or a
  // postgresql:// URL) and applies pending schema migrations.
  static Result<std::unique_ptr<Store>> Open(const std::string& path);

  // The schema version of this build for the store's SQL engine.
  int SchemaVersion() const;
  Result<int> AppliedSchemaVersion();

  // ALREADY_EXISTS if the id is taken. Sets created_at_unix.
  Result<Camera> CreateCamera(Camera camera);
  // NOT_FOUND if unknown.
  Result<Camera> GetCamera(const std::string& camera_id);
  // For a camera registered without an image size, stores width x height (its first
  // frame's); a size already set stays. Returns the camera as stored after.
  Result<Camera> SetImageSizeIfUnset(const std::string& camera_id, int width, int height);
  // All cameras, or those of one cell, ordered by id.
  Result<std::vector<Camera>> ListCameras(const std::string& cell_id = "");
  // Deletes the camera with its runs, samples and versions in one transaction.
  Result<CameraDeletion> DeleteCamera(const std::string& camera_id);

  // Stores the run and all its samples in one transaction (all or nothing).
  Result<Run> InsertRun(const std::string& camera_id, const RunMeta& meta,
                        const std::vector<Sample>& samples);
  // A run stored as it streams in, without holding the store between batches:
  // BeginRun makes an invisible run, AppendSamples adds a batch in a transaction of its
  // own, and CompleteRun makes the run visible (durably, all at once) with its count and
  // span. AbandonRun deletes a run that will not complete. Runs never completed (the
  // server died mid-upload) are deleted when the store is next opened. ABORTED when the
  // run was deleted meanwhile (its camera was).
  Result<int64_t> BeginRun(const std::string& camera_id, const RunMeta& meta);
  Status AppendSamples(int64_t run_id, int64_t first_row,
                       const std::vector<Sample>& samples);
  // ALREADY_EXISTS, completing nothing, when a complete run of the camera already has
  // `idempotency_key` (non-empty).
  Result<Run> CompleteRun(int64_t run_id, int64_t samples, const Span& span,
                          const std::string& idempotency_key = "");
  // The complete run of `camera_id` stored with `idempotency_key`, if any.
  Result<std::optional<Run>> FindRunByKey(const std::string& camera_id,
                                          const std::string& idempotency_key);
  Status AbandonRun(int64_t run_id);
  Result<std::vector<Run>> ListRuns(const std::string& camera_id);
  // The number of samples deleted; NOT_FOUND unless the run belongs to the camera.
  Result<int64_t> DeleteRun(const std::string& camera_id, int64_t run_id);
  // Samples of the given runs (all the camera's runs when empty), ordered by run and
  // row. NOT_FOUND names a run that is not the camera's.
  Result<TrainingSet> LoadTrainingSet(const std::string& camera_id,
                                      const std::vector<int64_t>& run_ids);

  // Writes `model` as the camera's next version number and returns that number. In the
  // same transaction the version becomes production when `activate`, or when the camera
  // has no production version yet (then `*production_moved` is set).
  Result<int64_t> InsertModelVersion(
      const ModelVersion& model, bool activate = false,
      std::optional<AliasMove>* production_moved = nullptr);
  // FAILED_PRECONDITION naming the aliases that point at it; NOT_FOUND if unknown.
  Status DeleteModelVersion(const std::string& camera_id, int64_t version);

  // Points the alias at an existing version (NOT_FOUND otherwise).
  Result<AliasMove> MoveAlias(const std::string& camera_id, const std::string& alias,
                              int64_t version);
  // Back to the version before the alias's last live move; FAILED_PRECONDITION when it
  // has none.
  Result<AliasMove> RollbackAlias(const std::string& camera_id, const std::string& alias);
  // Runs and samples stored, over all cameras.
  Result<std::pair<int64_t, int64_t>> CountRunsAndSamples();
  // Every alias of every camera (or one camera), ordered by camera and name.
  Result<std::vector<AliasMove>> ListAliases(const std::string& camera_id = "");
  Result<ModelVersion> GetModelVersion(const std::string& camera_id, int64_t version);
  // Ordered by version.
  Result<std::vector<ModelVersion>> ListModelVersions(const std::string& camera_id);
  // (camera, version) of every stored version (or one camera's), ordered.
  Result<std::vector<std::pair<std::string, int64_t>>> ListVersionNumbers(
      const std::string& camera_id = "");

  // Verifications (store_verifications.cc). Stores one with its answers, received now
  // (sets received_at_unix), and returns its id; NOT_FOUND for an unknown camera.
  Result<int64_t> InsertVerification(const Verification& v);
  // The camera's verifications measured at or after `since_us`, oldest first, with
  // their answers: at most `limit`, the oldest ones (the latest ones with `latest`).
  Result<std::vector<Verification>> ListVerifications(const std::string& camera_id,
                                                      int64_t since_us, size_t limit,
                                                      bool latest = false);

  // Extrinsics (store_extrinsics.cc): each camera's robot_T_camera with its history.
  // Set stores `e` (none: a clear) as the camera's latest change, with set_by and now,
  // and tells the other servers; it returns what was stored (id and time set).
  // Rollback undoes the latest change still in force: the camera's extrinsics are then
  // what they were before it (FAILED_PRECONDITION when nothing is left to undo).
  // NOT_FOUND for an unknown camera.
  Result<std::optional<Extrinsics>> SetExtrinsics(const std::string& camera_id,
                                                  const std::optional<Extrinsics>& e,
                                                  const std::string& set_by);
  Result<std::optional<Extrinsics>> RollbackExtrinsics(const std::string& camera_id);
  Result<std::optional<Extrinsics>> CurrentExtrinsics(const std::string& camera_id);
  // Every camera's extrinsics in force (cameras without have no entry).
  Result<std::vector<std::pair<std::string, Extrinsics>>> AllCurrentExtrinsics();
  // Every change of the camera, oldest first.
  Result<std::vector<ExtrinsicsChange>> ExtrinsicsHistory(const std::string& camera_id);

 private:
  explicit Store(Database db) : db_(std::move(db)) {}
  Result<std::optional<Extrinsics>> CurrentExtrinsicsLocked(const std::string& camera_id);
  Status Migrate();
  // On PostgreSQL, tells the other servers sharing the database that the camera's
  // versions or aliases changed (NOTIFY on kModelsChannel, sent at commit).
  Status NotifyModelsChanged(const std::string& camera_id);
  Status DeleteIncompleteRuns();
  // Pieces of run writes; called with mu_ held, inside a transaction.
  Result<int64_t> InsertRunRow(const std::string& camera_id, const RunMeta& meta,
                               bool complete);
  Status InsertSamples(int64_t run_id, int64_t first_row,
                       const std::vector<Sample>& samples);
  Result<Run> CompleteRunRow(int64_t run_id, int64_t samples, const Span& span,
                             const std::string& idempotency_key);
  Status RequireCamera(const std::string& camera_id);
  Status RequireVersion(const std::string& camera_id, int64_t version);
  // Inside a transaction: sets the alias and records the move.
  Result<AliasMove> SetAliasLocked(const std::string& camera_id, const std::string& alias,
                                   int64_t version);
  Result<std::vector<ModelVersion>> SelectVersions(const std::string& camera_id,
                                                   const std::string& where, int64_t arg);
  // Pieces of InsertModelVersion; called with mu_ held, inside its transaction.
  Result<int64_t> NextVersionNumber(const std::string& camera_id);
  Status InsertVersionRow(const ModelVersion& model, int64_t version);
  Status InsertRangeModels(const ModelVersion& model, int64_t version);
  Status InsertFigures(const ModelVersion& model, int64_t version);
  Result<bool> HasProduction(const std::string& camera_id);

  std::mutex mu_;
  Database db_;
};

}  // namespace luxpose::storage
