// Prediction intervals: split-conformal calibration on the held-out residuals of a
// training, and the half-width an interval at some confidence gets from it.
//
// For the trainer, the correction and the service layer. Pure; safe from any thread.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

#include "common/status.h"
#include "model/folds.h"
#include "model/light_ranges.h"
#include "model/model_version.h"
#include "model/regression.h"
#include "model/sample.h"

namespace luxpose {

inline constexpr double kDefaultConfidence = 0.95;

// What an interval calibration judges: held-out predictions `pred` of `target` for the
// samples (NaN where a row was not predicted), the held-out corrected z `depth` its
// scale may follow (for z, pred itself), each row held out in fold `split.fold[row]`.
struct HeldOutSet {
  const std::vector<Sample>& samples;
  const std::vector<double>& pred;
  const std::vector<double>& depth;
  const FoldAssignment& split;
  Target target = Target::kZ;
};

// The calibration of `held` at `confidence`. Every scale of kScaleKinds is judged by
// held-out coverage (each fold by the scale and quantile calibrated on the others) and
// the narrowest valid one serves; constant when none is valid. Its coverage is
// reported overall, in each third of the true depth span and in each of `ranges`.
// `forced`: that scale serves, whatever the others score (all are still judged).
IntervalCalibration Calibrate(const HeldOutSet& held, double confidence,
                              const LightRanges& ranges = LightRanges(),
                              std::optional<ScaleKind> forced = std::nullopt);

// One answer judged against the truth (a verification, an evaluated run).
struct JudgedAnswer {
  double abs_error = 0;
  double half_width = 0;  // of its interval; infinite when it had none
  double true_z = 0;
  double lux = 0;
};
// Their coverage within each third of their true depth span, with the mean half-width.
std::vector<CoverageGroup> CoverageByDepth(const std::vector<JudgedAnswer>& answers);

// The coverage a scale must reach, overall, from residuals of `stops` stops: the
// confidence less two binomial standard deviations.
double RequiredCoverage(double confidence, size_t stops);

// The half-width of the version's prediction interval at `confidence` (in (0, 1)): the
// ceil((n + 1) * confidence)-th smallest of its n normalized held-out residuals (mm
// for a constant scale); infinity
// when that rank exceeds n (too few residuals for that confidence).
// Inline: every Predict asks it.
inline double IntervalHalfWidth(const IntervalCalibration& cal, double confidence) {
  const size_t n = cal.count;
  const double rank = std::ceil((static_cast<double>(n) + 1) * confidence - 1e-9);
  if (n == 0 || cal.abs_residuals.empty() || rank > static_cast<double>(n))
    return std::numeric_limits<double>::infinity();
  const size_t k = static_cast<size_t>(std::max(1.0, rank)) - 1;  // 0-based rank
  const size_t stored = cal.abs_residuals.size();
  if (stored == n) return cal.abs_residuals[k];
  // Stored order statistics are evenly spaced by rank: take the next one up.
  size_t i = stored == 1 ? 0 : (k * (stored - 1) + (n - 2)) / (n - 1);
  return cal.abs_residuals[std::min(i, stored - 1)];
}
// The half-width at `confidence` of the interval of a measurement corrected to `z_mm`
// at `lux`: the quantile times the scale there.
inline double HalfWidthAt(const IntervalCalibration& cal, double confidence, double z_mm,
                          double lux) {
  return IntervalHalfWidth(cal, confidence) * cal.scale.At(z_mm, lux);
}
// The standard deviation of that measurement's error: the normalized residuals' root
// mean square times the scale.
double StandardDeviationAt(const IntervalCalibration& cal, double z_mm, double lux);

// The fewest held-out residuals an interval at `confidence` needs.
size_t ResidualsNeeded(double confidence);

// A request's confidence: 0 is the default; anything else must lie in (0, 1)
// (INVALID_ARGUMENT, reason INVALID_CONFIDENCE).
Result<double> ConfidenceOf(double requested);

}  // namespace luxpose
