// RunTable: the calibration runs of each camera with their samples, stored whole or as
// they stream in, and read back as a training set.
//
// Thread-safe: every call takes the store's one connection in turn (SharedDatabase);
// each write is one transaction. Handed out by Store::runs().
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "model/records.h"
#include "model/regression.h"
#include "model/sample.h"
#include "storage/shared_database.h"

namespace luxpose::storage {

class RunTable {
 public:
  explicit RunTable(SharedDatabase& shared) : mu_(shared.mu), db_(shared.db) {}
  RunTable(const RunTable&) = delete;
  RunTable& operator=(const RunTable&) = delete;

  // Stores the run and all its samples in one transaction (all or nothing).
  Result<Run> Insert(const std::string& camera_id, const RunMeta& meta,
                     const std::vector<Sample>& samples);
  // A run stored as it streams in, without holding the store between batches:
  // Begin makes an invisible run, AppendSamples adds a batch in a transaction of its
  // own, and Complete makes the run visible (durably, all at once) with its count and
  // span. Abandon deletes a run that will not complete. Runs never completed (the
  // server died mid-upload) are deleted when the store is next opened. ABORTED when the
  // run was deleted meanwhile (its camera was).
  Result<int64_t> Begin(const std::string& camera_id, const RunMeta& meta);
  Status AppendSamples(int64_t run_id, int64_t first_row,
                       const std::vector<Sample>& samples);
  // ALREADY_EXISTS, completing nothing, when a complete run of the camera already has
  // `idempotency_key` (non-empty).
  Result<Run> Complete(int64_t run_id, int64_t samples, const Span& span,
                       const std::string& idempotency_key = "");
  Status Abandon(int64_t run_id);
  // Deletes every run never completed; Store::Open calls it, before any upload.
  Status DeleteIncomplete();

  // The complete run of `camera_id` stored with `idempotency_key`, if any.
  Result<std::optional<Run>> FindByKey(const std::string& camera_id,
                                       const std::string& idempotency_key);
  Result<std::vector<Run>> List(const std::string& camera_id);
  // The number of samples deleted; NOT_FOUND unless the run belongs to the camera.
  Result<int64_t> Delete(const std::string& camera_id, int64_t run_id);
  // Samples of the given runs (all the camera's runs when empty), ordered by run and
  // row. NOT_FOUND names a run that is not the camera's.
  Result<TrainingSet> LoadTrainingSet(const std::string& camera_id,
                                      const std::vector<int64_t>& run_ids);
  // Runs and samples stored, over all cameras.
  Result<std::pair<int64_t, int64_t>> CountRunsAndSamples();

 private:
  // Pieces of run writes; called with mu_ held, inside a transaction.
  Result<int64_t> InsertRunRow(const std::string& camera_id, const RunMeta& meta,
                               bool complete);
  Status InsertSamples(int64_t run_id, int64_t first_row,
                       const std::vector<Sample>& samples);
  Result<Run> CompleteRunRow(int64_t run_id, int64_t samples, const Span& span,
                             const std::string& idempotency_key);
  // The ids to load for LoadTrainingSet; called with mu_ held.
  Result<std::vector<int64_t>> TrainingRunIds(const std::string& camera_id,
                                              const std::vector<int64_t>& run_ids);

  std::mutex& mu_;
  Database& db_;
};

}  // namespace luxpose::storage
