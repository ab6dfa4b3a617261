// Engine: the domain behind every RPC, in the method's own terms. It opens the store,
// loads what is served, and wires the parts a newcomer looks for by name:
//
//   cameras()     cameras and their calibration runs (uploads)
//   training()    training, import, the calibration report
//   predictor()   corrected positions from poses and frames, detection
//   monitor()     verifications, drift, comparisons, runs from verifications
//   versions()    the lifecycle of model versions and their aliases
//   extrinsics()  robot_T_camera per camera, with its history
//
// On PostgreSQL it also runs the ReplicaSource that follows other servers. Thread-safe:
// any number of RPC threads may use the parts at once.
#pragma once

#include <memory>
#include <string>

#include "common/status.h"
#include "server/domain/cameras.h"
#include "server/domain/engine_observer.h"
#include "server/domain/extrinsics_manager.h"
#include "server/domain/model_events.h"
#include "server/domain/monitor.h"
#include "server/domain/predictor.h"
#include "server/domain/replica_source.h"
#include "server/domain/training.h"
#include "server/domain/version_manager.h"
#include "storage/store.h"
#include "vision/frame.h"

namespace luxpose::server {

struct EngineOptions {
  std::string db_path = "luxpose.db";
  // A run with more samples is refused with RESOURCE_EXHAUSTED.
  size_t max_samples_per_run = kDefaultMaxSamplesPerRun;
  // How many offending samples a rejected upload lists.
  size_t max_listed_errors = 20;
  // Recorded in every model version trained here.
  std::string server_build = "luxpose";
  vision::FrameLimits frame_limits;
};

class Engine {
 public:
  // Opens the database and loads every version an alias points at. `observer` (may be
  // null) must outlive the Engine.
  static Result<std::unique_ptr<Engine>> Open(const EngineOptions& options,
                                              EngineObserver* observer = nullptr);

  Cameras& cameras() { return cameras_; }
  Training& training() { return training_; }
  Predictor& predictor() { return predictor_; }
  Monitor& monitor() { return monitor_; }
  VersionManager& versions() { return versions_; }
  ExtrinsicsManager& extrinsics() { return extrinsics_; }
  ModelEvents& events() { return versions_.events(); }
  const EngineOptions& options() const { return options_; }

  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

 private:
  Engine(EngineOptions options, std::unique_ptr<storage::Store> store,
         EngineObserver* observer);
  // Drops the caches of a camera that was deleted, here or elsewhere.
  void ForgetCaches(const std::string& camera_id);

  EngineOptions options_;
  std::unique_ptr<storage::Store> store_;
  EngineObserver no_observer_;
  EngineObserver& observer_;
  VersionManager versions_;
  ExtrinsicsManager extrinsics_;
  Cameras cameras_;
  Training training_;
  Predictor predictor_;
  Monitor monitor_;
  // Last, so that it stops before what it syncs goes (PostgreSQL only).
  std::unique_ptr<ReplicaSource> replicas_;
};

}  // namespace luxpose::server
