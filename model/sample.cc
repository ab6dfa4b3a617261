#include "model/sample.h"

#include <cmath>
#include <sstream>

#include "common/text.h"
#include "model/refusal.h"

namespace luxpose {
namespace {

std::optional<FieldError> CheckFinite(const char* field, double v) {
  if (std::isfinite(v)) return std::nullopt;
  return FieldError{field, ShowNumber(v) + " is not a finite number"};
}

// A coordinate within the physical limits.
std::optional<FieldError> CheckPosition(const char* field, double v) {
  if (auto e = CheckFinite(field, v)) return e;
  if (std::abs(v) <= kMaxPositionMm) return std::nullopt;
  return FieldError{field, ShowNumber(v) +
                               " mm is beyond the physical limits; accepted: -" +
                               ShowNumber(kMaxPositionMm) + " to " +
                               ShowNumber(kMaxPositionMm) + " mm"};
}

std::optional<FieldError> CheckPositive(const char* field, double v) {
  if (auto e = CheckFinite(field, v)) return e;
  if (v <= 0) {
    return FieldError{
        field, ShowNumber(v) + " is not positive; accepted: a finite distance > 0 mm"};
  }
  return CheckPosition(field, v);
}

std::optional<FieldError> CheckLux(double lux) {
  if (auto e = CheckFinite("lux", lux)) return e;
  if (lux < 0) {
    return FieldError{"lux", ShowNumber(lux) + " is negative; accepted: finite lux >= 0"};
  }
  if (lux <= kMaxLux) return std::nullopt;
  return FieldError{"lux",
                    ShowNumber(lux) + " is beyond the physical limits; accepted: 0 to " +
                        ShowNumber(kMaxLux) + " lux (direct sunlight is about 100000)"};
}

}  // namespace

std::string SampleLabel(size_t row, const std::string& source) {
  std::string label = "sample " + std::to_string(row);
  return source.empty() ? label : label + " (" + source + ")";
}

std::optional<FieldError> CheckMeasurement(const Measurement& m) {
  // The common case in one pass of compares (NaN fails every one); the field by field
  // checks below only find what is wrong.
  if (std::abs(m.x_mm) <= kMaxPositionMm && std::abs(m.y_mm) <= kMaxPositionMm &&
      m.z_mm > 0 && m.z_mm <= kMaxPositionMm && m.lux >= 0 && m.lux <= kMaxLux) {
    return std::nullopt;
  }
  if (auto e = CheckPosition("x_mm", m.x_mm)) return e;
  if (auto e = CheckPosition("y_mm", m.y_mm)) return e;
  if (auto e = CheckPositive("z_mm", m.z_mm)) return e;
  return CheckLux(m.lux);
}

std::optional<FieldError> CheckSample(const Sample& s) {
  if (auto e = CheckMeasurement(s.measured)) {
    e->field = "measured_" + e->field;
    if (e->field == "measured_lux") e->field = "lux";
    return e;
  }
  if (auto e = CheckPosition("true_x_mm", s.true_x_mm)) return e;
  if (auto e = CheckPosition("true_y_mm", s.true_y_mm)) return e;
  if (auto e = CheckPositive("true_z_mm", s.true_z_mm)) return e;
  if (s.stop && *s.stop < 0) {
    return FieldError{"stop", std::to_string(*s.stop) + " is negative; accepted: >= 0"};
  }
  return std::nullopt;
}

Status ValidateMeasurement(const Measurement& m) {
  auto e = CheckMeasurement(m);
  if (!e) return Status::Ok();
  Refusal r;
  r.reason = Reason::kInvalidMeasurement;
  r.axis = e->field;
  r.detail = e->reason;
  return ToStatus(r);
}

}  // namespace luxpose
