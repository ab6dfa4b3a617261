// Least-squares correction of z: true_z ~ 1 + x + y + z + lux (x, y, z measured).
//
// Pure functions on samples; no I/O. Safe to call from any thread.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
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

// Sufficient statistics of the least-squares problem over some rows: the sums of the
// outer products of v = [1, x, y, z, lux, true_z] - origin (origin's 1 excepted), so
// that fits over unions and differences of row sets cost nothing but adding and
// subtracting. Taking every sum about one origin row of the data keeps the sums small
// and the centring exact (a feature that never moves sums to exactly 0).
class Moments {
 public:
  static constexpr int kDim = static_cast<int>(kCoefficientCount) + 1;
  using Matrix = Eigen::Matrix<double, kDim, kDim>;

  void Add(const Sample& s, const Sample& origin) {
    Eigen::Matrix<double, kDim, 1> v;
    v << 1.0, s.measured.x_mm - origin.measured.x_mm,
        s.measured.y_mm - origin.measured.y_mm, s.measured.z_mm - origin.measured.z_mm,
        s.measured.lux - origin.measured.lux, s.true_z_mm - origin.true_z_mm;
    sums_.selfadjointView<Eigen::Upper>().rankUpdate(v);
  }
  Moments& operator+=(const Moments& o) {
    sums_ += o.sums_;
    return *this;
  }
  Moments& operator-=(const Moments& o) {
    sums_ -= o.sums_;
    return *this;
  }
  size_t count() const { return static_cast<size_t>(std::llround(sums_(0, 0))); }
  // Upper triangle only.
  const Matrix& sums() const { return sums_; }

 private:
  Matrix sums_ = Matrix::Zero();
};

struct SolvedFit {
  Coefficients coef;
  std::vector<std::string> dropped_features;
};

// The least-squares coefficients of moments taken about `origin`: centred and scaled
// normal equations (the correlation matrix of the features) solved by a column-pivoting
// QR. A feature whose spread is negligible against its magnitude is constant and
// dropped. FAILED_PRECONDITION with the reason when there are fewer than `min_samples`
// rows or the features left are collinear.
Result<SolvedFit> SolveMoments(const Moments& moments, const Sample& origin,
                               size_t min_samples);

// Accumulates the figures of predictions against the truth, one row at a time.
class FigureSums {
 public:
  void Add(const Sample& s, double predicted_z);
  Figures Get() const;

 private:
  size_t n_ = 0;
  double abs_ = 0, sq_ = 0, raw_abs_ = 0;
  double t0_ = 0, t_ = 0, tt_ = 0;  // true z about the first row's, and its square
};

struct LinearFit {
  Coefficients coef;
  // Features constant over the samples, left out with coefficient 0.
  std::vector<std::string> dropped_features;
  Span span;
  // In-sample figures.
  Figures figures;
};

// Fits the samples at `rows` of `samples` (SolveMoments on their moments), with the
// span and in-sample figures.
Result<LinearFit> FitLinear(const std::vector<Sample>& samples,
                            const std::vector<size_t>& rows, size_t min_samples);

// Figures of `predicted_z` against the samples' true z; reduction against their
// measured z.
Figures ComputeFigures(const std::vector<Sample>& samples,
                       const std::vector<size_t>& rows,
                       const std::vector<double>& predicted_z);

}  // namespace luxpose
