// The scale of a locally adaptive prediction interval: how the spread of a version's
// held-out errors grows with the corrected depth or with the light. An interval is the
// conformal quantile of the normalized held-out residuals (|residual| / scale) times
// the scale of the measurement at hand (normalized split-conformal).
//
// For the interval calibration and the correction. Pure; safe from any thread.
#pragma once

#include <optional>
#include <string>

namespace luxpose {

// What the scale follows: nothing (one width for every measurement), the corrected z,
// its square, or the lux.
enum class ScaleKind { kConstant = 0, kDepth = 1, kDepthSquared = 2, kLux = 3 };
inline constexpr ScaleKind kScaleKinds[] = {ScaleKind::kConstant, ScaleKind::kDepth,
                                            ScaleKind::kDepthSquared, ScaleKind::kLux};
// "constant", "z", "z2", "lux".
const char* ScaleKindName(ScaleKind kind);
std::optional<ScaleKind> ParseScaleKind(const std::string& name);

// scale = max(floor, intercept + slope * regressor), relative: about 1 on average over
// the training, so the normalized residuals stay in mm.
struct IntervalScale {
  // A scale never falls below this share of its training mean.
  static constexpr double kFloor = 0.1;
  ScaleKind kind = ScaleKind::kConstant;
  double intercept = 1;
  double slope = 0;
  double floor = 1;

  double At(double z_mm, double lux) const;
  bool Valid() const;  // finite, positive floor, intercept + slope finite
};

// The regressor of `kind` for a measurement corrected to `z_mm` at `lux` (1 when
// constant).
double ScaleRegressor(ScaleKind kind, double z_mm, double lux);

// Least-squares sums of |residual| on [1, regressor].
struct ScaleSums {
  double n = 0, x = 0, xx = 0, r = 0, xr = 0;
  void Add(double regressor, double abs_residual);
  ScaleSums operator-(const ScaleSums& o) const;
};

// The scale of `kind` fitted to `sums` (through the origin when a free intercept would
// be negative under a rising slope) and made relative to their mean |residual|;
// the constant scale when kind is constant, the residuals are all zero, or the
// regressor does not vary.
IntervalScale FitScale(ScaleKind kind, const ScaleSums& sums);

}  // namespace luxpose
