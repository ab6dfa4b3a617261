// ModelVersion as --json prints it: its proto3 JSON mapping and the fields the CLI adds
// (docs/api.md#the-clis-json): flat figures of each fit and the held-out figures,
// what each range answers, and the tested domain.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "client/answer_json.h"
#include "client/range_view.h"
#include "model/interval.h"
#include "wire/model_version.h"

namespace luxpose {
namespace {

using nlohmann::json;

std::vector<double> Doubles(const google::protobuf::RepeatedField<double>& r) {
  return {r.begin(), r.end()};
}

// A fit's figures beside its coefficients, and the span it was trained on.
json FitExtras(const v1::Fit& f) {
  json j = ProtoJson(f.figures());
  j["coef"] = ProtoJson(f.coef());
  j["dropped_features"] =
      std::vector<std::string>(f.dropped_features().begin(), f.dropped_features().end());
  j["trained_span"] = {{"lux_min", f.lux_min()},
                       {"lux_max", f.lux_max()},
                       {"measured_z_min_mm", f.measured_z_min_mm()},
                       {"measured_z_max_mm", f.measured_z_max_mm()}};
  return j;
}

// The light inside a fitted range that it does not answer, as [lo, hi] pairs (hi null:
// unbounded).
json UntestedLux(const v1::RangeModel& r) {
  json gaps = json::array();
  if (!r.has_fit()) return gaps;
  if (AnswersLuxFrom(r) > r.lux_lo()) gaps.push_back({r.lux_lo(), AnswersLuxFrom(r)});
  if (AnswersLuxTo(r) < r.lux_hi())
    gaps.push_back({AnswersLuxTo(r), NullIf(std::isinf(r.lux_hi()), r.lux_hi())});
  return gaps;
}

// What a fitted range answers: its light and measured z, the edge checks under their
// older names, and where in the image.
void PutDomain(const v1::RangeModel& r, json& j) {
  if (!r.has_fit()) return;
  j["answers_lux"] = {AnswersLuxFrom(r), AnswersLuxTo(r)};
  j["answers_z_mm"] = {AnswersZFrom(r), AnswersZTo(r)};
  if (r.has_lux_low())
    j["lux_edges"] = {{"low", ProtoJson(r.lux_low())}, {"high", ProtoJson(r.lux_high())}};
  if (r.has_z_near())
    j["z_edges"] = {{"near", ProtoJson(r.z_near())}, {"far", ProtoJson(r.z_far())}};
  const v1::Fit& f = r.fit();
  if (f.has_image_x_min())
    j["image_span"] = {{"x_over_z", {f.image_x_min(), f.image_x_max()}},
                       {"y_over_z", {f.image_y_min(), f.image_y_max()}}};
}

json RangeExtras(const v1::RangeModel& r) {
  json j = r.has_fit() ? FitExtras(r.fit()) : json::object();
  j.erase("samples");  // the range's own
  if (!r.fallback() && !r.skipped_reason().empty()) j["skipped"] = r.skipped_reason();
  if (r.has_x_fit()) j["x_fit"] = FitExtras(r.x_fit());
  if (r.has_y_fit()) j["y_fit"] = FitExtras(r.y_fit());
  j["untested_lux"] = UntestedLux(r);
  PutDomain(r, j);
  return j;
}

json CandidateExtras(const v1::Candidate& c) {
  return {{"boundaries", Doubles(c.boundaries_lux())},
          {"mae_mm", c.in_sample().mae_mm()},
          {"holdout_mae_mm", c.holdout().mae_mm()},
          {"nested_mae_mm", c.nested().mae_mm()}};
}

json MethodExtras(const v1::MethodSummary& s) {
  return {{"boundaries", Doubles(s.boundaries_lux())},
          {"nested_mae_mm", NullIf(s.nested().samples() == 0, s.nested().mae_mm())},
          {"not_compared", NullIf(s.not_compared().empty(), s.not_compared())}};
}

// The count of held-out residuals, and the half-width where the scale is 1.
json IntervalExtras(const v1::IntervalCalibration& ic) {
  const double confidence = ic.confidence() > 0 ? ic.confidence() : 0.95;
  const double half_width = IntervalHalfWidth(wire::FromProto(ic), confidence);
  return {{"holdout_residuals", ic.count()},
          {"half_width_mm", NullIf(!std::isfinite(half_width), half_width)}};
}

json LateralJson(const v1::Lateral& l) {
  json j = ProtoJson(l);
  MergeJson(j, {{"in_sample_mae_mm", NullIf(!l.corrected(), l.in_sample().mae_mm())},
                {"holdout_mae_mm", NullIf(!l.corrected(), l.holdout().mae_mm())}});
  if (l.has_interval()) MergeJson(j["interval"], IntervalExtras(l.interval()));
  return j;
}

json HoldoutExtras(const v1::Holdout& h) {
  return {{"raw_mae_mm", h.raw().mae_mm()},
          {"simple_mae_mm", h.simple().mae_mm()},
          {"ranged_mae_mm", h.ranged().mae_mm()},
          {"nested_mae_mm", h.nested().mae_mm()}};
}

// Where the version's ranges saw the marker in the image, all ranges together; null
// when none recorded it.
json ImageSpan(const v1::ModelVersion& m) {
  double u_lo = INFINITY, u_hi = -INFINITY, v_lo = INFINITY, v_hi = -INFINITY;
  for (const auto& r : m.ranges()) {
    const v1::Fit& f = r.fit();
    if (!r.has_fit() || !f.has_image_x_min()) continue;
    u_lo = std::min(u_lo, f.image_x_min()), u_hi = std::max(u_hi, f.image_x_max());
    v_lo = std::min(v_lo, f.image_y_min()), v_hi = std::max(v_hi, f.image_y_max());
  }
  if (u_lo > u_hi) return nullptr;
  return {{"x_over_z", {u_lo, u_hi}}, {"y_over_z", {v_lo, v_hi}}, {"margin", 0.005}};
}

// What the version was tested on, in one place: per fitted range what it trained on
// and what it answers, the image span, and per feature what the runs did.
json TestedDomain(const v1::ModelVersion& m, const json& feature_support) {
  json ranges = json::array();
  for (const auto& r : m.ranges()) {
    if (!r.has_fit()) continue;
    const v1::Fit& f = r.fit();
    ranges.push_back({{"index", r.index()},
                      {"trained_lux", {f.lux_min(), f.lux_max()}},
                      {"trained_z_mm", {f.measured_z_min_mm(), f.measured_z_max_mm()}},
                      {"answers_lux", {AnswersLuxFrom(r), AnswersLuxTo(r)}},
                      {"answers_z_mm", {AnswersZFrom(r), AnswersZTo(r)}},
                      {"untested_lux", UntestedLux(r)}});
  }
  return {{"ranges", ranges}, {"image", ImageSpan(m)}, {"features", feature_support}};
}

json ModelExtras(const v1::ModelVersion& m, const json& proto) {
  const v1::IntervalCalibration& ic = m.interval();
  const json interval = proto.value("interval", json::object());
  return {
      {"quarantined", NullIf(m.quarantined().empty(), m.quarantined())},
      {"tested_domain", TestedDomain(m, proto.value("feature_support", json::array()))},
      {"served", m.method()},
      {"candidates", EachJson(m.candidates(), CandidateExtras)},
      {"methods", EachJson(m.methods(), MethodExtras)},
      {"nested_mae_mm", m.holdout().nested().mae_mm()},
      {"coverage", NullIf(ic.count() == 0, ic.coverage())},
      {"coverage_by_depth", interval.value("coverage_by_depth", json::array())},
      {"coverage_by_range", interval.value("coverage_by_range", json::array())},
      {"interval", IntervalExtras(ic)},
      {"lateral", {{"x", LateralJson(m.lateral_x())}, {"y", LateralJson(m.lateral_y())}}},
      {"ranges", EachJson(m.ranges(), RangeExtras)},
      {"simple", FitExtras(m.simple())},
      {"raw_mae_mm", m.raw().mae_mm()},
      {"corrected_mae_mm", m.ranged().mae_mm()},
      {"reduction_pct", m.ranged().reduction_pct()},
      {"holdout", HoldoutExtras(m.holdout())}};
}

}  // namespace

json ToJson(const v1::ModelVersion& m) {
  json j = ProtoJson(m);
  MergeJson(j, ModelExtras(m, j));
  return j;
}

}  // namespace luxpose
