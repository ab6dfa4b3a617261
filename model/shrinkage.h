// Shrunk per-range fits: a light range's slopes pulled toward the one-range fit of the
// same features, by a strength on standardized features, so a range with few or
// narrow samples borrows from the others instead of fitting its noise.
//
// For the candidates and the trainer. Pure; safe from any thread.
#pragma once

#include <cstddef>

#include "model/features.h"
#include "model/regression.h"

namespace luxpose {

// The strengths the training tries, weakest first (0: the per-range fit unshrunk).
inline constexpr double kShrinkStrengths[] = {0, 0.03, 0.1, 0.3, 1, 3, 10, 30};

// The fit of `target` on `features` over `range`, minimizing its mean squared error plus
// `strength` times the sum over features of (slope - toward's slope)² times the
// feature's variance over `all` (the same rows left out); the intercept is free. False
// when `range` has fewer than `min_samples` rows (or than the features + 2) or the
// system is singular; strength 0 is plain least squares.
bool SolveShrunk(const Moments& range, const Moments& all, const Moments::Vector& origin,
                 size_t min_samples, FeatureSet features, Target target,
                 const Coefficients& toward, double strength, Coefficients* out);

}  // namespace luxpose
