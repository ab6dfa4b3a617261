#include "server/domain/predictor.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>

#include "model/refusal.h"
#include "server/domain/operator_hints.h"
#include "vision/stop.h"

namespace luxpose::server {

Predictor::Predictor(storage::Store& store, VersionManager& versions,
                     ExtrinsicsManager& extrinsics, EngineObserver& observer,
                     vision::FrameLimits frame_limits)
    : store_(store),
      versions_(versions),
      extrinsics_(extrinsics),
      observer_(observer),
      frame_limits_(frame_limits) {}

Result<ModelHandle> Predictor::ModelFor(const std::string& camera_id,
                                        const ModelChoice& choice) {
  return ChooseModel(versions_, store_, camera_id, choice);
}

Result<PredictOutcome> Predictor::CorrectWith(const ModelHandle& model,
                                              const Measurement& m,
                                              bool allow_extrapolation,
                                              double confidence) {
  return CorrectWith(model, extrinsics_.Of(model->camera_id), m, allow_extrapolation,
                     confidence);
}

namespace {

// An interval asked for explicitly that the version cannot give is a refusal; the
// default one is simply left out.
std::optional<Refusal> MissingInterval(const Correction& c, int64_t version,
                                       double requested) {
  if (requested == 0 || c.has_interval) return std::nullopt;
  Refusal r;
  r.reason = Reason::kNoInterval;
  r.axis = "confidence";
  r.value = requested;
  r.version = version;
  r.range = c.range;
  r.detail = std::to_string(ResidualsNeeded(requested));
  return r;
}

}  // namespace

Result<PredictOutcome> Predictor::Refused(const Status& s) {
  if (IsRefusal(s)) observer_.OnRejection(ReasonLabel(s.reason()));
  return s;
}

namespace {

// The whole answer to `m`, not yet counted.
Result<PredictOutcome> Assemble(const ModelHandle& model,
                                const ExtrinsicsHandle& extrinsics, const Measurement& m,
                                bool allow_extrapolation, double requested_confidence) {
  LUXPOSE_ASSIGN_OR_RETURN(double confidence, ConfidenceOf(requested_confidence));
  auto corrected = Correct(*model, m, allow_extrapolation, confidence);
  if (!corrected.ok()) return WithOperatorHint(corrected.status());
  const Correction& c = *corrected;
  if (auto r = MissingInterval(c, model->version, requested_confidence))
    return ToStatus(*r);
  return PredictOutcome{c, model->version, extrinsics};
}

}  // namespace

void Predictor::Count(const ModelHandle& model, const Result<PredictOutcome>& out) {
  if (out.ok()) {
    observer_.OnPrediction(model->camera_id, out->correction.range);
  } else if (IsRefusal(out.status())) {
    observer_.OnRejection(ReasonLabel(out.status().reason()));
  }
}

Result<PredictOutcome> Predictor::CorrectWith(const ModelHandle& model,
                                              const ExtrinsicsHandle& extrinsics,
                                              const Measurement& m,
                                              bool allow_extrapolation,
                                              double requested_confidence) {
  auto out = Assemble(model, extrinsics, m, allow_extrapolation, requested_confidence);
  Count(model, out);
  return out;
}

std::vector<Result<PredictOutcome>> Predictor::CorrectAll(
    const ModelHandle& model, const ExtrinsicsHandle& extrinsics,
    const std::vector<Measurement>& measurements, bool allow_extrapolation,
    double requested_confidence, bool stop_at_failure) {
  std::vector<Result<PredictOutcome>> out;
  out.reserve(measurements.size());
  for (const Measurement& m : measurements) {
    out.push_back(
        Assemble(model, extrinsics, m, allow_extrapolation, requested_confidence));
    if (stop_at_failure && !out.back().ok()) {
      Count(model, out.back());  // the call fails: its one refusal is all it answered
      return out;
    }
  }
  for (const auto& one : out) Count(model, one);
  return out;
}

Result<PredictOutcome> Predictor::Predict(const std::string& camera_id,
                                          const Measurement& m, const ModelChoice& choice,
                                          bool allow_extrapolation,
                                          double requested_confidence) {
  LUXPOSE_RETURN_IF_ERROR(ConfidenceOf(requested_confidence).status());
  auto model = ModelFor(camera_id, choice);
  if (!model.ok()) return Refused(model.status());
  return CorrectWith(*model, m, allow_extrapolation, requested_confidence);
}

void Predictor::Forget(const std::string& camera_id) {
  std::lock_guard lock(detectors_mu_);
  detectors_.erase(camera_id);
}

Result<Predictor::DetectorHandle> Predictor::DetectorFor(const std::string& camera_id) {
  {
    std::lock_guard lock(detectors_mu_);
    auto it = detectors_.find(camera_id);
    if (it != detectors_.end()) return it->second;
  }
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(auto camera, store_.cameras().Get(camera_id));
  if (!camera.vision) {
    return FailedPrecondition("camera '" + camera_id +
                              "' has no intrinsics and marker, so it cannot take frames; "
                              "register it with them, or send measured poses");
  }
  LUXPOSE_ASSIGN_OR_RETURN(auto detector, vision::MarkerDetector::Make(*camera.vision));
  std::lock_guard lock(detectors_mu_);
  return detectors_.try_emplace(camera_id, detector).first->second;
}

Result<Predictor::DetectorHandle> Predictor::SizedDetector(const std::string& camera_id,
                                                           DetectorHandle detector,
                                                           const cv::Mat& frame) {
  if (detector->config().intrinsics.HasImageSize()) return detector;
  VisionConfig sized = detector->config();
  sized.intrinsics.width = frame.cols;
  sized.intrinsics.height = frame.rows;
  if (Status s = ValidateVisionConfig(sized); !s.ok()) {
    return InvalidArgument("the camera's first frame, " + std::to_string(frame.cols) +
                           "x" + std::to_string(frame.rows) +
                           " pixels, does not fit its intrinsics: " + s.message());
  }
  LUXPOSE_RETURN_IF_ERROR(
      store_.cameras().SetImageSizeIfUnset(camera_id, frame.cols, frame.rows).status());
  spdlog::info("camera {}: image size {}x{} set by its first frame", camera_id,
               frame.cols, frame.rows);
  {
    std::lock_guard lock(detectors_mu_);
    detectors_.erase(camera_id);
  }
  return DetectorFor(camera_id);
}

namespace {

// A pose with a number that is not finite is no answer: it counts as rejected.
vision::Detection FiniteOnly(vision::Detection d) {
  const size_t before = d.markers.size();
  std::erase_if(d.markers, [](const vision::MarkerPose& p) {
    for (double v : {p.x_mm, p.y_mm, p.z_mm, p.rvec[0], p.rvec[1], p.rvec[2],
                     p.reprojection_px, p.side_px})
      if (!std::isfinite(v)) return true;
    return false;
  });
  d.rejected_candidates += static_cast<int>(before - d.markers.size());
  return d;
}

}  // namespace

Result<vision::Detection> Predictor::Detect(const std::string& camera_id,
                                            const vision::FrameView& frame,
                                            vision::MarkerTracker* tracker) {
  LUXPOSE_ASSIGN_OR_RETURN(auto detector, DetectorFor(camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(auto image, vision::DecodeFrame(frame, frame_limits_));
  LUXPOSE_ASSIGN_OR_RETURN(detector, SizedDetector(camera_id, detector, image));
  LUXPOSE_ASSIGN_OR_RETURN(
      auto detection, tracker != nullptr ? tracker->Detect(camera_id, *detector, image)
                                         : detector->Detect(image));
  return FiniteOnly(std::move(detection));
}

Result<std::optional<FieldError>> Predictor::MeasureStop(
    const std::string& camera_id, const std::vector<vision::FrameView>& frames,
    std::optional<int> given_drop_first, Sample& sample) {
  LUXPOSE_ASSIGN_OR_RETURN(auto detector, DetectorFor(camera_id));
  int drop_first = given_drop_first.value_or(0);
  if (drop_first < 0) {
    return InvalidArgument("drop_first_frames " + std::to_string(drop_first) +
                           " is negative; accepted: 0 or more");
  }
  const Measurement& given = sample.measured;
  if (given.x_mm != 0 || given.y_mm != 0 || given.z_mm != 0) {
    return std::optional<FieldError>(
        FieldError{"measured_z_mm",
                   "a sample with frames is measured by the server; leave measured "
                   "x, y, z at 0"});
  }
  if (frames.size() <= static_cast<size_t>(drop_first)) {
    return std::optional<FieldError>(
        FieldError{"frames", std::to_string(frames.size()) + " frames, all dropped by " +
                                 "drop_first_frames " + std::to_string(drop_first)});
  }
  std::vector<vision::Detection> kept;
  for (size_t i = drop_first; i < frames.size(); ++i) {
    auto image = vision::DecodeFrame(frames[i], frame_limits_);
    if (!image.ok() && image.status().code() == Code::kResourceExhausted)
      return image.status();
    if (!image.ok()) {
      return std::optional<FieldError>(FieldError{
          "frames", "frame " + std::to_string(i) + ": " + image.status().message()});
    }
    auto sized = SizedDetector(camera_id, detector, *image);
    if (!sized.ok()) return sized.status();
    detector = *sized;
    auto detection = detector->Detect(*image);
    if (!detection.ok()) {
      return std::optional<FieldError>(FieldError{
          "frames", "frame " + std::to_string(i) + ": " + detection.status().message()});
    }
    kept.push_back(std::move(detection).value());
  }
  auto stop = vision::AggregateStop(
      kept, static_cast<int>(frames.size()),
      given_drop_first ? vision::Settling::kNone : vision::Settling::kFind);
  if (!stop.ok())
    return std::optional<FieldError>(FieldError{"frames", stop.status().message()});
  sample.measured.x_mm = stop->x_mm;
  sample.measured.y_mm = stop->y_mm;
  sample.measured.z_mm = stop->z_mm;
  sample.detection = stop->stats;
  return std::optional<FieldError>();
}

Result<FramePrediction> Predictor::PredictFrame(const std::string& camera_id,
                                                const vision::FrameView& frame,
                                                double lux, const ModelChoice& choice,
                                                bool allow_extrapolation,
                                                double confidence,
                                                vision::MarkerTracker* tracker) {
  // Check the light, the confidence and the model before spending time on the image.
  if (Status s = ValidateMeasurement({0, 0, 1, lux}); !s.ok()) return Refused(s).status();
  LUXPOSE_RETURN_IF_ERROR(ConfidenceOf(confidence).status());
  auto model = ModelFor(camera_id, choice);
  if (!model.ok()) return Refused(model.status()).status();
  auto start = std::chrono::steady_clock::now();
  LUXPOSE_ASSIGN_OR_RETURN(auto detection, Detect(camera_id, frame, tracker));
  bool found = detection.FirstTracked() != nullptr;
  observer_.OnFrame(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
      found);
  if (!found) observer_.OnRejection("no_marker");

  FramePrediction out;
  out.rejected_candidates = detection.rejected_candidates;
  out.extrinsics = extrinsics_.Of(camera_id);  // one snapshot for every marker
  std::vector<const vision::MarkerPose*> tracked;
  std::vector<Measurement> measured;
  for (const vision::MarkerPose& pose : detection.markers) {
    if (!pose.tracked) continue;
    tracked.push_back(&pose);
    measured.push_back({pose.x_mm, pose.y_mm, pose.z_mm, lux});
  }
  // The frame is answered whole or refused: one refused marker refuses it.
  auto answers =
      CorrectAll(*model, out.extrinsics, measured, allow_extrapolation, confidence, true);
  for (size_t i = 0; i < answers.size(); ++i) {
    const int id = tracked[i]->id;
    if (!answers[i].ok())
      return answers[i].status().Prefixed("marker " + std::to_string(id) + ": ", "marker",
                                          std::to_string(id));
    out.markers.push_back({*tracked[i], *answers[i]});
  }
  return out;
}

}  // namespace luxpose::server
