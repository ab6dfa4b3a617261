// Correction: applies a model version to one measurement, or to many at once.
//
// For the server, clients and tests. Pure, lock-free; safe from any thread.
#pragma once

#include <cstdint>

#include "common/status.h"
#include "model/interval.h"  // IntervalHalfWidth, ResidualsNeeded, kDefaultConfidence
#include "model/model_version.h"
#include "model/sample.h"

namespace luxpose {

struct Correction {
  // x and y are corrected where the version fitted them, else passed through along the
  // measured ray (scaled by z_mm / measured z).
  double x_mm = 0;
  double y_mm = 0;
  double z_mm = 0;
  bool x_corrected = false;
  bool y_corrected = false;
  // The prediction interval of z at `confidence`, when the version can give one, and
  // the standard deviation of z's error; both follow the version's interval scale.
  bool has_interval = false;
  double confidence = 0;
  double z_lo_mm = 0;
  double z_hi_mm = 0;
  double z_sd_mm = 0;
  // The same for x and y where they are corrected and the version calibrated them.
  bool has_x_interval = false;
  double x_lo_mm = 0, x_hi_mm = 0, x_sd_mm = 0;
  bool has_y_interval = false;
  double y_lo_mm = 0, y_hi_mm = 0, y_sd_mm = 0;
  int range = 0;
  double lux_lo = 0;
  double lux_hi = 0;
  // The measurement lay outside the span the range model was trained on.
  bool extrapolated = false;
};

// The corrected position of `m`, or the refusal (model/refusal.h) as an error whose
// ErrorInfo names the reason: INVALID_MEASUREMENT; VERSION_QUARANTINED or SKIPPED_RANGE
// (the lux falls into a range skipped at training); OUTSIDE_LUX_SPAN,
// OUTSIDE_DEPTH_SPAN, OUTSIDE_IMAGE_SPAN or OUTSIDE_LATERAL_SPAN outside what the range
// model was tested on, unless `allow_extrapolation`; NON_FINITE.
// x and y that the version did not fit are passed through along the measured ray:
// x_measured * z_corrected / z_measured (x_corrected stays false).
Result<Correction> Correct(const ModelVersion& model, const Measurement& m,
                           bool allow_extrapolation,
                           double confidence = kDefaultConfidence);

}  // namespace luxpose
