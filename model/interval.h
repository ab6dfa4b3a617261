// Prediction intervals: split-conformal calibration on the held-out residuals of a
// training, and the half-width an interval at some confidence gets from it.
//
// For the trainer, the correction and the service layer. Pure; safe from any thread.
#pragma once

#include <cstddef>
#include <vector>

#include "model/model_version.h"
#include "model/sample.h"

namespace luxpose {

inline constexpr double kDefaultConfidence = 0.95;

// The calibration from held-out predictions `pred` of the samples' true z (NaN where a
// row was not predicted), each row held out in fold `fold[row]` of `folds`. Its coverage
// judges every fold by the interval at `confidence` calibrated on the other folds.
IntervalCalibration Calibrate(const std::vector<Sample>& samples,
                              const std::vector<double>& pred,
                              const std::vector<int>& fold, int folds, double confidence);

// The half-width of the version's prediction interval at `confidence` (in (0, 1)): the
// ceil((n + 1) * confidence)-th smallest of its n held-out absolute residuals; infinity
// when that rank exceeds n (too few residuals for that confidence).
double IntervalHalfWidth(const IntervalCalibration& cal, double confidence);
// The fewest held-out residuals an interval at `confidence` needs.
size_t ResidualsNeeded(double confidence);

}  // namespace luxpose
