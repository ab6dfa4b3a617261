#include "model/regression.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace luxpose {
namespace {

// The means and (co)variances of the columns of moments of n rows, about the origin;
// column 0 of the sums is the constant.
struct Centred {
  const Moments::Matrix& m;
  double inv_n;

  double mean(int j) const { return m(0, j) * inv_n; }
  double cov(int j, int k) const {
    return m(std::min(j, k), std::max(j, k)) * inv_n - mean(j) * mean(k);
  }
};

// Keeps the features of `features` whose spread is not negligible against their
// magnitude, with their centre and scale, in `fit`; the names of the others (constant)
// go to `dropped` when it is not null.
void KeepFeatures(const Centred& c, const Moments::Vector& origin, FeatureSet features,
                  StandardFit& fit, std::vector<std::string>* dropped) {
  int p = 0;
  for (int j = 0; j < kFeatureCount; ++j) {
    if (!features.Uses(j)) continue;
    double sd = std::sqrt(std::max(0.0, c.cov(j + 1, j + 1)));
    double magnitude = std::abs(c.mean(j + 1) + origin(j + 1));
    if (sd <= 1e-9 * std::max(1.0, magnitude)) {
      if (dropped) dropped->push_back(kAllFeatureNames[j]);
      continue;
    }
    fit.kept[p] = j;
    fit.center[p] = c.mean(j + 1) + origin(j + 1);
    fit.scale[p] = sd;
    ++p;
  }
  fit.p = p;
}

// The standardized coefficients of column t on the kept features (fit.p > 0) into
// `beta`, with the LDLT of their correlation matrix kept in `fit`; false (and the
// reason into `why` when not null) when the features are collinear.
bool SolveCorrelation(const Centred& c, int t, StandardFit& fit,
                      StandardFit::SmallVector& beta, std::string* why) {
  const int p = fit.p;
  StandardFit::Small corr(p, p);
  StandardFit::SmallVector rhs(p);
  for (int a = 0; a < p; ++a) {
    for (int b = 0; b < p; ++b)
      corr(a, b) =
          c.cov(fit.kept[a] + 1, fit.kept[b] + 1) / (fit.scale[a] * fit.scale[b]);
    rhs(a) = c.cov(fit.kept[a] + 1, t) / fit.scale[a];
  }
  // A pivoted LDLT of the correlation matrix: a pivot below 1e-10 of the largest is
  // a dependent feature. The correlation matrix squares the condition of the design,
  // so that is a condition number of about 1e5 for the standardized columns.
  fit.ldlt.compute(corr);
  const auto& d = fit.ldlt.vectorD();
  const double largest = d.cwiseAbs().maxCoeff();
  int rank = 0;
  for (int a = 0; a < p; ++a) rank += d(a) > 1e-10 * largest;
  if (fit.ldlt.info() != Eigen::Success || rank < p) {
    if (why) {
      *why = "rank-deficient: " + std::to_string(fit.n) + " samples determine " +
             std::to_string(rank + 1) + " of " + std::to_string(p + 1) +
             " coefficients (features move together)";
    }
    return false;
  }
  beta = fit.ldlt.solve(rhs);
  return true;
}

// The shared core of the solvers; `dropped` and `why` may be null.
bool Solve(const Moments& moments, const Moments::Vector& origin, size_t min_samples,
           FeatureSet features, Target target, StandardFit* out,
           std::vector<std::string>* dropped, std::string* why) {
  const size_t n = moments.count();
  const size_t needed = std::max(min_samples, static_cast<size_t>(features.size()) + 2);
  if (n < needed) {
    if (why) {
      *why = "too few samples: " + std::to_string(n) + ", needs at least " +
             std::to_string(needed);
    }
    return false;
  }
  const int t = Moments::kTargetIndex0 + static_cast<int>(target);
  const Centred c{moments.sums(), 1.0 / static_cast<double>(n)};
  StandardFit& fit = *out;
  fit.n = n;
  KeepFeatures(c, origin, features, fit, dropped);
  const int p = fit.p;
  StandardFit::SmallVector beta = StandardFit::SmallVector::Zero(p);
  if (p > 0 && !SolveCorrelation(c, t, fit, beta, why)) return false;

  Coefficients coef;
  coef.intercept = c.mean(t) + origin(t);
  for (int a = 0; a < p; ++a) {
    double w = beta(a) / fit.scale[a];
    coef[fit.kept[a]] = w;
    coef.intercept -= w * fit.center[a];
  }
  fit.coef = coef;
  return true;
}

}  // namespace

Moments::Vector Moments::Origin(const Sample& o) {
  Vector v;
  auto f = FeatureValues(o.measured);
  v << 0.0, f[0], f[1], f[2], f[3], f[4], f[5], o.true_x_mm, o.true_y_mm, o.true_z_mm;
  return v;
}

Moments::Vector Moments::Row(const Sample& s, const Vector& origin) {
  Vector v = Origin(s) - origin;
  v(0) = 1.0;
  return v;
}

Result<SolvedFit> SolveMoments(const Moments& moments, const Sample& origin,
                               size_t min_samples, FeatureSet features, Target target) {
  SolvedFit fit;
  StandardFit standard;
  std::string why;
  if (!Solve(moments, Moments::Origin(origin), min_samples, features, target, &standard,
             &fit.dropped_features, &why)) {
    return FailedPrecondition(why);
  }
  fit.coef = standard.coef;
  return fit;
}

bool SolveStandard(const Moments& moments, const Moments::Vector& origin,
                   size_t min_samples, FeatureSet features, Target target,
                   StandardFit* out) {
  return Solve(moments, origin, min_samples, features, target, out, nullptr, nullptr);
}

bool SolveMomentsFast(const Moments& moments, const Moments::Vector& origin,
                      size_t min_samples, FeatureSet features, Target target,
                      Coefficients* out) {
  StandardFit fit;
  if (!Solve(moments, origin, min_samples, features, target, &fit, nullptr, nullptr))
    return false;
  *out = fit.coef;
  return true;
}

Span SpanOf(const std::vector<Sample>& samples, const std::vector<size_t>& rows) {
  Span s = Span::Empty();
  for (size_t r : rows) s.Add(samples[r].measured);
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

void FigureSums::Add(double predicted, double truth, double raw) {
  if (n_ == 0) t0_ = truth;
  ++n_;
  double e = predicted - truth;
  abs_ += std::abs(e);
  sq_ += e * e;
  raw_abs_ += std::abs(raw - truth);
  double t = truth - t0_;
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
  f.r2 = tot > 0 ? 1.0 - sq_ / tot : 0.0;  // undefined where the truths do not vary
  f.reduction_pct = raw_abs_ > 0 ? 100.0 * (1.0 - abs_ / raw_abs_) : 0.0;
  return f;
}

Result<LinearFit> FitLinear(const std::vector<Sample>& samples,
                            const std::vector<size_t>& rows, size_t min_samples) {
  Moments moments;
  const Sample& origin = rows.empty() ? Sample{} : samples[rows[0]];
  const Moments::Vector about = Moments::Origin(origin);
  for (size_t r : rows) moments.Add(Moments::Row(samples[r], about));
  LUXPOSE_ASSIGN_OR_RETURN(auto solved, SolveMoments(moments, origin, min_samples));
  LinearFit fit;
  fit.coef = solved.coef;
  fit.dropped_features = std::move(solved.dropped_features);
  fit.span = SpanOf(samples, rows);
  FigureSums sums;
  for (size_t r : rows) sums.Add(samples[r], fit.coef.Apply(samples[r].measured));
  fit.figures = sums.Get();
  return fit;
}

}  // namespace luxpose
