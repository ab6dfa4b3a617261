// Cameras: registering and deleting cameras, and their calibration runs (uploads,
// lists, deletions). Thread-safe.
#pragma once

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "answers/answers.h"
#include "common/status.h"
#include "server/domain/engine_observer.h"
#include "server/domain/run_upload.h"
#include "server/domain/version_manager.h"
#include "storage/store.h"

namespace luxpose::server {

// What a run upload may hold: the server's limits.
struct UploadLimits {
  // A run with more samples is refused with RESOURCE_EXHAUSTED.
  size_t max_samples_per_run = kDefaultMaxSamplesPerRun;
  // How many offending samples a rejected upload lists.
  size_t max_listed_errors = 20;
};

class Cameras {
 public:
  // Every reference must outlive the Cameras.
  Cameras(storage::Store& store, VersionManager& versions, EngineObserver& observer,
          UploadLimits limits);

  Result<CameraView> Register(Camera camera);
  Result<CameraView> Get(const std::string& camera_id);
  Result<std::vector<CameraView>> List(const std::string& cell_id);
  Result<CameraDeletion> Delete(const std::string& camera_id);

  // An upload of a run to the camera: add its samples, then Finish (see RunUpload).
  // Default policy: any invalid sample rejects the whole run (INVALID_ARGUMENT listing
  // the first offending rows). With `skip_invalid`, bad rows are dropped and counted.
  // NOT_FOUND for an unknown camera.
  Result<std::unique_ptr<RunUpload>> BeginUpload(const std::string& camera_id,
                                                 const RunMeta& meta, bool skip_invalid);
  // The answer to an upload with idempotency key `key` when a run of the camera was
  // already stored with it (replayed); none for an empty or unused key.
  Result<std::optional<UploadOutcome>> PriorUpload(const std::string& camera_id,
                                                   const std::string& key);
  Result<std::vector<Run>> ListRuns(const std::string& camera_id);
  Result<int64_t> DeleteRun(const std::string& camera_id, int64_t run_id);

  // The cell of a camera ("" for none), or nothing when the camera is not registered.
  // Cached: a camera's cell never changes.
  std::optional<std::string> CellOfKnown(const std::string& camera_id);
  // The cell of a camera, or "" when it has none or is unknown.
  std::string CellOf(const std::string& camera_id);

  // Tells the observer how many runs and samples are stored.
  void ReportStoredCounts();
  // Drops what is cached of a camera that was deleted, here or elsewhere.
  void Forget(const std::string& camera_id);

 private:
  CameraView View(Camera camera) const;

  storage::Store& store_;
  VersionManager& versions_;
  EngineObserver& observer_;
  const UploadLimits limits_;
  std::mutex cells_mu_;
  std::unordered_map<std::string, std::string> cells_;
};

}  // namespace luxpose::server
