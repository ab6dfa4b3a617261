#include "model/correction.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace luxpose {

double IntervalHalfWidth(const IntervalCalibration& cal, double confidence) {
  const size_t n = cal.count;
  const double rank = std::ceil((static_cast<double>(n) + 1) * confidence - 1e-9);
  if (n == 0 || cal.abs_residuals.empty() || rank > static_cast<double>(n))
    return std::numeric_limits<double>::infinity();
  const size_t k = static_cast<size_t>(std::max(1.0, rank)) - 1;  // 0-based rank
  const size_t stored = cal.abs_residuals.size();
  if (stored == n) return cal.abs_residuals[k];
  // Stored order statistics are evenly spaced by rank: take the next one up.
  size_t i = stored == 1 ? 0 : (k * (stored - 1) + (n - 2)) / (n - 1);
  return cal.abs_residuals[std::min(i, stored - 1)];
}

size_t ResidualsNeeded(double confidence) {
  // The smallest n with ceil((n + 1) * confidence) <= n.
  size_t n = 1;
  while (std::ceil((static_cast<double>(n) + 1) * confidence - 1e-9) >
         static_cast<double>(n))
    ++n;
  return n;
}

Result<Correction> Correct(const ModelVersion& model, const Measurement& m,
                           bool allow_extrapolation, double confidence) {
  LUXPOSE_RETURN_IF_ERROR(ValidateMeasurement(m));
  int index = model.light_ranges.RangeOf(m.lux);
  const RangeModel& range = model.ranges[index];
  if (!range.fit) {
    return FailedPrecondition("lux " + std::to_string(m.lux) +
                              " falls into light range " +
                              model.light_ranges.Describe(index) + " of version " +
                              std::to_string(model.version) +
                              ", which was not fitted: " + range.skipped_reason);
  }
  const LinearFit& fit = *range.fit;
  bool inside = fit.span.Contains(m);
  if (!inside && !allow_extrapolation) {
    std::ostringstream msg;
    msg << "measurement (z " << m.z_mm << " mm, lux " << m.lux
        << ") is outside what light range " << model.light_ranges.Describe(index)
        << " of version " << model.version << " was trained on: lux " << fit.span.lux_min
        << ".." << fit.span.lux_max << ", measured z " << fit.span.z_min_mm << ".."
        << fit.span.z_max_mm << " mm; set allow_extrapolation to answer anyway";
    return OutOfRange(msg.str());
  }
  Correction c;
  c.x_corrected = range.x_fit.has_value();
  c.y_corrected = range.y_fit.has_value();
  c.x_mm = c.x_corrected ? range.x_fit->coef.Apply(m) : m.x_mm;
  c.y_mm = c.y_corrected ? range.y_fit->coef.Apply(m) : m.y_mm;
  c.z_mm = fit.coef.Apply(m);
  double half = IntervalHalfWidth(model.interval, confidence);
  if (std::isfinite(half)) {
    c.has_interval = true;
    c.confidence = confidence;
    c.z_lo_mm = c.z_mm - half;
    c.z_hi_mm = c.z_mm + half;
  }
  c.range = index;
  c.lux_lo = range.lux_lo;
  c.lux_hi = range.lux_hi;
  c.extrapolated = !inside;
  return c;
}

size_t CorrectBatch(const ModelVersion& model, const MeasurementColumns& in,
                    bool allow_extrapolation, double* z_out, int32_t* range_out,
                    BatchOutcome* outcome_out) {
  // The ranges flattened into small arrays, so that the loop below is only arithmetic
  // and compares.
  constexpr int kMaxFlat = 16;
  const std::vector<double>& bounds = model.light_ranges.boundaries();
  const int ranges = static_cast<int>(model.ranges.size());
  if (ranges > kMaxFlat || static_cast<int>(bounds.size()) + 1 != ranges) {
    // Not a shape the fast loop handles: row by row.
    size_t refused = 0;
    for (size_t i = 0; i < in.size; ++i) {
      Measurement m{in.x_mm[i], in.y_mm[i], in.z_mm[i], in.lux[i]};
      auto c = Correct(model, m, allow_extrapolation);
      range_out[i] = model.light_ranges.RangeOf(m.lux);
      z_out[i] = c.ok() ? c->z_mm : std::numeric_limits<double>::quiet_NaN();
      outcome_out[i] = !c.ok()           ? BatchOutcome::kRefused
                       : c->extrapolated ? BatchOutcome::kExtrapolated
                                         : BatchOutcome::kCorrected;
      refused += !c.ok();
    }
    return refused;
  }
  double b0[kMaxFlat], bx[kMaxFlat], by[kMaxFlat], bz[kMaxFlat], bl[kMaxFlat];
  double bzz[kMaxFlat], blz[kMaxFlat];
  double lux_lo[kMaxFlat], lux_hi[kMaxFlat], z_lo[kMaxFlat], z_hi[kMaxFlat];
  bool fitted[kMaxFlat];
  for (int r = 0; r < ranges; ++r) {
    const auto& fit = model.ranges[r].fit;
    fitted[r] = fit.has_value();
    Coefficients c = fit ? fit->coef : Coefficients{};
    Span sp = fit ? fit->span : Span{};
    b0[r] = c.intercept, bx[r] = c.x, by[r] = c.y, bz[r] = c.z, bl[r] = c.lux;
    bzz[r] = c.z2, blz[r] = c.lux_z;
    lux_lo[r] = sp.lux_min, lux_hi[r] = sp.lux_max, z_lo[r] = sp.z_min_mm,
    z_hi[r] = sp.z_max_mm;
  }
  const int nb = static_cast<int>(bounds.size());
  size_t refused = 0;
  for (size_t i = 0; i < in.size; ++i) {
    const double x = in.x_mm[i], y = in.y_mm[i], z = in.z_mm[i], lux = in.lux[i];
    int r = 0;
    for (int k = 0; k < nb; ++k) r += lux >= bounds[k];
    const bool valid = std::isfinite(x) && std::isfinite(y) && std::isfinite(z) &&
                       std::isfinite(lux) && lux >= 0 && z > 0;
    const bool inside =
        lux >= lux_lo[r] && lux <= lux_hi[r] && z >= z_lo[r] && z <= z_hi[r];
    const bool ok = valid && fitted[r] && (inside || allow_extrapolation);
    range_out[i] = r;
    z_out[i] = ok ? b0[r] + bx[r] * x + by[r] * y + bz[r] * z + bl[r] * lux +
                        bzz[r] * (z * z) + blz[r] * (lux * z)
                  : std::numeric_limits<double>::quiet_NaN();
    outcome_out[i] = !ok      ? BatchOutcome::kRefused
                     : inside ? BatchOutcome::kCorrected
                              : BatchOutcome::kExtrapolated;
    refused += !ok;
  }
  return refused;
}

const char* RefusalReason(const ModelVersion& model, const Measurement& m) {
  if (!ValidateMeasurement(m).ok()) return "invalid_measurement";
  const RangeModel& range = model.ranges[model.light_ranges.RangeOf(m.lux)];
  if (!range.fit) return "skipped_range";
  const Span& span = range.fit->span;
  if (m.lux < span.lux_min || m.lux > span.lux_max) return "outside_lux_span";
  if (m.z_mm < span.z_min_mm || m.z_mm > span.z_max_mm) return "outside_z_span";
  return "";
}

}  // namespace luxpose
