// What the domain answers: plain values made of the types of model/ and vision/, which
// the server's domain returns and wire/ converts to the contract. No logic, no I/O.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "model/camera.h"
#include "model/correction.h"
#include "model/extrinsics.h"
#include "model/model_version.h"
#include "model/paired_comparison.h"
#include "model/records.h"
#include "model/sample.h"
#include "model/trainer.h"
#include "model/verification.h"
#include "vision/detector.h"

namespace luxpose {

// A camera with where its aliases point.
struct CameraView {
  Camera camera;
  int64_t serving_version = 0;  // production, 0 when none
  std::map<std::string, int64_t> aliases;
};

// What an upload stored (or, replayed, what an earlier one with its key stored).
struct UploadOutcome {
  Run run;
  size_t accepted = 0;
  size_t rejected = 0;
  std::vector<SampleProblem> problems;
  std::vector<DetectedStop> detected;
  // The run was stored by an earlier upload with the same idempotency key; this one
  // stored nothing.
  bool replayed = false;
  // What looks wrong with the stored run (see model/scale_check.h).
  std::vector<std::string> warnings;
};

// A version with its training samples and what the training predicted for each.
struct CalibrationReport {
  ModelHandle model;
  std::vector<Sample> samples;
  TrainingTrace trace;
  std::vector<double> fixed_boundaries;
  // The camera's latest verifications, oldest first.
  std::vector<Verification> verifications;
  std::optional<Extrinsics> extrinsics;
};

// One answer to a measurement, complete: the correction (smoothed on a stream that
// asked for it), the version, and the extrinsics its robot frame is mapped with.
struct PredictOutcome {
  Correction correction;
  int64_t version = 0;
  // The camera's extrinsics when the answer was made (null: none), for its robot frame.
  ExtrinsicsHandle extrinsics;
  // Smoothed by a stream's filter: correction holds the smoothed position, and this z
  // before smoothing.
  bool filtered = false;
  double unfiltered_z_mm = 0;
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

// Two aliased versions of a camera judged on the same verifications.
struct CompareReport {
  PairedComparison paired;
  std::string baseline_alias, candidate_alias;
  // What each one's training promised (nested held-out MAE).
  double baseline_nested_mae_mm = 0, candidate_nested_mae_mm = 0;
};

}  // namespace luxpose
