#include "model/correction.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace luxpose {
namespace {

// An answer is never a non-finite number: a version whose coefficients blow up on this
// measurement refuses it instead.
Status CheckFiniteAnswer(const Correction& c, const ModelVersion& model) {
  const std::pair<const char*, double> fields[] = {{"x_mm", c.x_mm},
                                                   {"y_mm", c.y_mm},
                                                   {"z_mm", c.z_mm},
                                                   {"z_lo_mm", c.z_lo_mm},
                                                   {"z_hi_mm", c.z_hi_mm}};
  for (const auto& [name, v] : fields) {
    if (std::isfinite(v)) continue;
    return OutOfRange(std::string("version ") + std::to_string(model.version) +
                      " gives no finite " + name +
                      " for this measurement: it lies too far outside what the "
                      "version was trained on");
  }
  return Status::Ok();
}

}  // namespace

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
  LUXPOSE_RETURN_IF_ERROR(CheckFiniteAnswer(c, model));
  return c;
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
