// Least-squares correction of z: true_z ~ 1 + x + y + z + lux (x, y, z measured).
//
// Pure functions on samples; no I/O. Safe to call from any thread.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "common/status.h"
#include "model/sample.h"

namespace luxpose {

// The regressors besides the intercept, in coefficient order.
inline constexpr std::array<const char*, 4> kFeatureNames = {"x", "y", "z", "lux"};
inline constexpr size_t kCoefficientCount = kFeatureNames.size() + 1;
// Fewer samples than this can never determine the coefficients with a residual left.
inline constexpr size_t kMinSamplesFloor = kCoefficientCount + 1;

struct Coefficients {
  double intercept = 0;
  double x = 0;
  double y = 0;
  double z = 0;
  double lux = 0;

  double Apply(const Measurement& m) const {
    return intercept + x * m.x_mm + y * m.y_mm + z * m.z_mm + lux * m.lux;
  }
};

// How well a correction matches the ground truth over some samples.
struct Figures {
  size_t samples = 0;
  double r2 = 0;
  double mae_mm = 0;
  double rmse_mm = 0;
  // MAE reduction against the raw tracker on the same samples, in %.
  double reduction_pct = 0;
};

// The lux and measured-z span a fit was trained on.
struct Span {
  double lux_min = 0;
  double lux_max = 0;
  double z_min_mm = 0;
  double z_max_mm = 0;

  bool Contains(const Measurement& m) const {
    return m.lux >= lux_min && m.lux <= lux_max && m.z_mm >= z_min_mm &&
           m.z_mm <= z_max_mm;
  }
};

// 0, 1, ..., n - 1: every row of n samples.
std::vector<size_t> AllRows(size_t n);

// The span of the samples at `rows`, or of all samples.
Span SpanOf(const std::vector<Sample>& samples, const std::vector<size_t>& rows);
Span SpanOf(const std::vector<Sample>& samples);

struct LinearFit {
  Coefficients coef;
  // Features constant over the samples, left out with coefficient 0.
  std::vector<std::string> dropped_features;
  Span span;
  // In-sample figures.
  Figures figures;
};

// Fits the samples at `rows` of `samples` with a column-pivoting QR on standardized
// columns. FAILED_PRECONDITION with the reason when there are fewer than `min_samples`
// rows or the system stays rank-deficient after dropping constant features.
Result<LinearFit> FitLinear(const std::vector<Sample>& samples,
                            const std::vector<size_t>& rows, size_t min_samples);

// Figures of `predicted_z` against the samples' true z; reduction against their
// measured z.
Figures ComputeFigures(const std::vector<Sample>& samples,
                       const std::vector<size_t>& rows,
                       const std::vector<double>& predicted_z);

}  // namespace luxpose
