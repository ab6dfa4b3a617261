#include "model/calibration_plan.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "common/text.h"

namespace luxpose {
namespace {

// What a version covers: the union of its fitted ranges' spans, x and y widened by the
// margin an answer is given (Span::kLateralMarginMm).
struct Covered {
  double x_lo = Span::kInf, x_hi = -Span::kInf, y_lo = Span::kInf, y_hi = -Span::kInf;
  double z_lo = Span::kInf, z_hi = -Span::kInf, lux_lo = Span::kInf, lux_hi = -Span::kInf;
  bool x_used = false, y_used = false;
};

Covered CoveredBy(const ModelVersion* v) {
  Covered c;
  if (v == nullptr || !v->quarantined.empty()) return c;
  for (const RangeModel& r : v->ranges) {
    if (!r.fit) continue;
    const Span& s = r.fit->span;
    c.z_lo = std::min(c.z_lo, s.z_min_mm), c.z_hi = std::max(c.z_hi, s.z_max_mm);
    c.lux_lo = std::min(c.lux_lo, s.lux_min), c.lux_hi = std::max(c.lux_hi, s.lux_max);
    const double m = Span::kLateralMarginMm;
    c.x_lo = std::min(c.x_lo, s.x_min_mm - m), c.x_hi = std::max(c.x_hi, s.x_max_mm + m);
    c.y_lo = std::min(c.y_lo, s.y_min_mm - m), c.y_hi = std::max(c.y_hi, s.y_max_mm + m);
  }
  c.x_used = v->features.Uses(FeatureSet::kXFeature);
  c.y_used = v->features.Uses(FeatureSet::kYFeature);
  return c;
}

std::string Interval(double lo, double hi, const char* unit) {
  return "[" + ShowNumber(lo, 6) + ", " + ShowNumber(hi, 6) + "] " + unit;
}

// The parts of [lo, hi] outside [c_lo, c_hi], as gaps of `what`.
void AddGaps(const char* what, const char* unit, double lo, double hi, double c_lo,
             double c_hi, std::vector<CoverageGap>& gaps) {
  const std::string tested = c_lo > c_hi
                                 ? std::string("nothing was tested")
                                 : "the runs tested " + Interval(c_lo, c_hi, unit);
  if (c_lo > c_hi) {
    gaps.push_back({what, lo, hi, tested});
    return;
  }
  if (lo < c_lo) gaps.push_back({what, lo, std::min(hi, c_lo), tested});
  if (hi > c_hi) gaps.push_back({what, std::max(lo, c_hi), hi, tested});
}

Status CheckWorkspace(const Workspace& w, double z_step) {
  const double v[] = {w.x_lo_mm, w.x_hi_mm, w.y_lo_mm, w.y_hi_mm,
                      w.z_lo_mm, w.z_hi_mm, w.lux_lo,  w.lux_hi};
  for (double x : v) {
    if (!std::isfinite(x) || std::abs(x) > kMaxPositionMm)
      return InvalidArgument("the workspace must be finite, within +-100000");
  }
  if (w.x_lo_mm > w.x_hi_mm || w.y_lo_mm > w.y_hi_mm || w.z_lo_mm >= w.z_hi_mm ||
      w.lux_lo > w.lux_hi)
    return InvalidArgument("the workspace is empty: give each as LO,HI with LO <= HI");
  if (w.z_lo_mm <= 0 || w.lux_lo < 0 || w.lux_hi > kMaxLux)
    return InvalidArgument("the workspace needs z > 0 mm and lux within 0 to 200000");
  if (!(z_step >= 1 && z_step <= 1000))
    return InvalidArgument("the rail step must lie in [1, 1000] mm");
  return Status::Ok();
}

PlannedRun RailAt(double x, double y, const Workspace& w, double step, std::string why) {
  return {x, y, w.z_lo_mm, w.z_hi_mm, step, w.lux_lo, w.lux_hi, std::move(why)};
}

size_t StopsOf(const PlannedRun& r) {
  return static_cast<size_t>(std::floor((r.z_to_mm - r.z_from_mm) / r.z_step_mm + 1e-9)) +
         1;
}

}  // namespace

Result<CalibrationPlan> PlanCalibration(const ModelVersion* version, const Workspace& w,
                                        double z_step_mm) {
  LUXPOSE_RETURN_IF_ERROR(CheckWorkspace(w, z_step_mm));
  const Covered c = CoveredBy(version);
  CalibrationPlan plan;
  AddGaps("x", "mm", w.x_lo_mm, w.x_hi_mm, c.x_lo, c.x_hi, plan.gaps);
  AddGaps("y", "mm", w.y_lo_mm, w.y_hi_mm, c.y_lo, c.y_hi, plan.gaps);
  const bool lateral = !plan.gaps.empty();
  AddGaps("z", "mm", w.z_lo_mm, w.z_hi_mm, c.z_lo, c.z_hi, plan.gaps);
  AddGaps("lux", "lux", w.lux_lo, w.lux_hi, c.lux_lo, c.lux_hi, plan.gaps);
  if (plan.gaps.empty()) return plan;
  const double xm = 0.5 * (w.x_lo_mm + w.x_hi_mm), ym = 0.5 * (w.y_lo_mm + w.y_hi_mm);
  if (lateral) {
    // The corners make the true x and y span the workspace; the centre ties them.
    for (double x : {w.x_lo_mm, w.x_hi_mm})
      for (double y : {w.y_lo_mm, w.y_hi_mm})
        plan.runs.push_back(RailAt(x, y, w, z_step_mm,
                                   "a lateral corner of the workspace: x and y spanned "
                                   "and moved beyond noise"));
    std::sort(plan.runs.begin(), plan.runs.end(), [](const auto& a, const auto& b) {
      return std::tie(a.x_mm, a.y_mm) < std::tie(b.x_mm, b.y_mm);
    });
    plan.runs.erase(std::unique(plan.runs.begin(), plan.runs.end(),
                                [](const auto& a, const auto& b) {
                                  return a.x_mm == b.x_mm && a.y_mm == b.y_mm;
                                }),
                    plan.runs.end());
  }
  const bool centre_covered =
      xm >= c.x_lo && xm <= c.x_hi && ym >= c.y_lo && ym <= c.y_hi;
  if (!lateral || !centre_covered) {
    plan.runs.push_back(RailAt(xm, ym, w, z_step_mm,
                               lateral ? "the workspace's centre, which no run tested"
                                       : "the workspace's z and light where the runs "
                                         "did not go"));
  }
  for (const PlannedRun& r : plan.runs) plan.stops += StopsOf(r);
  return plan;
}

}  // namespace luxpose
