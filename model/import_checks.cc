#include "model/import_checks.h"

#include <cmath>
#include <string>

namespace luxpose {
namespace {

// One fit of an imported version; `what` names it in the message.
Status CheckFit(const LinearFit& f, const std::string& what) {
  const Coefficients& c = f.coef;
  for (double v : {c.intercept, c.x, c.y, c.z, c.lux, f.span.lux_min, f.span.lux_max,
                   f.span.z_min_mm, f.span.z_max_mm}) {
    if (!std::isfinite(v))
      return InvalidArgument(what + ": coefficients and spans must be finite");
  }
  const Span& s = f.span;
  const bool unknown = s.x_min_mm == -Span::kInf && s.x_max_mm == Span::kInf &&
                       s.y_min_mm == -Span::kInf && s.y_max_mm == Span::kInf;
  const bool finite = std::isfinite(s.x_min_mm) && std::isfinite(s.x_max_mm) &&
                      std::isfinite(s.y_min_mm) && std::isfinite(s.y_max_mm);
  if (!unknown && !finite) {
    return InvalidArgument(what +
                           ": the x and y span must be four finite numbers or unset");
  }
  if (f.span.lux_min > f.span.lux_max || f.span.z_min_mm > f.span.z_max_mm ||
      f.span.x_min_mm > f.span.x_max_mm || f.span.y_min_mm > f.span.y_max_mm) {
    return InvalidArgument(what + ": its trained span is empty (min above max)");
  }
  return Status::Ok();
}

}  // namespace

Status ValidateImported(const ModelVersion& m) {
  if (m.ranges.size() != m.light_ranges.count()) {
    return InvalidArgument("model has " + std::to_string(m.ranges.size()) +
                           " range models for " + std::to_string(m.light_ranges.count()) +
                           " light ranges");
  }
  bool any = false;
  for (size_t i = 0; i < m.ranges.size(); ++i) {
    const RangeModel& r = m.ranges[i];
    if (!r.fit) continue;
    any = true;
    LUXPOSE_RETURN_IF_ERROR(
        CheckFit(*r.fit, "range " + m.light_ranges.Describe(static_cast<int>(i))));
  }
  if (!any) return InvalidArgument("model has no fitted light range");
  return CheckFit(m.simple, "simple model");
}

}  // namespace luxpose
