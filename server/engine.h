// Engine: what luxpose does, in the method's own terms, behind every RPC: cameras,
// calibration runs, training, prediction and frames.
//
// Owns the Store, the VersionManager (the lifecycle of model versions and their aliases)
// and, on PostgreSQL, the ReplicaSource that follows other servers. Thread-safe: any
// number of RPC threads may call it at once. Predict reads only in-memory models; it
// never waits on training.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/status.h"
#include "model/camera.h"
#include "model/correction.h"
#include "model/paired_comparison.h"
#include "model/trainer.h"
#include "model/verification.h"
#include "server/engine_observer.h"
#include "server/extrinsics_manager.h"
#include "server/model_manager.h"
#include "server/replica_source.h"
#include "server/run_upload.h"
#include "server/version_manager.h"
#include "storage/store.h"
#include "vision/detector.h"
#include "vision/frame.h"
#include "vision/tracker.h"

namespace luxpose::server {

struct EngineOptions {
  std::string db_path = "luxpose.db";
  // A run with more samples is refused with RESOURCE_EXHAUSTED.
  size_t max_samples_per_run = 10'000'000;
  // How many offending samples a rejected upload lists.
  size_t max_listed_errors = 20;
  // Recorded in every model version trained here.
  std::string server_build = "luxpose";
  vision::FrameLimits frame_limits;
};

// A version with its training samples and what the training predicted for each.
struct CalibrationReport {
  ModelHandle model;
  std::vector<Sample> samples;
  TrainingTrace trace;
  std::vector<double> fixed_boundaries;
  // The camera's latest verifications, oldest first (at most kMaxReportVerifications).
  std::vector<Verification> verifications;
  std::optional<Extrinsics> extrinsics;
};

inline constexpr size_t kMaxReportVerifications = 10'000;

// What a training may force: the method, the features, the reported confidence.
struct TrainChoice {
  std::optional<Method> method;
  std::optional<FeatureSet> features;
  double confidence = kDefaultConfidence;
  std::optional<ScaleKind> interval_scale;
};

struct PredictOutcome {
  Correction correction;
  int64_t version = 0;
  // The camera's extrinsics when the answer was made (null: none), for its robot frame.
  ExtrinsicsHandle extrinsics;
};

// One tracked marker found in a frame, and its correction.
struct MarkerCorrection {
  vision::MarkerPose pose;
  PredictOutcome outcome;
};

struct FramePrediction {
  std::vector<MarkerCorrection> markers;
  int rejected_candidates = 0;
  // The extrinsics every marker's answer was made with (null: none).
  ExtrinsicsHandle extrinsics;
};

struct CameraView {
  Camera camera;
  int64_t serving_version = 0;  // production, 0 when none
  std::map<std::string, int64_t> aliases;
};

// A stored verification, and the full correction of every answer that was not refused
// (in the order of its answers).
struct VerifyOutcome {
  Verification stored;
  std::vector<std::optional<Correction>> corrections;
  // The camera's extrinsics when it was answered (null: none), for the robot frame.
  ExtrinsicsHandle extrinsics;
};

// A camera's drift: per version, over the verifications judged.
struct DriftReport {
  std::vector<VersionDrift> versions;
  size_t verifications = 0;
};

// At most this many verifications, the oldest of those asked for, make a drift report
// or a comparison.
inline constexpr size_t kMaxDriftVerifications = 100'000;

// Two aliased versions of a camera judged on the same verifications.
struct CompareReport {
  PairedComparison paired;
  std::string baseline_alias, candidate_alias;
  // What each one's training promised (nested held-out MAE).
  double baseline_nested_mae_mm = 0, candidate_nested_mae_mm = 0;
};

// Which model a request wants: a version number, an alias, or (neither) production.
struct ModelChoice {
  int64_t version = 0;
  std::string alias;
};

class Engine {
 public:
  // Opens the database and loads every version an alias points at. `observer` (may be
  // null) must outlive the Engine.
  static Result<std::unique_ptr<Engine>> Open(const EngineOptions& options,
                                              EngineObserver* observer = nullptr);

  Result<CameraView> RegisterCamera(Camera camera);
  Result<CameraView> GetCamera(const std::string& camera_id);
  Result<std::vector<CameraView>> ListCameras(const std::string& cell_id);
  Result<CameraDeletion> DeleteCamera(const std::string& camera_id);

  // An upload of a run to the camera: add its samples, then Finish (see RunUpload).
  // Default policy: any invalid sample rejects the whole run (INVALID_ARGUMENT listing
  // the first offending rows). With `skip_invalid`, bad rows are dropped and counted.
  // NOT_FOUND for an unknown camera.
  Result<std::unique_ptr<RunUpload>> BeginUpload(const std::string& camera_id,
                                                 const RunMeta& meta,
                                                 bool skip_invalid);
  // The answer to an upload with idempotency key `key` when a run of the camera was
  // already stored with it (replayed); none for an empty or unused key.
  Result<std::optional<UploadOutcome>> PriorUpload(const std::string& camera_id,
                                                   const std::string& key);
  Result<std::vector<Run>> ListRuns(const std::string& camera_id);
  Result<int64_t> DeleteRun(const std::string& camera_id, int64_t run_id);

  // Trains and stores a new version, and loads it. It becomes production when
  // `activate`, or when it is the camera's first. `boundaries` overrides the camera's.
  Result<ModelHandle> Train(const std::string& camera_id,
                            const std::vector<int64_t>& run_ids,
                            const std::optional<std::vector<double>>& boundaries,
                            bool activate = false,
                            const std::function<bool()>& abandoned = nullptr,
                            const TrainChoice& choice = TrainChoice());
  // The version (0: production) with its training samples, retrained the same way to
  // recover every sample's predictions. FAILED_PRECONDITION for an imported version
  // (its samples are elsewhere) or when its runs are gone.
  Result<CalibrationReport> Report(const std::string& camera_id, int64_t version);
  // Stores a version trained elsewhere under the camera's next number, keeping where it
  // came from. INVALID_ARGUMENT when its ranges, coefficients or spans do not hold up.
  Result<ModelHandle> Import(const std::string& camera_id, ModelVersion model,
                             bool activate);
  // The lifecycle of the versions: list, get, delete, activate, roll back, aliases.
  VersionManager& versions() { return versions_; }
  // Where every alias of the matching cameras points now (for WatchModels).
  Result<std::vector<AliasMove>> CurrentAliases(const std::string& camera_id,
                                                         const std::string& cell_id);
  // The cell of a camera ("" for none), or nothing when the camera is not registered.
  // Cached: a camera's cell never changes.
  std::optional<std::string> CellOfKnown(const std::string& camera_id);
  // The cell of a camera, or "" when it has none or is unknown.
  std::string CellOf(const std::string& camera_id);
  ModelEvents& events() { return versions_.events(); }

  Result<PredictOutcome> Predict(const std::string& camera_id, const Measurement& m,
                                 const ModelChoice& choice, bool allow_extrapolation,
                                 double confidence = kDefaultConfidence);
  // The model a Predict with `choice` would use, pinned for the caller.
  Result<ModelHandle> ModelFor(const std::string& camera_id, const ModelChoice& choice);
  // Correct() on a pinned model, reported to the observer, with the camera's extrinsics
  // in force now, or with `extrinsics` pinned by the caller (a batch's or a frame's one
  // snapshot, so that every answer of it names the same).
  Result<PredictOutcome> CorrectWith(const ModelHandle& model, const Measurement& m,
                                     bool allow_extrapolation,
                                     double confidence = kDefaultConfidence);
  Result<PredictOutcome> CorrectWith(const ModelHandle& model,
                                     const ExtrinsicsHandle& extrinsics,
                                     const Measurement& m, bool allow_extrapolation,
                                     double confidence);

  // Frames (engine_frames.cc).
  // Every marker of the camera's dictionary in the frame. FAILED_PRECONDITION for a
  // camera without intrinsics and marker.
  Result<vision::Detection> Detect(const std::string& camera_id,
                                   const vision::FrameView& frame,
                                   vision::MarkerTracker* tracker = nullptr);
  // Measures `sample` from the frames of its stop: dropping the first `drop_first` and
  // using the rest, or, without drop_first, from its settled frames without outliers
  // (vision::FindSettledFrames). The
  // outer status stops the upload (unknown camera, frame too large); a FieldError
  // makes this stop an invalid sample (corrupt frame, marker never found).
  Result<std::optional<FieldError>> MeasureStop(
      const std::string& camera_id, const std::vector<vision::FrameView>& frames,
      std::optional<int> drop_first, Sample& sample);
  // Detects the tracked marker(s) and corrects each; no markers is a valid answer. With
  // a `tracker` (a video stream's), the search starts around the markers it last saw.
  Result<FramePrediction> PredictFrame(const std::string& camera_id,
                                       const vision::FrameView& frame, double lux,
                                       const ModelChoice& choice,
                                       bool allow_extrapolation,
                                       double confidence = kDefaultConfidence,
                                       vision::MarkerTracker* tracker = nullptr);

  // Verification (engine_verify.cc).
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

  // Extrinsics (engine_extrinsics.cc): robot_T_camera per camera, with its history.
  // From point pairs (least squares; INVALID_ARGUMENT for too few, degenerate or
  // non-finite pairs), from a transform (INVALID_ARGUMENT unless a proper rotation), or
  // cleared (both none). NOT_FOUND for an unknown camera.
  // Each answers what was stored (none: cleared).
  Result<std::optional<Extrinsics>> FitExtrinsics(const std::string& camera_id,
                                                  const std::vector<PointPair>& pairs,
                                                  bool with_scale,
                                                  const std::string& set_by);
  Result<std::optional<Extrinsics>> SetExtrinsics(const std::string& camera_id,
                                                  const std::optional<RigidTransform>& t,
                                                  const std::string& set_by);
  Result<std::optional<Extrinsics>> GetExtrinsics(const std::string& camera_id);
  Result<std::vector<ExtrinsicsChange>> ExtrinsicsHistory(
      const std::string& camera_id);
  Result<std::optional<Extrinsics>> RollbackExtrinsics(const std::string& camera_id);
  // The camera's extrinsics in force, from memory (null: none).
  ExtrinsicsHandle ExtrinsicsOf(const std::string& camera_id) const {
    return extrinsics_.Of(camera_id);
  }

  const EngineOptions& options() const { return options_; }

  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

 private:
  Engine(EngineOptions options, std::unique_ptr<storage::Store> store,
         EngineObserver* observer);
  CameraView View(Camera camera) const;
  Result<std::shared_ptr<const vision::MarkerDetector>> DetectorFor(
      const std::string& camera_id);
  // `detector`, or, for a camera registered without an image size, the detector for
  // the size of `frame`, which is checked against the intrinsics and stored first.
  Result<std::shared_ptr<const vision::MarkerDetector>> SizedDetector(
      const std::string& camera_id,
      std::shared_ptr<const vision::MarkerDetector> detector, const cv::Mat& frame);
  void ReportStoredCounts();
  // Drops the caches of a camera that was deleted, here or elsewhere.
  void ForgetCaches(const std::string& camera_id);
  friend class RunUpload;
  // Called by RunUpload once its run is stored.
  void RunStored(const std::string& camera_id, const UploadOutcome& out);

  EngineOptions options_;
  std::unique_ptr<storage::Store> store_;
  EngineObserver no_observer_;
  EngineObserver* observer_;
  VersionManager versions_;
  ExtrinsicsManager extrinsics_;
  // The camera cells asked for, and the detectors of the cameras that sent frames; a
  // camera's config never changes while it is registered (but for the image size its
  // first frame sets), so an entry stays valid until the camera is deleted.
  std::mutex cells_mu_;
  std::unordered_map<std::string, std::string> cells_;
  std::mutex detectors_mu_;
  std::unordered_map<std::string, std::shared_ptr<const vision::MarkerDetector>>
      detectors_;
  // Last, so that it stops before what it syncs goes (PostgreSQL only).
  std::unique_ptr<ReplicaSource> replicas_;
};

}  // namespace luxpose::server
