#include "model/correction.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "common/text.h"
#include "model/refusal.h"

namespace luxpose {
namespace {

// An answer is never a non-finite number: a version whose coefficients blow up on this
// measurement refuses it instead.
std::optional<Refusal> NonFinite(const Correction& c, const ModelVersion& model) {
  const std::pair<const char*, double> fields[] = {
      {"x_mm", c.x_mm},       {"y_mm", c.y_mm},       {"z_mm", c.z_mm},
      {"z_lo_mm", c.z_lo_mm}, {"z_hi_mm", c.z_hi_mm}, {"z_sd_mm", c.z_sd_mm},
      {"x_lo_mm", c.x_lo_mm}, {"x_hi_mm", c.x_hi_mm}, {"x_sd_mm", c.x_sd_mm},
      {"y_lo_mm", c.y_lo_mm}, {"y_hi_mm", c.y_hi_mm}, {"y_sd_mm", c.y_sd_mm}};
  for (const auto& [name, v] : fields) {
    if (std::isfinite(v)) continue;
    Refusal r;
    r.reason = Reason::kNonFinite;
    r.axis = name;
    r.version = model.version;
    r.range = c.range;
    return r;
  }
  return std::nullopt;
}

// What a measurement is checked against: the fitted range its lux falls into, and
// where in the image any of the version's runs saw the marker. The image span is the
// version's, not the range's: where in the image the tracker errs how is the lens's
// doing, whatever the light, and a rail's light changes stop by stop.
struct Domain {
  const RangeModel& range;
  Span image;  // x/z and y/z of every fitted range; unbounded for versions from before
};

Domain DomainFor(const ModelVersion& model, const RangeModel& range) {
  return {range, ImageSpanOf(model)};
}

const Span& Trained(const Domain& d) { return d.range.fit->span; }

// One input of the model checked against its domain.
struct Outside {
  const char* field;
  Reason reason;
  double (*value)(const Measurement&);
  double (*lo)(const Domain&);
  double (*hi)(const Domain&);
  double margin;                             // accepted beyond lo and hi
  bool (*applies)(const Domain&) = nullptr;  // null: always
};

constexpr Outside kDomainChecks[] = {
    {"lux", Reason::kOutsideLuxSpan, [](const Measurement& m) { return m.lux; },
     [](const Domain& d) { return d.range.AnswersLuxFrom(); },
     [](const Domain& d) { return d.range.AnswersLuxTo(); }, 0},
    {"z", Reason::kOutsideDepthSpan, [](const Measurement& m) { return m.z_mm; },
     [](const Domain& d) { return d.range.AnswersZFrom(); },
     [](const Domain& d) { return d.range.AnswersZTo(); }, 0},
    {"x/z", Reason::kOutsideImageSpan, Span::ImageU,
     [](const Domain& d) { return d.image.u_min; },
     [](const Domain& d) { return d.image.u_max; }, Span::kImageMargin,
     [](const Domain& d) { return d.image.ImageKnown(); }},
    {"y/z", Reason::kOutsideImageSpan, Span::ImageV,
     [](const Domain& d) { return d.image.v_min; },
     [](const Domain& d) { return d.image.v_max; }, Span::kImageMargin,
     [](const Domain& d) { return d.image.ImageKnown(); }},
    {"x", Reason::kOutsideLateralSpan, [](const Measurement& m) { return m.x_mm; },
     [](const Domain& d) { return Trained(d).x_min_mm; },
     [](const Domain& d) { return Trained(d).x_max_mm; }, Span::kLateralMarginMm,
     [](const Domain& d) { return !d.image.ImageKnown() && Trained(d).LateralKnown(); }},
    {"y", Reason::kOutsideLateralSpan, [](const Measurement& m) { return m.y_mm; },
     [](const Domain& d) { return Trained(d).y_min_mm; },
     [](const Domain& d) { return Trained(d).y_max_mm; }, Span::kLateralMarginMm,
     [](const Domain& d) { return !d.image.ImageKnown() && Trained(d).LateralKnown(); }}};

// The first input of `m` outside `d`; null when inside.
const Outside* FirstOutside(const Domain& d, const Measurement& m) {
  for (const Outside& o : kDomainChecks) {
    if (o.applies && !o.applies(d)) continue;
    const double v = o.value(m);
    if (v < o.lo(d) - o.margin || v > o.hi(d) + o.margin) return &o;
  }
  return nullptr;
}

std::string Between(double lo, double hi, int digits) {
  return ShowNumber(lo, digits) + ".." + ShowNumber(hi, digits);
}

// What `d` answers, for a refusal: "lux 45..98, measured z 230..1100 mm, ...".
std::string Describe(const Domain& d) {
  const Span& span = Trained(d);
  std::string out =
      "lux " + Between(d.range.AnswersLuxFrom(), d.range.AnswersLuxTo(), 5) +
      ", measured z " + Between(d.range.AnswersZFrom(), d.range.AnswersZTo(), 5) + " mm";
  if (d.image.ImageKnown()) {
    out += ", x/z " + Between(d.image.u_min, d.image.u_max, 3) + " and y/z " +
           Between(d.image.v_min, d.image.v_max, 3) + " (where in the image, accepted " +
           ShowNumber(Span::kImageMargin, 3) + " beyond)";
  } else if (span.LateralKnown()) {
    out += ", x " + Between(span.x_min_mm, span.x_max_mm, 5) + " mm, y " +
           Between(span.y_min_mm, span.y_max_mm, 5) + " mm (accepted " +
           ShowNumber(Span::kLateralMarginMm, 3) + " mm beyond)";
  }
  return out;
}

// The refusal naming the input of `m` outside what range `index` was tested on (`d`),
// and its domain.
Refusal OutsideSpan(const ModelVersion& model, int index, const Domain& d,
                    const Measurement& m, const Outside& outside) {
  Refusal r;
  r.reason = outside.reason;
  r.axis = outside.field;
  r.value = outside.value(m);
  r.lo = outside.lo(d) - outside.margin;
  r.hi = outside.hi(d) + outside.margin;
  r.version = model.version;
  r.range = index;
  r.range_name = model.light_ranges.Describe(index);
  r.measured = m;
  r.accepted = Describe(d);
  return r;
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
  Refusal r;
  r.version = model.version;
  if (!model.quarantined.empty()) {
    r.reason = Reason::kVersionQuarantined;
    r.detail = model.quarantined;
    return ToStatus(r);
  }
  int index = model.light_ranges.RangeOf(m.lux);
  const RangeModel& range = model.ranges[index];
  if (!range.fit) {
    r.reason = Reason::kSkippedRange;
    r.axis = "lux";
    r.value = m.lux;
    r.range = index;
    r.range_name = model.light_ranges.Describe(index);
    r.detail = range.skipped_reason;
    return ToStatus(r);
  }
  const LinearFit& fit = *range.fit;
  const Domain domain = DomainFor(model, range);
  const Outside* outside = FirstOutside(domain, m);
  if (outside && !allow_extrapolation)
    return ToStatus(OutsideSpan(model, index, domain, m, *outside));
  Correction c;
  c.z_mm = fit.coef.Apply(m);
  // A depth error scales the whole translation (the image fixes x/z and y/z): an axis
  // passed through stays on the measured ray.
  c.x_corrected = range.x_fit.has_value();
  c.y_corrected = range.y_fit.has_value();
  c.x_mm = c.x_corrected ? range.x_fit->coef.Apply(m) : m.x_mm * c.z_mm / m.z_mm;
  c.y_mm = c.y_corrected ? range.y_fit->coef.Apply(m) : m.y_mm * c.z_mm / m.z_mm;
  SetIntervals(model, m.lux, confidence, c);
  c.range = index;
  c.lux_lo = range.lux_lo;
  c.lux_hi = range.lux_hi;
  c.extrapolated = outside != nullptr;
  if (auto bad = NonFinite(c, model)) return ToStatus(*bad);
  return c;
}

}  // namespace luxpose
