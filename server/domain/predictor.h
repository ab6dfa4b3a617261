// Predictor: corrected positions, from measured poses or from frames (the marker found
// and its pose estimated here), and the stops of a frame upload measured. Reads only
// in-memory models and extrinsics; never waits on training. Thread-safe.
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
#include "server/domain/extrinsics_manager.h"
#include "server/domain/model_choice.h"
#include "server/domain/version_manager.h"
#include "storage/store.h"
#include "vision/detector.h"
#include "vision/frame.h"
#include "vision/tracker.h"

namespace luxpose::server {

class Predictor {
 public:
  // Every reference must outlive the Predictor.
  Predictor(storage::Store& store, VersionManager& versions,
            ExtrinsicsManager& extrinsics, EngineObserver& observer,
            vision::FrameLimits frame_limits);

  // The whole answer to one measurement, or its refusal (model/refusal.h), each counted
  // once by the observer. `confidence` is as the client asked: 0 for the default
  // (its interval left out when the version cannot give one); any other value must lie
  // in (0, 1), and an interval the version cannot give at it is refused (NO_INTERVAL).
  Result<PredictOutcome> Predict(const std::string& camera_id, const Measurement& m,
                                 const ModelChoice& choice, bool allow_extrapolation,
                                 double confidence = 0);
  // The model a Predict with `choice` would use, pinned for the caller.
  Result<ModelHandle> ModelFor(const std::string& camera_id, const ModelChoice& choice);
  // Correct() on a pinned model, reported to the observer, with the camera's extrinsics
  // in force now, or with `extrinsics` pinned by the caller (a batch's or a frame's one
  // snapshot, so that every answer of it names the same).
  Result<PredictOutcome> CorrectWith(const ModelHandle& model, const Measurement& m,
                                     bool allow_extrapolation, double confidence = 0);
  Result<PredictOutcome> CorrectWith(const ModelHandle& model,
                                     const ExtrinsicsHandle& extrinsics,
                                     const Measurement& m, bool allow_extrapolation,
                                     double confidence);
  // Every measurement of a batch or frame, in order, with one pinned model and
  // extrinsics. With `stop_at_failure` the call fails at its first refusal: then the
  // answers end there and only that refusal is counted (the caller answers nothing
  // else); without it each outcome is counted.
  std::vector<Result<PredictOutcome>> CorrectAll(
      const ModelHandle& model, const ExtrinsicsHandle& extrinsics,
      const std::vector<Measurement>& measurements, bool allow_extrapolation,
      double confidence, bool stop_at_failure);

  // Every marker of the camera's dictionary in the frame. FAILED_PRECONDITION for a
  // camera without intrinsics and marker.
  Result<vision::Detection> Detect(const std::string& camera_id,
                                   const vision::FrameView& frame,
                                   vision::MarkerTracker* tracker = nullptr);
  // Measures `sample` from the frames of its stop: dropping the first `drop_first` and
  // using the rest, or, without drop_first, from its settled frames without outliers
  // (vision::FindSettledFrames). The outer status stops the upload (unknown camera,
  // frame too large); a FieldError makes this stop an invalid sample (corrupt frame,
  // marker never found).
  Result<std::optional<FieldError>> MeasureStop(
      const std::string& camera_id, const std::vector<vision::FrameView>& frames,
      std::optional<int> drop_first, Sample& sample);
  // Detects the tracked marker(s) and corrects each; no markers is a valid answer. With
  // a `tracker` (a video stream's), the search starts around the markers it last saw.
  Result<FramePrediction> PredictFrame(const std::string& camera_id,
                                       const vision::FrameView& frame, double lux,
                                       const ModelChoice& choice,
                                       bool allow_extrapolation, double confidence = 0,
                                       vision::MarkerTracker* tracker = nullptr);

  // Drops the detector of a camera that was deleted, here or elsewhere.
  void Forget(const std::string& camera_id);

 private:
  // `s`, counted by its reason when it is a refusal.
  Result<PredictOutcome> Refused(const Status& s);
  // An outcome counted once: an answer, or a refusal by its reason.
  void Count(const ModelHandle& model, const Result<PredictOutcome>& out);
  using DetectorHandle = std::shared_ptr<const vision::MarkerDetector>;
  Result<DetectorHandle> DetectorFor(const std::string& camera_id);
  // `detector`, or, for a camera registered without an image size, the detector for
  // the size of `frame`, which is checked against the intrinsics and stored first.
  Result<DetectorHandle> SizedDetector(const std::string& camera_id,
                                       DetectorHandle detector, const cv::Mat& frame);

  storage::Store& store_;
  VersionManager& versions_;
  ExtrinsicsManager& extrinsics_;
  EngineObserver& observer_;
  const vision::FrameLimits frame_limits_;
  // The detectors of the cameras that sent frames; a camera's config never changes
  // while it is registered (but for the image size its first frame sets), so an entry
  // stays valid until the camera is deleted.
  std::mutex detectors_mu_;
  std::unordered_map<std::string, DetectorHandle> detectors_;
};

}  // namespace luxpose::server
