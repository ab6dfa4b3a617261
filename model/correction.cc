#include "model/correction.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "common/text.h"

namespace luxpose {
namespace {

// An answer is never a non-finite number: a version whose coefficients blow up on this
// measurement refuses it instead.
Status CheckFiniteAnswer(const Correction& c, const ModelVersion& model) {
  const std::pair<const char*, double> fields[] = {
      {"x_mm", c.x_mm},       {"y_mm", c.y_mm},       {"z_mm", c.z_mm},
      {"z_lo_mm", c.z_lo_mm}, {"z_hi_mm", c.z_hi_mm}, {"z_sd_mm", c.z_sd_mm},
      {"x_lo_mm", c.x_lo_mm}, {"x_hi_mm", c.x_hi_mm}, {"x_sd_mm", c.x_sd_mm},
      {"y_lo_mm", c.y_lo_mm}, {"y_hi_mm", c.y_hi_mm}, {"y_sd_mm", c.y_sd_mm}};
  for (const auto& [name, v] : fields) {
    if (std::isfinite(v)) continue;
    return OutOfRange(std::string("version ") + std::to_string(model.version) +
                      " gives no finite " + name +
                      " for this measurement: it lies too far outside what the "
                      "version was trained on");
  }
  return Status::Ok();
}

// One input of the model checked against the trained span.
struct Outside {
  const char* field;
  const char* reason;  // the refusal reason label
  double Measurement::*value;
  double Span::*min;
  double Span::*max;
  double margin;  // accepted beyond min and max
};

constexpr Outside kSpanChecks[] = {
    {"lux", "outside_lux_span", &Measurement::lux, &Span::lux_min, &Span::lux_max, 0},
    {"z", "outside_z_span", &Measurement::z_mm, &Span::z_min_mm, &Span::z_max_mm, 0},
    {"x", "outside_x_span", &Measurement::x_mm, &Span::x_min_mm, &Span::x_max_mm,
     Span::kLateralMarginMm},
    {"y", "outside_y_span", &Measurement::y_mm, &Span::y_min_mm, &Span::y_max_mm,
     Span::kLateralMarginMm}};

// The first input of `m` outside `span`; null when `span` contains `m`.
const Outside* FirstOutside(const Span& span, const Measurement& m) {
  for (const Outside& o : kSpanChecks) {
    if (m.*o.value < span.*o.min - o.margin || m.*o.value > span.*o.max + o.margin)
      return &o;
  }
  return nullptr;
}

// OUT_OF_RANGE naming the input outside what range `index` was trained on, and the span.
Status OutsideSpan(const ModelVersion& model, int index, const Measurement& m) {
  const Span& span = model.ranges[index].fit->span;
  const Outside* outside = FirstOutside(span, m);
  std::ostringstream msg;
  msg << "measurement (x " << m.x_mm << ", y " << m.y_mm << ", z " << m.z_mm
      << " mm, lux " << m.lux << ") is outside what light range "
      << model.light_ranges.Describe(index) << " of version " << model.version
      << " was trained on";
  if (outside) msg << ", in " << outside->field;
  msg << ": lux " << span.lux_min << ".." << span.lux_max << ", measured z "
      << span.z_min_mm << ".." << span.z_max_mm << " mm";
  if (span.LateralKnown()) {
    msg << ", x " << span.x_min_mm << ".." << span.x_max_mm << " mm, y " << span.y_min_mm
        << ".." << span.y_max_mm << " mm (x and y accepted up to "
        << Span::kLateralMarginMm << " mm beyond)";
  }
  msg << "; set allow_extrapolation to answer anyway";
  return OutOfRange(msg.str());
}

// The interval of one axis, corrected to `value`, at a measurement corrected to z at
// `lux`; false when the calibration cannot give one at `confidence`.
bool AxisInterval(const IntervalCalibration& cal, double confidence, double value,
                  double z_mm, double lux, double* lo, double* hi, double* sd) {
  const double half = HalfWidthAt(cal, confidence, z_mm, lux);
  if (!std::isfinite(half)) return false;
  *lo = value - half;
  *hi = value + half;
  *sd = StandardDeviationAt(cal, z_mm, lux);
  return true;
}

// The intervals of z, and of x and y where corrected, into `c`.
void SetIntervals(const ModelVersion& model, double lux, double confidence,
                  Correction& c) {
  c.has_interval = AxisInterval(model.interval, confidence, c.z_mm, c.z_mm, lux,
                                &c.z_lo_mm, &c.z_hi_mm, &c.z_sd_mm);
  if (c.has_interval) c.confidence = confidence;
  if (c.x_corrected)
    c.has_x_interval = AxisInterval(model.lateral_x.interval, confidence, c.x_mm, c.z_mm,
                                    lux, &c.x_lo_mm, &c.x_hi_mm, &c.x_sd_mm);
  if (c.y_corrected)
    c.has_y_interval = AxisInterval(model.lateral_y.interval, confidence, c.y_mm, c.z_mm,
                                    lux, &c.y_lo_mm, &c.y_hi_mm, &c.y_sd_mm);
}

}  // namespace

Result<Correction> Correct(const ModelVersion& model, const Measurement& m,
                           bool allow_extrapolation, double confidence) {
  LUXPOSE_RETURN_IF_ERROR(ValidateMeasurement(m));
  if (!model.quarantined.empty()) {
    return FailedPrecondition(
        "version " + std::to_string(model.version) +
        " is quarantined and serves nothing: " + model.quarantined.substr(0, 160) +
        "; point the alias at a sound version");
  }
  int index = model.light_ranges.RangeOf(m.lux);
  const RangeModel& range = model.ranges[index];
  if (!range.fit) {
    return FailedPrecondition("lux " + ShowNumber(m.lux, 6) + " falls into light range " +
                              model.light_ranges.Describe(index) + " of version " +
                              std::to_string(model.version) +
                              ", which was not fitted: " + range.skipped_reason);
  }
  const LinearFit& fit = *range.fit;
  bool inside = fit.span.Contains(m);
  if (!inside && !allow_extrapolation) return OutsideSpan(model, index, m);
  Correction c;
  c.x_corrected = range.x_fit.has_value();
  c.y_corrected = range.y_fit.has_value();
  c.x_mm = c.x_corrected ? range.x_fit->coef.Apply(m) : m.x_mm;
  c.y_mm = c.y_corrected ? range.y_fit->coef.Apply(m) : m.y_mm;
  c.z_mm = fit.coef.Apply(m);
  SetIntervals(model, m.lux, confidence, c);
  c.range = index;
  c.lux_lo = range.lux_lo;
  c.lux_hi = range.lux_hi;
  c.extrapolated = !inside;
  LUXPOSE_RETURN_IF_ERROR(CheckFiniteAnswer(c, model));
  return c;
}

const char* RefusalReason(const ModelVersion& model, const Measurement& m) {
  if (!ValidateMeasurement(m).ok()) return "invalid_measurement";
  if (!model.quarantined.empty()) return "quarantined";
  const RangeModel& range = model.ranges[model.light_ranges.RangeOf(m.lux)];
  if (!range.fit) return "skipped_range";
  const Outside* outside = FirstOutside(range.fit->span, m);
  return outside ? outside->reason : "";
}

}  // namespace luxpose
