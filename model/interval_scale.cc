#include "model/interval_scale.h"

#include <algorithm>
#include <cmath>

namespace luxpose {

const char* ScaleKindName(ScaleKind kind) {
  switch (kind) {
    case ScaleKind::kDepth:
      return "z";
    case ScaleKind::kDepthSquared:
      return "z2";
    case ScaleKind::kLux:
      return "lux";
    case ScaleKind::kConstant:
      break;
  }
  return "constant";
}

std::optional<ScaleKind> ParseScaleKind(const std::string& name) {
  for (ScaleKind k : kScaleKinds) {
    if (name == ScaleKindName(k)) return k;
  }
  return std::nullopt;
}

double ScaleRegressor(ScaleKind kind, double z_mm, double lux) {
  switch (kind) {
    case ScaleKind::kDepth:
      return z_mm;
    case ScaleKind::kDepthSquared:
      return z_mm * z_mm;
    case ScaleKind::kLux:
      return lux;
    case ScaleKind::kConstant:
      break;
  }
  return 1;
}

double IntervalScale::At(double z_mm, double lux) const {
  if (kind == ScaleKind::kConstant) return intercept;
  return std::max(floor, intercept + slope * ScaleRegressor(kind, z_mm, lux));
}

bool IntervalScale::Valid() const {
  return std::isfinite(intercept) && std::isfinite(slope) && std::isfinite(floor) &&
         floor > 0 && (kind != ScaleKind::kConstant || intercept > 0);
}

void ScaleSums::Add(double regressor, double abs_residual) {
  n += 1;
  x += regressor;
  xx += regressor * regressor;
  r += abs_residual;
  xr += regressor * abs_residual;
}

ScaleSums ScaleSums::operator-(const ScaleSums& o) const {
  return {n - o.n, x - o.x, xx - o.xx, r - o.r, xr - o.xr};
}

IntervalScale FitScale(ScaleKind kind, const ScaleSums& s) {
  IntervalScale constant;
  const double mean_r = s.n > 0 ? s.r / s.n : 0;
  if (kind == ScaleKind::kConstant || !(mean_r > 0)) return constant;
  const double var = s.xx / s.n - (s.x / s.n) * (s.x / s.n);
  const double mean_x = s.x / s.n;
  if (!(var > 1e-12 * std::max(1.0, mean_x * mean_x))) return constant;
  double slope = (s.xr / s.n - mean_x * mean_r) / var;
  double intercept = mean_r - slope * mean_x;
  // A scale must not cross zero inside the data: a negative intercept under a rising
  // slope (errors that grow faster than linearly) fits through the origin instead.
  if (intercept < 0 && slope > 0 && s.xx > 0) {
    slope = s.xr / s.xx;
    intercept = 0;
  }
  IntervalScale scale;
  scale.kind = kind;
  scale.slope = slope / mean_r;
  scale.intercept = intercept / mean_r;
  scale.floor = IntervalScale::kFloor;
  return scale.Valid() ? scale : constant;
}

}  // namespace luxpose
