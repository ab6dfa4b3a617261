// Least-squares corrections: true_z ~ 1 + x + y + z + lux (x, y, z measured), the
// published method, optionally with z² and lux·z; and the same for true x and true y.
//
// Pure functions on samples; no I/O. Safe to call from any thread.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "common/status.h"
#include "model/features.h"
#include "model/sample.h"

namespace luxpose {

// The published regressors besides the intercept, in coefficient order.
inline constexpr std::array<const char*, 4> kFeatureNames = {"x", "y", "z", "lux"};
inline constexpr size_t kCoefficientCount = kFeatureNames.size() + 1;
// Fewer samples than this can never determine the published coefficients with a
// residual left.
inline constexpr size_t kMinSamplesFloor = kCoefficientCount + 1;

// What a fit predicts.
enum class Target { kX = 0, kY = 1, kZ = 2 };

struct Coefficients {
  double intercept = 0;
  double x = 0;
  double y = 0;
  double z = 0;
  double lux = 0;
  double z2 = 0;     // of z², 0 unless the feature set has it
  double lux_z = 0;  // of lux·z, 0 unless the feature set has it

  double Apply(const Measurement& m) const {
    return intercept + x * m.x_mm + y * m.y_mm + z * m.z_mm + lux * m.lux +
           z2 * (m.z_mm * m.z_mm) + lux_z * (m.lux * m.z_mm);
  }
  double& operator[](int feature) {
    double* c[kFeatureCount] = {&x, &y, &z, &lux, &z2, &lux_z};
    return *c[feature];
  }
};

// How well a correction matches the ground truth over some samples.
struct Figures {
  size_t samples = 0;
  double r2 = 0;  // 0 where undefined: the truths do not vary
  double mae_mm = 0;
  double rmse_mm = 0;
  // MAE reduction against the raw tracker on the same samples, in %.
  double reduction_pct = 0;
};

// The lux and measured-z span a fit was trained on, and where the marker was.
struct Span {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  // How far beyond the trained x and y span a measurement is still inside, for versions
  // that recorded x and y in mm only. A rail run moves the marker along z; its x and y
  // vary only by the tracker's lateral noise, so the same marker seen again may land
  // just outside.
  static constexpr double kLateralMarginMm = 5;
  // How far beyond the trained image span (below) a measurement is still inside: 5 px
  // at a focal length of 1000 px, ten times the tracker's lateral noise.
  static constexpr double kImageMargin = 0.005;
  double lux_min = 0;
  double lux_max = 0;
  double z_min_mm = 0;
  double z_max_mm = 0;
  // The measured x and y (mm). Unbounded (-inf, inf) for versions stored before they
  // were recorded: those are checked on lux and z only.
  double x_min_mm = -kInf;
  double x_max_mm = kInf;
  double y_min_mm = -kInf;
  double y_max_mm = kInf;
  // Where in the image the marker was seen: the measured x/z and y/z (normalized image
  // coordinates, the pixel offset from the principal point over the focal length). The
  // tracker's errors follow the optics (distortion, vignetting, blur across the field),
  // so this, not x and y in mm, is what a rail at another depth or offset must have
  // tested. Unbounded for versions stored before they were recorded: those are checked
  // on x and y in mm.
  double u_min = -kInf;
  double u_max = kInf;
  double v_min = -kInf;
  double v_max = kInf;

  // Contains nothing; Add widens it.
  static Span Empty() {
    return {kInf, -kInf, kInf, -kInf, kInf, -kInf, kInf, -kInf, kInf, -kInf, kInf, -kInf};
  }
  void Add(const Measurement& m) {
    lux_min = std::min(lux_min, m.lux);
    lux_max = std::max(lux_max, m.lux);
    z_min_mm = std::min(z_min_mm, m.z_mm);
    z_max_mm = std::max(z_max_mm, m.z_mm);
    x_min_mm = std::min(x_min_mm, m.x_mm);
    x_max_mm = std::max(x_max_mm, m.x_mm);
    y_min_mm = std::min(y_min_mm, m.y_mm);
    y_max_mm = std::max(y_max_mm, m.y_mm);
    u_min = std::min(u_min, ImageU(m));
    u_max = std::max(u_max, ImageU(m));
    v_min = std::min(v_min, ImageV(m));
    v_max = std::max(v_max, ImageV(m));
  }
  bool LateralKnown() const { return std::isfinite(x_min_mm); }
  bool ImageKnown() const { return std::isfinite(u_min); }
  // Checked in mm: known in mm only.
  bool LateralOnlyInMm() const { return LateralKnown() && !ImageKnown(); }

  static double ImageU(const Measurement& m) { return m.x_mm / m.z_mm; }
  static double ImageV(const Measurement& m) { return m.y_mm / m.z_mm; }
};

// 0, 1, ..., n - 1: every row of n samples.
std::vector<size_t> AllRows(size_t n);

// The span of the samples at `rows`, or of all samples.
Span SpanOf(const std::vector<Sample>& samples, const std::vector<size_t>& rows);
Span SpanOf(const std::vector<Sample>& samples);

// Sufficient statistics of the least-squares problems over some rows: the sums of the
// outer products of v = [1, features..., true_x, true_y, true_z] - origin (origin's 1
// excepted), so that fits over unions and differences of row sets cost nothing but
// adding and subtracting. Taking every sum about one origin row of the data keeps the
// sums small and the centring exact (a feature that never moves sums to exactly 0).
class Moments {
 public:
  static constexpr int kDim = 1 + kFeatureCount + 3;
  static constexpr int kTargetIndex0 = 1 + kFeatureCount;
  using Matrix = Eigen::Matrix<double, kDim, kDim>;
  using Vector = Eigen::Matrix<double, kDim, 1>;

  // The vector a sample contributes, about `origin`'s.
  static Vector Row(const Sample& s, const Vector& origin);
  static Vector Origin(const Sample& origin);

  void Add(const Vector& row) { sums_.selfadjointView<Eigen::Upper>().rankUpdate(row); }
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

// The least-squares coefficients of `target` on `features`, from moments taken about
// `origin`: centred and scaled normal equations (the correlation matrix of the
// features) solved by a pivoted LDLT. A feature whose spread is negligible
// against its magnitude is constant and dropped. FAILED_PRECONDITION with the reason
// when there are fewer than `min_samples` rows (or too few to leave a residual for the
// features), or the features left are collinear.
Result<SolvedFit> SolveMoments(const Moments& moments, const Sample& origin,
                               size_t min_samples, FeatureSet features = {},
                               Target target = Target::kZ);

// A fit with its standardized normal equations kept, for the leverage of rows: with
// z the standardized features of a row and R the features' correlation matrix, a row's
// leverage against another's is (1 + z_i' R^-1 z_j) / n.
struct StandardFit {
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kFeatureCount,
                              kFeatureCount>;
  using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kFeatureCount, 1>;

  int p = 0;  // features kept
  int kept[kFeatureCount] = {};
  double center[kFeatureCount] = {};  // mean of each kept feature
  double scale[kFeatureCount] = {};   // and its standard deviation
  size_t n = 0;
  Eigen::LDLT<Small> ldlt;  // of R
  Coefficients coef;

  SmallVector Standardize(const Measurement& m) const {
    auto f = FeatureValues(m);
    SmallVector z(p);
    for (int a = 0; a < p; ++a) z(a) = (f[kept[a]] - center[a]) / scale[a];
    return z;
  }
};

// SolveMoments keeping the standardized system; false where SolveMoments would fail.
bool SolveStandard(const Moments& moments, const Moments::Vector& origin,
                   size_t min_samples, FeatureSet features, Target target,
                   StandardFit* out);

// SolveMoments without the messages, for search loops: false where it would fail.
bool SolveMomentsFast(const Moments& moments, const Moments::Vector& origin,
                      size_t min_samples, FeatureSet features, Target target,
                      Coefficients* out);

// Accumulates the figures of predictions against the truth, one row at a time.
class FigureSums {
 public:
  void Add(const Sample& s, double predicted_z) {
    Add(predicted_z, s.true_z_mm, s.measured.z_mm);
  }
  // One prediction of any coordinate, with the truth and the tracker's raw value.
  void Add(double predicted, double truth, double raw);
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

}  // namespace luxpose
