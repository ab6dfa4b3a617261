#include "model/regression.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace luxpose {
namespace {

double* CoefficientOf(Coefficients& c, size_t j) {
  switch (j) {
    case 0:
      return &c.x;
    case 1:
      return &c.y;
    case 2:
      return &c.z;
    default:
      return &c.lux;
  }
}

}  // namespace

Span SpanOf(const std::vector<Sample>& samples, const std::vector<size_t>& rows) {
  Span s{
      std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
      std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (size_t r : rows) {
    const Measurement& m = samples[r].measured;
    s.lux_min = std::min(s.lux_min, m.lux);
    s.lux_max = std::max(s.lux_max, m.lux);
    s.z_min_mm = std::min(s.z_min_mm, m.z_mm);
    s.z_max_mm = std::max(s.z_max_mm, m.z_mm);
  }
  return s;
}

std::vector<size_t> AllRows(size_t n) {
  std::vector<size_t> rows(n);
  for (size_t i = 0; i < n; ++i) rows[i] = i;
  return rows;
}

Span SpanOf(const std::vector<Sample>& samples) {
  return SpanOf(samples, AllRows(samples.size()));
}

Result<SolvedFit> SolveMoments(const Moments& moments, const Sample& origin,
                               size_t min_samples) {
  const size_t n = moments.count();
  if (n < min_samples) {
    return FailedPrecondition("too few samples: " + std::to_string(n) +
                              ", needs at least " + std::to_string(min_samples));
  }
  constexpr int kF = static_cast<int>(kFeatureNames.size());
  constexpr int kT = kF + 1;  // the target's index in the sums
  const Moments::Matrix& m = moments.sums();
  const double inv_n = 1.0 / static_cast<double>(n);
  // Means about the origin, and (co)variances; index 0 of the sums is the constant.
  auto mean = [&](int j) { return m(0, j) * inv_n; };
  auto cov = [&](int j, int k) {
    return m(std::min(j, k), std::max(j, k)) * inv_n - mean(j) * mean(k);
  };
  const double origin_value[kF] = {origin.measured.x_mm, origin.measured.y_mm,
                                   origin.measured.z_mm, origin.measured.lux};

  SolvedFit fit;
  std::vector<int> kept;
  std::vector<double> scale(kF + 1, 0);
  for (int j = 0; j < kF; ++j) {
    double sd = std::sqrt(std::max(0.0, cov(j + 1, j + 1)));
    double magnitude = std::abs(mean(j + 1) + origin_value[j]);
    if (sd <= 1e-9 * std::max(1.0, magnitude)) {
      fit.dropped_features.push_back(kFeatureNames[j]);
    } else {
      kept.push_back(j);
      scale[j] = sd;
    }
  }

  const int p = static_cast<int>(kept.size());
  Eigen::VectorXd beta = Eigen::VectorXd::Zero(p);
  if (p > 0) {
    Eigen::MatrixXd corr(p, p);
    Eigen::VectorXd rhs(p);
    for (int a = 0; a < p; ++a) {
      for (int b = 0; b < p; ++b) {
        corr(a, b) = cov(kept[a] + 1, kept[b] + 1) / (scale[kept[a]] * scale[kept[b]]);
      }
      rhs(a) = cov(kept[a] + 1, kT) / scale[kept[a]];
    }
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(corr);
    // The correlation matrix squares the condition of the design: 1e-10 here is a
    // condition number of about 1e5 for the standardized columns.
    qr.setThreshold(1e-10);
    if (qr.rank() < p) {
      return FailedPrecondition("rank-deficient: " + std::to_string(n) +
                                " samples determine " + std::to_string(qr.rank() + 1) +
                                " of " + std::to_string(p + 1) +
                                " coefficients (features move together)");
    }
    beta = qr.solve(rhs);
  }

  fit.coef.intercept = mean(kT) + origin.true_z_mm;
  for (int a = 0; a < p; ++a) {
    int j = kept[a];
    double c = beta(a) / scale[j];
    *CoefficientOf(fit.coef, static_cast<size_t>(j)) = c;
    fit.coef.intercept -= c * (mean(j + 1) + origin_value[j]);
  }
  return fit;
}

void FigureSums::Add(const Sample& s, double predicted_z) {
  if (n_ == 0) t0_ = s.true_z_mm;
  ++n_;
  double e = predicted_z - s.true_z_mm;
  abs_ += std::abs(e);
  sq_ += e * e;
  raw_abs_ += std::abs(s.measured.z_mm - s.true_z_mm);
  double t = s.true_z_mm - t0_;
  t_ += t;
  tt_ += t * t;
}

Figures FigureSums::Get() const {
  Figures f;
  f.samples = n_;
  if (n_ == 0) return f;
  double n = static_cast<double>(n_);
  double tot = tt_ - t_ * t_ / n;
  f.mae_mm = abs_ / n;
  f.rmse_mm = std::sqrt(sq_ / n);
  f.r2 = tot > 0 ? 1.0 - sq_ / tot : std::numeric_limits<double>::quiet_NaN();
  f.reduction_pct = raw_abs_ > 0 ? 100.0 * (1.0 - abs_ / raw_abs_) : 0.0;
  return f;
}

Result<LinearFit> FitLinear(const std::vector<Sample>& samples,
                            const std::vector<size_t>& rows, size_t min_samples) {
  Moments moments;
  const Sample& origin = rows.empty() ? Sample{} : samples[rows[0]];
  for (size_t r : rows) moments.Add(samples[r], origin);
  auto solved = SolveMoments(moments, origin, min_samples);
  if (!solved.ok()) return solved.status();
  LinearFit fit;
  fit.coef = solved->coef;
  fit.dropped_features = std::move(solved->dropped_features);
  fit.span = SpanOf(samples, rows);
  FigureSums sums;
  for (size_t r : rows) sums.Add(samples[r], fit.coef.Apply(samples[r].measured));
  fit.figures = sums.Get();
  return fit;
}

Figures ComputeFigures(const std::vector<Sample>& samples,
                       const std::vector<size_t>& rows,
                       const std::vector<double>& predicted_z) {
  FigureSums sums;
  for (size_t i = 0; i < rows.size(); ++i) sums.Add(samples[rows[i]], predicted_z[i]);
  return sums.Get();
}

}  // namespace luxpose
