#include "model/sample.h"

#include <cmath>
#include <sstream>

namespace luxpose {
namespace {

std::string Show(double v) {
  std::ostringstream out;
  out.precision(10);
  out << v;
  return out.str();
}

std::optional<FieldError> CheckFinite(const char* field, double v) {
  if (std::isfinite(v)) return std::nullopt;
  return FieldError{field, Show(v) + " is not a finite number"};
}

std::optional<FieldError> CheckPositive(const char* field, double v) {
  if (auto e = CheckFinite(field, v)) return e;
  if (v > 0) return std::nullopt;
  return FieldError{field,
                    Show(v) + " is not positive; accepted: a finite distance > 0 mm"};
}

}  // namespace

std::optional<FieldError> CheckMeasurement(const Measurement& m) {
  if (auto e = CheckFinite("x_mm", m.x_mm)) return e;
  if (auto e = CheckFinite("y_mm", m.y_mm)) return e;
  if (auto e = CheckPositive("z_mm", m.z_mm)) return e;
  if (auto e = CheckFinite("lux", m.lux)) return e;
  if (m.lux < 0) {
    return FieldError{"lux", Show(m.lux) + " is negative; accepted: finite lux >= 0"};
  }
  return std::nullopt;
}

std::optional<FieldError> CheckSample(const Sample& s) {
  if (auto e = CheckMeasurement(s.measured)) {
    e->field = "measured_" + e->field;
    if (e->field == "measured_lux") e->field = "lux";
    return e;
  }
  if (auto e = CheckFinite("true_x_mm", s.true_x_mm)) return e;
  if (auto e = CheckFinite("true_y_mm", s.true_y_mm)) return e;
  if (auto e = CheckPositive("true_z_mm", s.true_z_mm)) return e;
  if (s.stop && *s.stop < 0) {
    return FieldError{"stop", std::to_string(*s.stop) + " is negative; accepted: >= 0"};
  }
  return std::nullopt;
}

Status ValidateMeasurement(const Measurement& m) {
  auto e = CheckMeasurement(m);
  if (!e) return Status::Ok();
  return InvalidArgument("measurement " + e->field + ": " + e->reason);
}

}  // namespace luxpose
