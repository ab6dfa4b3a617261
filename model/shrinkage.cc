#include "model/shrinkage.h"

#include <algorithm>
#include <cmath>

namespace luxpose {
namespace {

// Entry (i, j) of a symmetric matrix stored as its upper triangle.
double Sym(const Moments::Matrix& m, int i, int j) { return i <= j ? m(i, j) : m(j, i); }

// The covariance of moment entries i and j over the rows summed in `m`.
double Covariance(const Moments::Matrix& m, double n, int i, int j) {
  return (Sym(m, i, j) - Sym(m, 0, i) * Sym(m, 0, j) / n) / n;
}

// An eigenvalue at or below this share of the largest makes a system singular.
constexpr double kSingular = 1e-12;

}  // namespace

std::optional<ShrinkSystem> ShrinkSystem::Make(const Moments& range, const Moments& all,
                                               const Moments::Vector& origin,
                                               size_t min_samples, FeatureSet features,
                                               Target target,
                                               const Coefficients& toward) {
  const double n = static_cast<double>(range.count());
  const double n_all = static_cast<double>(all.count());
  const size_t needed = std::max(min_samples, static_cast<size_t>(features.size()) + 2);
  if (range.count() < needed || n_all < 2) return std::nullopt;
  const Moments::Matrix& s = range.sums();
  const Moments::Matrix& a = all.sums();
  ShrinkSystem sys;
  Coefficients slopes = toward;  // operator[] is for writing
  for (int f = 0; f < kFeatureCount; ++f) {
    const int i = 1 + f;
    const double var = Covariance(a, n_all, i, i);
    const double mean = Sym(a, 0, i) / n_all + origin(i);
    if (!features.Uses(f) || !(var > 1e-12 * std::max(1.0, mean * mean))) continue;
    sys.used_[sys.p_] = f;
    sys.sd_[sys.p_] = std::sqrt(var);
    sys.mean_[sys.p_] = Sym(s, 0, i) / n + origin(i);
    ++sys.p_;
  }
  const int p = sys.p_;
  const int t = Moments::kTargetIndex0 + static_cast<int>(target);
  sys.target_mean_ = Sym(s, 0, t) / n + origin(t);
  Small cov(p, p);
  sys.rhs_.resize(p);
  sys.toward_.resize(p);
  for (int u = 0; u < p; ++u) {
    const int iu = 1 + sys.used_[u];
    for (int v = 0; v < p; ++v)
      cov(u, v) = Covariance(s, n, iu, 1 + sys.used_[v]) / (sys.sd_[u] * sys.sd_[v]);
    sys.rhs_(u) = Covariance(s, n, iu, t) / sys.sd_[u];
    sys.toward_(u) = sys.sd_[u] * slopes[sys.used_[u]];
  }
  if (p > 0) sys.eigen_.compute(cov);
  if (p > 0 && sys.eigen_.info() != Eigen::Success) return std::nullopt;
  return sys;
}

bool ShrinkSystem::Solve(double strength, Coefficients* out) const {
  Coefficients coef;
  coef.intercept = target_mean_;
  if (p_ > 0) {
    const SmallVector shifted = eigen_.eigenvalues().array() + strength;
    if (!(shifted.minCoeff() > kSingular * std::max(1.0, shifted.maxCoeff())))
      return false;
    const SmallVector scaled =
        eigen_.eigenvectors() *
        ((eigen_.eigenvectors().transpose() * (rhs_ + strength * toward_)).array() /
         shifted.array())
            .matrix();
    for (int u = 0; u < p_; ++u) {
      const double w = scaled(u) / sd_[u];
      if (!std::isfinite(w)) return false;
      coef[used_[u]] = w;
      coef.intercept -= w * mean_[u];
    }
  }
  if (!std::isfinite(coef.intercept)) return false;
  *out = coef;
  return true;
}

bool SolveShrunk(const Moments& range, const Moments& all, const Moments::Vector& origin,
                 size_t min_samples, FeatureSet features, Target target,
                 const Coefficients& toward, double strength, Coefficients* out) {
  auto sys =
      ShrinkSystem::Make(range, all, origin, min_samples, features, target, toward);
  return sys && sys->Solve(strength, out);
}

}  // namespace luxpose
