// Monitor: calibrations kept honest after calibration day. Live verifications answered
// by every aliased version and stored, the drift they reveal, two aliases compared on
// the same verifications, and verifications turned into a calibration run.
// Thread-safe.
#pragma once

#include <string>

#include "answers/answers.h"
#include "common/status.h"
#include "server/domain/cameras.h"
#include "server/domain/engine_observer.h"
#include "server/domain/extrinsics_manager.h"
#include "server/domain/version_manager.h"
#include "storage/store.h"

namespace luxpose::server {

// At most this many verifications, the oldest of those asked for, make a drift report
// or a comparison.
inline constexpr size_t kMaxDriftVerifications = 100'000;

class Monitor {
 public:
  // Every reference must outlive the Monitor.
  Monitor(storage::Store& store, VersionManager& versions, ExtrinsicsManager& extrinsics,
          Cameras& cameras, EngineObserver& observer);

  // Answers `v` (its measurement and truth) with every live version of its camera, and
  // stores it with those answers; a version that refuses is recorded with why. Its
  // measured_at_us 0 means now. NOT_FOUND for an unknown camera, FAILED_PRECONDITION
  // when no alias points at a version, INVALID_ARGUMENT for a bad measurement or truth.
  Result<VerifyOutcome> Verify(Verification v, bool allow_extrapolation,
                               double confidence = kDefaultConfidence);
  // Per version, the camera's verifications measured since `since_unix` (0: all) against
  // what its training promised. NOT_FOUND for an unknown camera.
  Result<DriftReport> Drift(const std::string& camera_id, int64_t since_unix);
  // The version behind `candidate_alias` against the one behind `baseline_alias`, on
  // the verifications since `since_unix` that asked both. FAILED_PRECONDITION when an
  // alias points nowhere.
  Result<CompareReport> Compare(const std::string& camera_id,
                                const std::string& baseline_alias,
                                const std::string& candidate_alias, int64_t since_unix);
  // Stores the camera's verifications since `since_unix` as a new run (each a sample of
  // its own stop), as an upload with `meta` would. FAILED_PRECONDITION when there are
  // none.
  Result<UploadOutcome> RunFromVerifications(const std::string& camera_id,
                                             int64_t since_unix, RunMeta meta);

 private:
  storage::Store& store_;
  VersionManager& versions_;
  ExtrinsicsManager& extrinsics_;
  Cameras& cameras_;
  EngineObserver& observer_;
};

}  // namespace luxpose::server
