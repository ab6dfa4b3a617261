#include "model/shrinkage.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

namespace luxpose {
namespace {

// Entry (i, j) of a symmetric matrix stored as its upper triangle.
double Sym(const Moments::Matrix& m, int i, int j) { return i <= j ? m(i, j) : m(j, i); }

// The covariance of moment entries i and j over the rows summed in `m`.
double Covariance(const Moments::Matrix& m, double n, int i, int j) {
  return (Sym(m, i, j) - Sym(m, 0, i) * Sym(m, 0, j) / n) / n;
}

}  // namespace

bool SolveShrunk(const Moments& range, const Moments& all, const Moments::Vector& origin,
                 size_t min_samples, FeatureSet features, Target target,
                 const Coefficients& toward, double strength, Coefficients* out) {
  const double n = static_cast<double>(range.count());
  const double n_all = static_cast<double>(all.count());
  const size_t needed = std::max(min_samples, static_cast<size_t>(features.size()) + 2);
  if (range.count() < needed || n_all < 2) return false;
  const Moments::Matrix& s = range.sums();
  const Moments::Matrix& a = all.sums();
  std::vector<int> used;  // moment indices of the features that vary over `all`
  std::vector<double> sd;
  for (int f = 0; f < kFeatureCount; ++f) {
    const int i = 1 + f;
    const double var = Covariance(a, n_all, i, i);
    const double mean = Sym(a, 0, i) / n_all + origin(i);
    if (!features.Uses(f) || !(var > 1e-12 * std::max(1.0, mean * mean))) continue;
    used.push_back(i);
    sd.push_back(std::sqrt(var));
  }
  const int p = static_cast<int>(used.size());
  Coefficients target_slopes = toward;  // operator[] is for writing
  const int t = Moments::kTargetIndex0 + static_cast<int>(target);
  Eigen::MatrixXd lhs(p, p);
  Eigen::VectorXd rhs(p);
  for (int u = 0; u < p; ++u) {
    for (int v = 0; v < p; ++v)
      lhs(u, v) = Covariance(s, n, used[u], used[v]) / (sd[u] * sd[v]);
    lhs(u, u) += strength;
    rhs(u) = Covariance(s, n, used[u], t) / sd[u] +
             strength * sd[u] * target_slopes[used[u] - 1];
  }
  Eigen::LDLT<Eigen::MatrixXd> ldlt(lhs);
  if (p > 0 &&
      (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
       ldlt.vectorD().minCoeff() <= 1e-12 * std::max(1.0, ldlt.vectorD().maxCoeff())))
    return false;
  const Eigen::VectorXd scaled =
      p > 0 ? Eigen::VectorXd(ldlt.solve(rhs)) : Eigen::VectorXd();
  Coefficients coef;
  coef.intercept = Sym(s, 0, t) / n + origin(t);
  for (int u = 0; u < p; ++u) {
    const double w = scaled(u) / sd[u];
    if (!std::isfinite(w)) return false;
    coef[used[u] - 1] = w;
    coef.intercept -= w * (Sym(s, 0, used[u]) / n + origin(used[u]));
  }
  if (!std::isfinite(coef.intercept)) return false;
  *out = coef;
  return true;
}

}  // namespace luxpose
