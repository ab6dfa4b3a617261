// Samples and measurements: the inputs of the correction, and their validation.
//
// Plain values; safe to share between threads once built.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "common/status.h"

namespace luxpose {

// What the tracker reported for one marker, with the light at the marker.
struct Measurement {
  double x_mm = 0;
  double y_mm = 0;
  double z_mm = 0;
  double lux = 0;
};

// How a measured pose was found in a stop's frames: counts, the spread of the frames it
// aggregates (median absolute deviation, mm) and the detection quality.
struct DetectionStats {
  int32_t frames = 0;        // frames received for the stop
  int32_t frames_used = 0;   // the settled ones (after the first K the client dropped,
                             // or from where the poses agree)
  int32_t frames_found = 0;  // of those, frames where the tracked marker was found
  double x_spread_mm = 0;    // median absolute deviations, over the frames taken
  double y_spread_mm = 0;
  double z_spread_mm = 0;
  double reprojection_px = 0;  // median over the frames taken
  double ambiguity = 0;        // median over the frames taken
  // Found but left out of the median: their pose disagreed with the others'.
  int32_t frames_outliers = 0;
};

// One rail stop of a calibration run: the measurement next to the ground truth.
struct Sample {
  Measurement measured;
  double true_x_mm = 0;
  double true_y_mm = 0;
  double true_z_mm = 0;
  // The rail stop within its run. Cross-validation holds out by true position across
  // runs instead (model/folds.h), which a stop of one run always shares.
  std::optional<int32_t> stop;
  // Set when the server measured the pose itself from frames.
  std::optional<DetectionStats> detection;
};

// A problem with one field of an input: which field, and why (value and what is
// accepted).
struct FieldError {
  std::string field;
  std::string reason;
};

// A sample of an upload found invalid: its 1-based position in the upload, where the
// client says it came from (may be empty) and why.
struct SampleProblem {
  size_t row = 0;
  FieldError error;
  std::string source;
};

// A stop the server measured from frames: its row in the upload, where the client says
// it came from (may be empty) and what was found.
struct DetectedStop {
  size_t row = 0;
  Sample sample;
  std::string source;
};

// How messages name a sample: "sample 2", or "sample 2 (stop0001_f000.png)".
std::string SampleLabel(size_t row, const std::string& source);

// Physical limits of every input: positions within +-100 m of the camera, light up to
// twice direct sunlight. Beyond them a number is a unit mistake or garbage, never a
// measurement.
inline constexpr double kMaxPositionMm = 100'000;
inline constexpr double kMaxLux = 200'000;

// The first problem of a measurement, or nothing when it is valid: every number finite
// and within the physical limits, lux >= 0, z > 0.
std::optional<FieldError> CheckMeasurement(const Measurement& m);

// The same for a sample: its measurement plus a ground truth within the limits, with
// true z > 0.
std::optional<FieldError> CheckSample(const Sample& s);

// CheckMeasurement as a Status (INVALID_ARGUMENT naming the field).
Status ValidateMeasurement(const Measurement& m);

}  // namespace luxpose
