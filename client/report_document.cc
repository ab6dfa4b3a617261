#include "client/report_document.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "client/proto_json.h"
#include "client/range_view.h"
#include "model/interval.h"
#include "model/light_ranges.h"
#include "model/regression.h"
#include "wire/interval.h"

namespace luxpose {
namespace {

using nlohmann::json;

json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json Row(const std::string& name, const v1::Figures& in_sample,
         const v1::Figures& holdout, const v1::Figures& nested) {
  return {{"model", name},
          {"samples", in_sample.samples()},
          {"mae_mm", Number(in_sample.mae_mm())},
          {"rmse_mm", Number(in_sample.rmse_mm())},
          {"r2", Number(in_sample.r2())},
          {"holdout_mae_mm", Number(holdout.mae_mm())},
          {"nested_mae_mm", Number(nested.mae_mm())}};
}

template <typename Repeated>
std::vector<std::string> Strings(const Repeated& r) {
  return {r.begin(), r.end()};
}
template <typename Repeated>
std::vector<double> Doubles(const Repeated& r) {
  return {r.begin(), r.end()};
}

json Groups(const google::protobuf::RepeatedPtrField<v1::CoverageGroup>& groups) {
  json out = json::array();
  for (const auto& g : groups) {
    out.push_back({{"label", g.label()},
                   {"lo", Number(g.lo())},
                   {"hi", Number(g.hi())},
                   {"count", g.count()},
                   {"coverage", g.count() > 0 ? json(g.coverage()) : json(nullptr)},
                   {"mean_half_width_mm", Number(g.mean_half_width_mm())}});
  }
  return out;
}

// The served interval: its scale, coverage overall and by depth third, and every scale
// that was judged.
json IntervalDocument(const v1::IntervalCalibration& ic) {
  json scales = json::array();
  for (const auto& c : ic.scale_candidates()) {
    scales.push_back({{"kind", c.kind()},
                      {"coverage", c.coverage()},
                      {"mean_half_width_mm", Number(c.mean_half_width_mm())},
                      {"mean_interval_score_mm", Number(c.mean_interval_score_mm())},
                      {"coverage_by_depth", Groups(c.coverage_by_depth())},
                      {"valid", c.valid()},
                      {"chosen", c.chosen()}});
  }
  const double confidence = ic.confidence() > 0 ? ic.confidence() : 0.95;
  return {{"confidence", ic.confidence()},
          {"scale", ic.scale().kind().empty() ? "constant" : ic.scale().kind()},
          {"half_width_mm", Number(IntervalHalfWidth(wire::FromProto(ic), confidence))},
          {"coverage", ic.count() > 0 ? json(ic.coverage()) : json(nullptr)},
          {"holdout_samples", ic.count()},
          {"required_coverage", ic.required_coverage()},
          {"coverage_by_depth", Groups(ic.coverage_by_depth())},
          {"coverage_by_range", Groups(ic.coverage_by_range())},
          {"scale_candidates", scales}};
}

json Point(const v1::Point3& p) { return {p.x_mm(), p.y_mm(), p.z_mm()}; }

// The extrinsics in force with each pair's residual; the axis and translation as
// [x, y, z].
json ExtrinsicsDocument(const v1::ReportResponse& report) {
  const v1::ExtrinsicsResponse& r = report.extrinsics();
  if (!r.has_extrinsics()) return nullptr;
  return ProtoJsonWith(r.extrinsics(),
                       {{"axis", Point(r.extrinsics().axis())},
                        {"translation_mm", Point(r.extrinsics().translation())},
                        {"residuals_mm", ProtoJson(r)["residuals_mm"]}});
}

// What each fitted range answers: its light and measured z (widened where its edges
// held), and where in the image its stops saw the marker (x/z, y/z: `tested`, and
// `accepted` with the margin); a measurement outside every box is refused.
json DomainsDocument(const v1::ModelVersion& m) {
  json out = json::array();
  for (const auto& r : m.ranges()) {
    if (!r.has_fit()) continue;
    json d = {{"range", r.index()},
              {"lux", {AnswersLuxFrom(r), AnswersLuxTo(r)}},
              {"z_mm", {AnswersZFrom(r), AnswersZTo(r)}},
              {"image", nullptr}};
    const v1::Fit& s = r.fit();
    if (s.has_image_x_min()) {
      const double e = Span::kImageMargin;
      d["image"] = {
          {"tested",
           {s.image_x_min(), s.image_x_max(), s.image_y_min(), s.image_y_max()}},
          {"accepted",
           {s.image_x_min() - e, s.image_x_max() + e, s.image_y_min() - e,
            s.image_y_max() + e}}};
    }
    out.push_back(d);
  }
  return out;
}

std::string Sig(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// The report's first line: what the version answers (light, depth, where in the
// image, over its fitted ranges together) and how well (nested MAE, coverage).
std::string Verdict(const v1::ModelVersion& m) {
  double lux_lo = INFINITY, lux_hi = -INFINITY, z_lo = INFINITY, z_hi = -INFINITY;
  double u_lo = INFINITY, u_hi = -INFINITY, v_lo = INFINITY, v_hi = -INFINITY;
  int fitted = 0;
  for (const auto& r : m.ranges()) {
    if (!r.has_fit()) continue;
    ++fitted;
    lux_lo = std::min(lux_lo, AnswersLuxFrom(r)),
    lux_hi = std::max(lux_hi, AnswersLuxTo(r));
    z_lo = std::min(z_lo, AnswersZFrom(r)), z_hi = std::max(z_hi, AnswersZTo(r));
    const v1::Fit& s = r.fit();
    if (!s.has_image_x_min()) continue;
    u_lo = std::min(u_lo, s.image_x_min()), u_hi = std::max(u_hi, s.image_x_max());
    v_lo = std::min(v_lo, s.image_y_min()), v_hi = std::max(v_hi, s.image_y_max());
  }
  if (fitted == 0)
    return "Version " + std::to_string(m.version()) +
           " answers nothing: no light range was fitted.";
  std::string out = "Version " + std::to_string(m.version()) + " answers " + Sig(lux_lo) +
                    "–" + Sig(lux_hi) + " lux at measured depths " + Sig(z_lo) + "–" +
                    Sig(z_hi) + " mm";
  if (fitted > 1)
    out += " (in " + std::to_string(fitted) + " light ranges, each its own box)";
  out += std::isfinite(u_lo) ? ", where the marker is seen at x/z " + Sig(u_lo) + " to " +
                                   Sig(u_hi) + " and y/z " + Sig(v_lo) + " to " +
                                   Sig(v_hi) + " (elsewhere in the image it refuses)"
                             : ", anywhere in the image (a version without image spans)";
  out += "; off by " + Sig(m.holdout().nested().mae_mm()) +
         " mm on average on positions it was not trained on (nested held-out MAE; raw "
         "tracker " +
         Sig(m.raw().mae_mm()) + " mm)";
  const v1::IntervalCalibration& ic = m.interval();
  if (ic.count() > 0)
    out += ", " + Sig(100 * ic.coverage()) + "% of them within their " +
           Sig(100 * ic.confidence()) + "% interval";
  return out + ".";
}

}  // namespace

json ReportDocument(const v1::ReportResponse& report) {
  const v1::ModelVersion& m = report.model();
  const v1::Holdout& h = m.holdout();
  json figures = json::array();
  figures.push_back(Row("raw tracker", m.raw(), h.raw(), h.raw()));
  figures.push_back(
      Row("published simple", m.simple().figures(), h.simple(), h.simple()));
  for (const auto& c : m.candidates()) {
    if (c.method() == "fixed" && c.features_size() == 4) {
      figures.push_back(Row("per-range " + FormatBoundaries(Doubles(c.boundaries_lux())),
                            c.in_sample(), c.holdout(), c.nested()));
    }
  }
  figures.push_back(Row("served: " + m.method(), m.ranged(), h.ranged(), h.nested()));

  json candidates = json::array();
  for (const auto& c : m.candidates()) {
    candidates.push_back({{"method", c.method()},
                          {"boundaries_lux", Doubles(c.boundaries_lux())},
                          {"features", Strings(c.features())},
                          {"mae_mm", Number(c.in_sample().mae_mm())},
                          {"holdout_mae_mm", Number(c.holdout().mae_mm())},
                          {"nested_mae_mm", Number(c.nested().mae_mm())},
                          {"stops", c.stops()},
                          {"served", c.served()}});
  }
  json methods = json::array();
  for (const auto& ms : m.methods()) {
    methods.push_back({{"method", ms.method()},
                       {"nested_mae_mm", Number(ms.nested().mae_mm())},
                       {"stops", ms.stops()},
                       {"not_compared", ms.not_compared()}});
  }
  json samples = json::array();
  for (const auto& s : report.samples()) {
    samples.push_back({{"stop", s.has_stop() ? json(s.stop()) : json(nullptr)},
                       {"lux", s.lux()},
                       {"true_z_mm", s.true_z_mm()},
                       {"raw_z_mm", s.raw_z_mm()},
                       {"raw_x_mm", s.raw_x_mm()},
                       {"raw_y_mm", s.raw_y_mm()},
                       {"simple_z_mm", Number(s.simple_z_mm())},
                       {"simple_holdout_z_mm", Number(s.simple_holdout_z_mm())},
                       {"ranged_z_mm", Number(s.ranged_z_mm())},
                       {"ranged_holdout_z_mm", Number(s.ranged_holdout_z_mm())},
                       {"ranged_range", s.ranged_range()},
                       {"served_holdout_z_mm", Number(s.served_holdout_z_mm())},
                       {"served_range", s.served_range()},
                       {"z_lo_mm", Number(s.z_lo_mm())},
                       {"z_hi_mm", Number(s.z_hi_mm())}});
  }
  json verifications = json::array();
  for (const auto& v : report.verifications()) {
    verifications.push_back(
        {{"at_unix", static_cast<double>(v.measured_at_us()) / 1e6},
         {"version", v.version()},
         {"alias", v.alias()},
         {"z_error_mm", v.answered() ? Number(v.z_error_mm()) : json(nullptr)},
         {"covered", v.has_interval() ? json(v.covered()) : json(nullptr)}});
  }
  const v1::IntervalCalibration& ic = m.interval();
  return {{"camera_id", m.camera_id()},
          {"verdict", Verdict(m)},
          {"domains", DomainsDocument(m)},
          {"version", m.version()},
          {"trained_at_unix", m.trained_at_unix()},
          {"server_build", m.server_build()},
          {"sample_count", m.sample_count()},
          {"run_ids", std::vector<int64_t>(m.run_ids().begin(), m.run_ids().end())},
          {"served",
           {{"method", m.method()},
            {"boundaries_lux", Doubles(m.boundaries_lux())},
            {"features", Strings(m.features())}}},
          {"fixed_boundaries_lux", Doubles(report.fixed_boundaries_lux())},
          {"interval", IntervalDocument(ic)},
          {"methods", methods},
          {"lateral", {{"x", m.lateral_x().note()}, {"y", m.lateral_y().note()}}},
          {"figures", figures},
          {"candidates", candidates},
          {"samples", samples},
          {"verifications", verifications},
          {"extrinsics", ExtrinsicsDocument(report)}};
}

}  // namespace luxpose
