#include "model/regression.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace luxpose {
namespace {

double Feature(const Measurement& m, size_t j) {
  switch (j) {
    case 0:
      return m.x_mm;
    case 1:
      return m.y_mm;
    case 2:
      return m.z_mm;
    default:
      return m.lux;
  }
}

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

Result<LinearFit> FitLinear(const std::vector<Sample>& samples,
                            const std::vector<size_t>& rows, size_t min_samples) {
  const size_t n = rows.size();
  if (n < min_samples) {
    return FailedPrecondition("too few samples: " + std::to_string(n) +
                              ", needs at least " + std::to_string(min_samples));
  }

  // Standardize each feature so that rank detection is scale-free; a feature whose
  // spread is negligible against its magnitude is constant and dropped.
  LinearFit fit;
  std::vector<size_t> kept;
  std::vector<double> mean(kFeatureNames.size()), scale(kFeatureNames.size());
  for (size_t j = 0; j < kFeatureNames.size(); ++j) {
    double sum = 0, lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (size_t r : rows) {
      double v = Feature(samples[r].measured, j);
      sum += v;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    mean[j] = sum / n;
    double ss = 0;
    for (size_t r : rows) ss += std::pow(Feature(samples[r].measured, j) - mean[j], 2);
    scale[j] = std::sqrt(ss / n);
    if (hi - lo <= 1e-9 * std::max({1.0, std::abs(lo), std::abs(hi)})) {
      fit.dropped_features.push_back(kFeatureNames[j]);
    } else {
      kept.push_back(j);
    }
  }

  Eigen::MatrixXd a(n, kept.size() + 1);
  Eigen::VectorXd b(n);
  for (size_t i = 0; i < n; ++i) {
    const Sample& s = samples[rows[i]];
    a(i, 0) = 1.0;
    for (size_t k = 0; k < kept.size(); ++k) {
      a(i, k + 1) = (Feature(s.measured, kept[k]) - mean[kept[k]]) / scale[kept[k]];
    }
    b(i) = s.true_z_mm;
  }

  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  qr.setThreshold(1e-9);
  if (qr.rank() < a.cols()) {
    return FailedPrecondition("rank-deficient: " + std::to_string(n) +
                              " samples determine " + std::to_string(qr.rank()) + " of " +
                              std::to_string(a.cols()) +
                              " coefficients (features move together)");
  }
  Eigen::VectorXd beta = qr.solve(b);

  fit.coef.intercept = beta(0);
  for (size_t k = 0; k < kept.size(); ++k) {
    size_t j = kept[k];
    double c = beta(k + 1) / scale[j];
    *CoefficientOf(fit.coef, j) = c;
    fit.coef.intercept -= c * mean[j];
  }
  fit.span = SpanOf(samples, rows);

  std::vector<double> predicted(n);
  for (size_t i = 0; i < n; ++i) predicted[i] = fit.coef.Apply(samples[rows[i]].measured);
  fit.figures = ComputeFigures(samples, rows, predicted);
  return fit;
}

Figures ComputeFigures(const std::vector<Sample>& samples,
                       const std::vector<size_t>& rows,
                       const std::vector<double>& predicted_z) {
  Figures f;
  f.samples = rows.size();
  if (rows.empty()) return f;
  double mean_true = 0;
  for (size_t r : rows) mean_true += samples[r].true_z_mm;
  mean_true /= rows.size();

  double abs_sum = 0, sq_sum = 0, tot_sum = 0, raw_abs_sum = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const Sample& s = samples[rows[i]];
    double e = predicted_z[i] - s.true_z_mm;
    abs_sum += std::abs(e);
    sq_sum += e * e;
    tot_sum += std::pow(s.true_z_mm - mean_true, 2);
    raw_abs_sum += std::abs(s.measured.z_mm - s.true_z_mm);
  }
  f.mae_mm = abs_sum / rows.size();
  f.rmse_mm = std::sqrt(sq_sum / rows.size());
  f.r2 = tot_sum > 0 ? 1.0 - sq_sum / tot_sum : std::numeric_limits<double>::quiet_NaN();
  f.reduction_pct = raw_abs_sum > 0 ? 100.0 * (1.0 - abs_sum / raw_abs_sum) : 0.0;
  return f;
}

}  // namespace luxpose
