// Shrunk per-range fits: a light range's slopes pulled toward the one-range fit of the
// same features, by a strength on standardized features, so a range with few or
// narrow samples borrows from the others instead of fitting its noise.
//
// For the candidates and the trainer. Pure; safe from any thread.
#pragma once

#include <Eigen/Eigenvalues>
#include <array>
#include <cstddef>
#include <iterator>
#include <optional>

#include "model/features.h"
#include "model/regression.h"

namespace luxpose {

// The strengths the training tries, weakest first (0: the per-range fit unshrunk).
inline constexpr double kShrinkStrengths[] = {0, 0.03, 0.1, 0.3, 1, 3, 10, 30};
inline constexpr size_t kShrinkStrengthCount = std::size(kShrinkStrengths);
// A figure per strength of kShrinkStrengths.
using PerStrength = std::array<double, kShrinkStrengthCount>;

// The penalized normal equations of one range on standardized features, decomposed
// once so that each strength costs a small product: a strength search refits a range
// at every strength from one decomposition.
//
// The fit minimizes the range's mean squared error plus `strength` times the sum over
// features of (slope - toward's slope)² times the feature's variance over `all` (the
// same rows left out); the intercept is free. Strength 0 is plain least squares.
class ShrinkSystem {
 public:
  // Empty when `range` has fewer than `min_samples` rows (or than the features + 2).
  static std::optional<ShrinkSystem> Make(const Moments& range, const Moments& all,
                                          const Moments::Vector& origin,
                                          size_t min_samples, FeatureSet features,
                                          Target target, const Coefficients& toward);

  // False when the system at this strength is singular.
  bool Solve(double strength, Coefficients* out) const;

 private:
  using Small = StandardFit::Small;
  using SmallVector = StandardFit::SmallVector;

  ShrinkSystem() = default;

  int p_ = 0;                        // features that vary over `all`
  int used_[kFeatureCount] = {};     // their feature indices
  double sd_[kFeatureCount] = {};    // their standard deviations over `all`
  double mean_[kFeatureCount] = {};  // and their means over the range
  double target_mean_ = 0;           // the target's mean over the range
  SmallVector rhs_;                  // standardized covariances with the target
  SmallVector toward_;               // toward's slopes, standardized
  Eigen::SelfAdjointEigenSolver<Small> eigen_;  // of the standardized covariances
};

// SolveShrunk at one strength: ShrinkSystem::Make then Solve; false where either fails.
bool SolveShrunk(const Moments& range, const Moments& all, const Moments::Vector& origin,
                 size_t min_samples, FeatureSet features, Target target,
                 const Coefficients& toward, double strength, Coefficients* out);

}  // namespace luxpose
