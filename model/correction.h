// Correction: applies a model version to one measurement.
//
// Pure and lock-free; safe to call from any thread on a shared ModelVersion.
#pragma once

#include <cstdint>

#include "common/status.h"
#include "model/model_version.h"
#include "model/sample.h"

namespace luxpose {

inline constexpr double kDefaultConfidence = 0.95;

struct Correction {
  // x and y are corrected where the version fitted them, else passed through.
  double x_mm = 0;
  double y_mm = 0;
  double z_mm = 0;
  bool x_corrected = false;
  bool y_corrected = false;
  // The prediction interval of z at `confidence`, when the version can give one.
  bool has_interval = false;
  double confidence = 0;
  double z_lo_mm = 0;
  double z_hi_mm = 0;
  int range = 0;
  double lux_lo = 0;
  double lux_hi = 0;
  // The measurement lay outside the span the range model was trained on.
  bool extrapolated = false;
};

// INVALID_ARGUMENT for a bad measurement; FAILED_PRECONDITION when the lux falls into a
// range that was skipped at training; OUT_OF_RANGE outside the range model's trained
// lux or z span unless `allow_extrapolation`.
Result<Correction> Correct(const ModelVersion& model, const Measurement& m,
                           bool allow_extrapolation,
                           double confidence = kDefaultConfidence);

// The half-width of the version's prediction interval at `confidence` (in (0, 1)): the
// ceil((n + 1) * confidence)-th smallest of its n held-out absolute residuals; infinity
// when that rank exceeds n (too few residuals for that confidence).
double IntervalHalfWidth(const IntervalCalibration& cal, double confidence);
// The fewest held-out residuals an interval at `confidence` needs.
size_t ResidualsNeeded(double confidence);

// Measurements as columns, for correcting many at once.
struct MeasurementColumns {
  const double* x_mm = nullptr;
  const double* y_mm = nullptr;
  const double* z_mm = nullptr;
  const double* lux = nullptr;
  size_t size = 0;
};

// What CorrectBatch did with one measurement.
enum class BatchOutcome : uint8_t {
  kCorrected = 0,
  kExtrapolated = 1,  // outside the range model's span, answered as allowed
  kRefused = 2,       // Correct would have failed: call it for the reason
};

// Correct over columns, without allocating: writes the corrected z, the range index and
// the outcome of every measurement (z is NaN where refused) and returns how many were
// refused. The same rules as Correct, row by row. Outputs hold `in.size` elements.
size_t CorrectBatch(const ModelVersion& model, const MeasurementColumns& in,
                    bool allow_extrapolation, double* z_out, int32_t* range_out,
                    BatchOutcome* outcome_out);

// Why Correct refused `m`, as a metric label: outside_lux_span, outside_z_span,
// skipped_range or invalid_measurement ("" when it would not refuse).
const char* RefusalReason(const ModelVersion& model, const Measurement& m);

}  // namespace luxpose
