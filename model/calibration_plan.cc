#include "model/calibration_plan.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "common/text.h"

namespace luxpose {
namespace {

// A lux gap narrower than this share of the workspace's light is not one: a lux meter
// reads within a few per cent, and a range answers a little beyond its trained light
// where its edges held (model/edge_checks.h).
constexpr double kLuxTolerance = 0.02;
// Planned light reaches this share of the workspace's light beyond each end: a rail
// whose light is set stop by stop then reaches the ends instead of approaching them.
constexpr double kLuxPadding = 0.02;

// Where in the image a workspace or a version's runs put the marker: x/z and y/z.
struct ImageBox {
  double u_lo = Span::kInf, u_hi = -Span::kInf, v_lo = Span::kInf, v_hi = -Span::kInf;
  bool empty() const { return u_lo > u_hi; }
};

// The z the tracker reads at true depth `z` at (x, y), by fitted range `r` at the middle
// of its light: its correction inverted inside the measured z it answers (corrections
// rise with z), and beyond that the tracker's bias at the nearer end carried on. A fit
// is never extrapolated: its z² term would invent depths.
double MeasuredZ(const RangeModel& r, double x, double y, double z) {
  const double lux = 0.5 * (r.fit->span.lux_min + r.fit->span.lux_max);
  auto truth = [&](double m) { return r.fit->coef.Apply({x, y, m, lux}); };
  double lo = r.AnswersZFrom(), hi = r.AnswersZTo();
  if (z <= truth(lo)) return z + lo - truth(lo);
  if (z >= truth(hi)) return z + hi - truth(hi);
  for (int k = 0; k < 50; ++k) {
    const double mid = 0.5 * (lo + hi);
    (truth(mid) < z ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Where the workspace's corners appear at its nearest and farthest depth, as the
// tracker measures them (the image span a version is checked against is measured): the
// widest over the version's fitted ranges; at the true depth without a version.
ImageBox ImageOf(const Workspace& w, const ModelVersion* v) {
  ImageBox b;
  auto add = [&](double x, double y, double m) {
    b.u_lo = std::min(b.u_lo, x / m), b.u_hi = std::max(b.u_hi, x / m);
    b.v_lo = std::min(b.v_lo, y / m), b.v_hi = std::max(b.v_hi, y / m);
  };
  for (double x : {w.x_lo_mm, w.x_hi_mm}) {
    for (double y : {w.y_lo_mm, w.y_hi_mm}) {
      for (double z : {w.z_lo_mm, w.z_hi_mm}) {
        bool any = false;
        for (const RangeModel& r : v ? v->ranges : std::vector<RangeModel>()) {
          if (!r.fit) continue;
          const double m = MeasuredZ(r, x, y, z);
          if (m > 0) add(x, y, m), any = true;
        }
        if (!any) add(x, y, z);
      }
    }
  }
  return b;
}

// What the version's runs saw, widened by the margin an answer is given; empty for a
// version from before image spans were recorded.
ImageBox ImageOf(const ModelVersion& v) {
  const Span s = ImageSpanOf(v);
  if (!s.ImageKnown()) return {};
  const double m = Span::kImageMargin;
  return {s.u_min - m, s.u_max + m, s.v_min - m, s.v_max + m};
}

std::string Interval(double lo, double hi, const char* unit, int digits = 6) {
  return "[" + ShowNumber(lo, digits) + ", " + ShowNumber(hi, digits) + "]" + unit;
}

// The parts of [lo, hi] outside [c_lo, c_hi] wider than `tolerance`, as gaps of `what`.
void AddGaps(const std::string& what, double lo, double hi, double c_lo, double c_hi,
             double tolerance, const std::string& tested,
             std::vector<CoverageGap>& gaps) {
  if (c_lo > c_hi) {
    gaps.push_back({what, lo, hi, tested});
    return;
  }
  if (c_lo - lo > tolerance) gaps.push_back({what, lo, std::min(hi, c_lo), tested});
  if (hi - c_hi > tolerance) gaps.push_back({what, std::max(lo, c_hi), hi, tested});
}

void AddImageGaps(const Workspace& w, const ModelVersion* v,
                  std::vector<CoverageGap>& gaps) {
  const ImageBox want = ImageOf(w, v);
  const ImageBox got = v ? ImageOf(*v) : ImageBox{};
  const std::string where = " (the workspace's x " +
                            Interval(w.x_lo_mm, w.x_hi_mm, " mm") + " and y " +
                            Interval(w.y_lo_mm, w.y_hi_mm, " mm") + " seen at z " +
                            Interval(w.z_lo_mm, w.z_hi_mm, " mm") + ")";
  auto tested = [&](double lo, double hi) {
    return got.empty() ? "no run saw the marker there" + where
                       : "the runs saw the marker at " + Interval(lo, hi, "", 3) + where;
  };
  AddGaps("x/z", want.u_lo, want.u_hi, got.u_lo, got.u_hi, 0, tested(got.u_lo, got.u_hi),
          gaps);
  AddGaps("y/z", want.v_lo, want.v_hi, got.v_lo, got.v_hi, 0, tested(got.v_lo, got.v_hi),
          gaps);
}

// The true z a fitted range answers: the measured z it answers, corrected by its fit
// on the optical axis at the middle of its light.
std::pair<double, double> TrueZSpan(const RangeModel& r) {
  const Span& s = r.fit->span;
  const double lux = 0.5 * (s.lux_min + s.lux_max);
  return {r.fit->coef.Apply({0, 0, r.AnswersZFrom(), lux}),
          r.fit->coef.Apply({0, 0, r.AnswersZTo(), lux})};
}

// The light of the workspace inside range `r`, [lo, hi]; empty when none.
std::pair<double, double> LightIn(const Workspace& w, const RangeModel& r) {
  return {std::max(w.lux_lo, r.lux_lo), std::min(w.lux_hi, r.lux_hi)};
}

// The gaps of one light range: its share of the workspace's light it does not answer,
// and the depth it was not trained on.
void AddRangeGaps(const Workspace& w, const ModelVersion& v, const RangeModel& r,
                  double z_step, std::vector<CoverageGap>& gaps) {
  const auto [lux_lo, lux_hi] = LightIn(w, r);
  if (lux_lo > lux_hi || (lux_lo == lux_hi && lux_hi == r.lux_hi)) return;
  const std::string name = "light range " + v.light_ranges.Describe(r.index);
  if (!r.fit) {
    gaps.push_back(
        {"lux", lux_lo, lux_hi, name + " was not fitted: " + r.skipped_reason});
    return;
  }
  const double tol = kLuxTolerance * (w.lux_hi - w.lux_lo);
  AddGaps("lux", lux_lo, lux_hi, r.AnswersLuxFrom(), r.AnswersLuxTo(), tol,
          name + " answers " + Interval(r.AnswersLuxFrom(), r.AnswersLuxTo(), " lux", 5),
          gaps);
  const auto [z_lo, z_hi] = TrueZSpan(r);
  // Depth within half a rail step of the range's stops is not a gap: a planned rail
  // could not close less.
  AddGaps("z", w.z_lo_mm, w.z_hi_mm, z_lo, z_hi, 0.5 * z_step,
          name + " answers true z of about " + Interval(z_lo, z_hi, " mm", 5), gaps);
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

size_t StopsOf(const PlannedRun& r) {
  return static_cast<size_t>(std::floor((r.z_to_mm - r.z_from_mm) / r.z_step_mm + 1e-9)) +
         1;
}

// A rail at (x, y) over the workspace's depth, under light [lux_lo, lux_hi] padded.
PlannedRun RailAt(double x, double y, const Workspace& w, double step, double lux_lo,
                  double lux_hi, std::string why) {
  const double pad = kLuxPadding * (w.lux_hi - w.lux_lo);
  return {x,
          y,
          w.z_lo_mm,
          w.z_hi_mm,
          step,
          std::max(0.0, lux_lo - pad),
          lux_hi + pad,
          std::move(why)};
}

// Rails at the workspace's lateral corners: the marker then reaches every corner of the
// image the workspace does, and x and y move well beyond noise.
void AddCornerRails(const Workspace& w, double step, std::vector<PlannedRun>& runs) {
  for (double x : {w.x_lo_mm, w.x_hi_mm})
    for (double y : {w.y_lo_mm, w.y_hi_mm})
      runs.push_back(RailAt(x, y, w, step, w.lux_lo, w.lux_hi,
                            "a lateral corner of the workspace: the marker reaches that "
                            "corner of the image at every depth"));
  std::sort(runs.begin(), runs.end(), [](const auto& a, const auto& b) {
    return std::tie(a.x_mm, a.y_mm) < std::tie(b.x_mm, b.y_mm);
  });
  runs.erase(std::unique(runs.begin(), runs.end(),
                         [](const auto& a, const auto& b) {
                           return a.x_mm == b.x_mm && a.y_mm == b.y_mm;
                         }),
             runs.end());
}

// A rail at the workspace's centre under one light range's share of its light, for
// each range with a gap in depth or light.
void AddRangeRails(const Workspace& w, const ModelVersion* v,
                   const std::vector<CoverageGap>& gaps, double step,
                   std::vector<PlannedRun>& runs) {
  const double xm = 0.5 * (w.x_lo_mm + w.x_hi_mm), ym = 0.5 * (w.y_lo_mm + w.y_hi_mm);
  if (v == nullptr) {
    runs.push_back(RailAt(xm, ym, w, step, w.lux_lo, w.lux_hi,
                          "the workspace's centre over its whole depth and light"));
    return;
  }
  for (const RangeModel& r : v->ranges) {
    const std::string name = "light range " + v->light_ranges.Describe(r.index);
    const bool gap = std::any_of(gaps.begin(), gaps.end(), [&](const CoverageGap& g) {
      return (g.what == "z" || g.what == "lux") && g.why.rfind(name, 0) == 0;
    });
    if (!gap) continue;
    const auto [lo, hi] = LightIn(w, r);
    runs.push_back(RailAt(xm, ym, w, step, lo, std::min(hi, w.lux_hi),
                          "the workspace's centre under " + name +
                              "'s light, where its depth or light was not tested"));
  }
}

}  // namespace

Result<CalibrationPlan> PlanCalibration(const ModelVersion* version, const Workspace& w,
                                        double z_step_mm) {
  LUXPOSE_RETURN_IF_ERROR(CheckWorkspace(w, z_step_mm));
  if (version != nullptr && !version->quarantined.empty()) version = nullptr;
  CalibrationPlan plan;
  AddImageGaps(w, version, plan.gaps);
  const bool lateral = !plan.gaps.empty();
  if (version != nullptr) {
    for (const RangeModel& r : version->ranges)
      AddRangeGaps(w, *version, r, z_step_mm, plan.gaps);
  } else {
    plan.gaps.push_back({"z", w.z_lo_mm, w.z_hi_mm, "nothing was tested"});
    plan.gaps.push_back({"lux", w.lux_lo, w.lux_hi, "nothing was tested"});
  }
  if (plan.gaps.empty()) return plan;
  if (lateral) AddCornerRails(w, z_step_mm, plan.runs);
  const bool depth_or_light =
      std::any_of(plan.gaps.begin(), plan.gaps.end(),
                  [](const CoverageGap& g) { return g.what == "z" || g.what == "lux"; });
  if (depth_or_light) AddRangeRails(w, version, plan.gaps, z_step_mm, plan.runs);
  for (const PlannedRun& r : plan.runs) plan.stops += StopsOf(r);
  return plan;
}

}  // namespace luxpose
