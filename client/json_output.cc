#include "client/json_output.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>

#include "client/range_view.h"
#include "model/interval.h"
#include "wire/camera.h"
#include "wire/model_version.h"

namespace luxpose {
namespace {

using nlohmann::json;

// JSON has no infinity or NaN: both print as null.
json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json FiguresJson(const v1::Figures& f) {
  return {{"samples", f.samples()},
          {"r2", Number(f.r2())},
          {"mae_mm", f.mae_mm()},
          {"rmse_mm", f.rmse_mm()},
          {"reduction_pct", f.reduction_pct()}};
}

json FitJson(const v1::Fit& f) {
  json j = FiguresJson(f.figures());
  j["coef"] = {{"intercept", f.coef().intercept()},
               {"x", f.coef().x()},
               {"y", f.coef().y()},
               {"z", f.coef().z()},
               {"lux", f.coef().lux()},
               {"z2", f.coef().z2()},
               {"lux_z", f.coef().lux_z()}};
  j["dropped_features"] = json(
      std::vector<std::string>(f.dropped_features().begin(), f.dropped_features().end()));
  j["trained_span"] = {{"lux_min", f.lux_min()},
                       {"lux_max", f.lux_max()},
                       {"measured_z_min_mm", f.measured_z_min_mm()},
                       {"measured_z_max_mm", f.measured_z_max_mm()}};
  return j;
}

template <typename Repeated>
std::vector<std::string> Strings(const Repeated& r) {
  return {r.begin(), r.end()};
}
template <typename Repeated>
std::vector<double> Doubles(const Repeated& r) {
  return {r.begin(), r.end()};
}

json IntervalJson(const v1::IntervalCalibration& ic);

json LateralJson(const v1::Lateral& l) {
  return {
      {"corrected", l.corrected()},
      {"note", l.note()},
      {"in_sample_mae_mm", l.corrected() ? json(l.in_sample().mae_mm()) : json(nullptr)},
      {"holdout_mae_mm", l.corrected() ? json(l.holdout().mae_mm()) : json(nullptr)},
      {"interval",
       l.interval().count() > 0 ? IntervalJson(l.interval()) : json(nullptr)}};
}

// The interval half-width at `confidence` from the stored residuals, as the server
// computes it; null when there are too few.
json HalfWidth(const v1::IntervalCalibration& ic, double confidence) {
  return Number(IntervalHalfWidth(wire::FromProto(ic), confidence));
}

}  // namespace

json ToJson(const v1::Camera& c) {
  json j = {{"id", c.id()},
            {"cell_id", c.cell_id()},
            {"description", c.description()},
            {"boundaries_lux",
             std::vector<double>(c.boundaries_lux().begin(), c.boundaries_lux().end())},
            {"min_samples_per_range", c.min_samples_per_range()},
            {"created_at_unix", c.created_at_unix()},
            {"serving_version", c.serving_version()},
            {"aliases", json(std::map<std::string, int64_t>(c.aliases().begin(),
                                                            c.aliases().end()))}};
  if (c.has_intrinsics()) {
    const auto& i = c.intrinsics();
    const std::array<double, 5> legacy = wire::LegacyTerms(i);
    j["intrinsics"] = {{"fx", i.fx()},       {"fy", i.fy()},        {"cx", i.cx()},
                       {"cy", i.cy()},       {"k1", legacy[0]},     {"k2", legacy[1]},
                       {"p1", legacy[2]},    {"p2", legacy[3]},     {"k3", legacy[4]},
                       {"width", i.width()}, {"height", i.height()}};
    j["intrinsics"]["distortion"] =
        std::vector<double>(i.distortion().begin(), i.distortion().end());
    j["intrinsics"]["distortion_model"] =
        i.distortion_model() == v1::DISTORTION_MODEL_FISHEYE ? "fisheye"
                                                             : "radial_tangential";
    j["marker"] = {{"dictionary", c.marker().dictionary()},
                   {"marker_ids", std::vector<int>(c.marker().marker_ids().begin(),
                                                   c.marker().marker_ids().end())},
                   {"side_mm", c.marker().side_mm()}};
  }
  return j;
}

json ToJson(const v1::Run& r) {
  return {{"id", r.id()},
          {"camera_id", r.camera_id()},
          {"note", r.note()},
          {"source_file", r.source_file()},
          {"idempotency_key", r.idempotency_key()},
          {"created_at_unix", r.created_at_unix()},
          {"samples", r.samples()},
          {"lux_min", r.lux_min()},
          {"lux_max", r.lux_max()},
          {"measured_z_min_mm", r.measured_z_min_mm()},
          {"measured_z_max_mm", r.measured_z_max_mm()}};
}

namespace {

// Each light range's fit, or why it was skipped.
// The light inside a fitted range that it does not answer (neither trained on nor
// reached by a held edge), as [lo, hi] pairs (hi null: unbounded): answers there are
// refused unless extrapolation is allowed.
json UntestedLux(const v1::RangeModel& r) {
  json gaps = json::array();
  if (!r.has_fit()) return gaps;
  if (AnswersLuxFrom(r) > r.lux_lo()) gaps.push_back({r.lux_lo(), AnswersLuxFrom(r)});
  if (AnswersLuxTo(r) < r.lux_hi()) gaps.push_back({AnswersLuxTo(r), Number(r.lux_hi())});
  return gaps;
}

json EdgeJson(const v1::EdgeCheck& e) {
  return {{"held_out", e.held_out()},
          {"covered", e.covered()},
          {"tested", e.tested()},
          {"passed", e.passed()},
          {"reach", e.reach()}};
}

// What a fitted range answers: its light and measured z (with the edge checks that
// widened them) and where in the image.
void PutDomain(const v1::RangeModel& r, json& j) {
  if (!r.has_fit()) return;
  j["answers_lux"] = {AnswersLuxFrom(r), AnswersLuxTo(r)};
  j["answers_z_mm"] = {AnswersZFrom(r), AnswersZTo(r)};
  if (r.has_lux_low())
    j["lux_edges"] = {{"low", EdgeJson(r.lux_low())}, {"high", EdgeJson(r.lux_high())}};
  if (r.has_z_near())
    j["z_edges"] = {{"near", EdgeJson(r.z_near())}, {"far", EdgeJson(r.z_far())}};
  const v1::Fit& f = r.fit();
  if (f.has_image_x_min())
    j["image_span"] = {{"x_over_z", {f.image_x_min(), f.image_x_max()}},
                       {"y_over_z", {f.image_y_min(), f.image_y_max()}}};
}

json RangesJson(const v1::ModelVersion& m) {
  json ranges = json::array();
  for (const auto& r : m.ranges()) {
    json j = r.has_fit() ? FitJson(r.fit()) : json::object();
    j["index"] = r.index();
    j["lux_lo"] = Number(r.lux_lo());
    j["lux_hi"] = Number(r.lux_hi());
    j["samples"] = r.samples();
    if (r.fallback()) {
      j["fallback"] = r.skipped_reason();
    } else if (!r.skipped_reason().empty()) {
      j["skipped"] = r.skipped_reason();
    }
    if (r.has_x_fit()) j["x_fit"] = FitJson(r.x_fit());
    if (r.has_y_fit()) j["y_fit"] = FitJson(r.y_fit());
    j["untested_lux"] = UntestedLux(r);
    PutDomain(r, j);
    ranges.push_back(std::move(j));
  }
  return ranges;
}

json CandidatesJson(const v1::ModelVersion& m) {
  json candidates = json::array();
  for (const auto& c : m.candidates()) {
    candidates.push_back({{"method", c.method()},
                          {"boundaries", Doubles(c.boundaries_lux())},
                          {"features", Strings(c.features())},
                          {"mae_mm", c.in_sample().mae_mm()},
                          {"holdout_mae_mm", c.holdout().mae_mm()},
                          {"nested_mae_mm", c.nested().mae_mm()},
                          {"chosen", c.chosen()},
                          {"served", c.served()},
                          {"stops", c.stops()},
                          {"shrink", c.shrink()}});
  }
  return candidates;
}

json MethodsJson(const v1::ModelVersion& m) {
  json methods = json::array();
  for (const auto& s : m.methods()) {
    methods.push_back(
        {{"method", s.method()},
         {"features", Strings(s.features())},
         {"boundaries", Doubles(s.boundaries_lux())},
         {"nested_mae_mm",
          s.nested().samples() > 0 ? json(s.nested().mae_mm()) : json(nullptr)},
         {"stops", s.stops()},
         {"not_compared",
          s.not_compared().empty() ? json(nullptr) : json(s.not_compared())}});
  }
  return methods;
}

}  // namespace

namespace {

json CoverageJson(const google::protobuf::RepeatedPtrField<v1::CoverageGroup>& groups) {
  json out = json::array();
  for (const v1::CoverageGroup& g : groups) {
    out.push_back({{"label", g.label()},
                   {"lo", g.lo()},
                   {"hi", std::isfinite(g.hi()) ? json(g.hi()) : json(nullptr)},
                   {"count", g.count()},
                   {"coverage", g.count() > 0 ? json(g.coverage()) : json(nullptr)},
                   {"mean_half_width_mm", g.mean_half_width_mm()}});
  }
  return out;
}

json ScalesJson(const v1::IntervalCalibration& ic) {
  json out = json::array();
  for (const v1::ScaleCandidate& c : ic.scale_candidates()) {
    out.push_back({{"kind", c.kind()},
                   {"coverage", c.coverage()},
                   {"mean_half_width_mm", Number(c.mean_half_width_mm())},
                   {"mean_interval_score_mm", Number(c.mean_interval_score_mm())},
                   {"coverage_by_depth", CoverageJson(c.coverage_by_depth())},
                   {"valid", c.valid()},
                   {"chosen", c.chosen()}});
  }
  return out;
}

json IntervalJson(const v1::IntervalCalibration& ic) {
  const v1::IntervalScale& s = ic.scale();
  return {{"confidence", ic.confidence()},
          {"coverage", ic.count() > 0 ? json(ic.coverage()) : json(nullptr)},
          {"holdout_residuals", ic.count()},
          {"half_width_mm", HalfWidth(ic, ic.confidence() > 0 ? ic.confidence() : 0.95)},
          {"scale",
           {{"kind", s.kind().empty() ? "constant" : s.kind()},
            {"intercept", s.kind().empty() ? 1.0 : s.intercept()},
            {"slope", s.slope()},
            {"floor", s.kind().empty() ? 1.0 : s.floor()}}},
          {"score_rms_mm", ic.score_rms_mm()},
          {"required_coverage", ic.required_coverage()},
          {"stops", ic.stops()},
          {"scale_candidates", ScalesJson(ic)}};
}

}  // namespace

namespace {

json FeatureSupportJson(const v1::ModelVersion& m) {
  json out = json::array();
  for (const v1::FeatureSupport& f : m.feature_support()) {
    out.push_back({{"name", f.name()},
                   {"identifiable", f.identifiable()},
                   {"span", f.span()},
                   {"scatter", f.scatter()},
                   {"note", f.note()}});
  }
  return out;
}

// What the version was tested on, in one place: per light range what it trained on
// and what it answers, the version's image span, and per feature what the runs did
// (`coverage` is the interval's held-out coverage, a number since before).
json TestedDomainJson(const v1::ModelVersion& m) {
  json ranges = json::array();
  double u_lo = INFINITY, u_hi = -INFINITY, v_lo = INFINITY, v_hi = -INFINITY;
  for (const auto& r : m.ranges()) {
    if (!r.has_fit()) continue;
    const v1::Fit& f = r.fit();
    ranges.push_back({{"index", r.index()},
                      {"trained_lux", {f.lux_min(), f.lux_max()}},
                      {"trained_z_mm", {f.measured_z_min_mm(), f.measured_z_max_mm()}},
                      {"answers_lux", {AnswersLuxFrom(r), AnswersLuxTo(r)}},
                      {"answers_z_mm", {AnswersZFrom(r), AnswersZTo(r)}},
                      {"untested_lux", UntestedLux(r)}});
    if (!f.has_image_x_min()) continue;
    u_lo = std::min(u_lo, f.image_x_min()), u_hi = std::max(u_hi, f.image_x_max());
    v_lo = std::min(v_lo, f.image_y_min()), v_hi = std::max(v_hi, f.image_y_max());
  }
  json image = nullptr;
  if (u_lo <= u_hi)
    image = {{"x_over_z", {u_lo, u_hi}}, {"y_over_z", {v_lo, v_hi}}, {"margin", 0.005}};
  return {{"ranges", ranges}, {"image", image}, {"features", FeatureSupportJson(m)}};
}

}  // namespace

json ToJson(const v1::ModelVersion& m) {
  const v1::Holdout& h = m.holdout();
  const v1::IntervalCalibration& ic = m.interval();
  return {
      {"quarantined", m.quarantined().empty() ? json(nullptr) : json(m.quarantined())},
      {"feature_support", FeatureSupportJson(m)},
      {"warnings",
       json(std::vector<std::string>(m.warnings().begin(), m.warnings().end()))},
      {"tested_domain", TestedDomainJson(m)},
      {"method", m.method()},
      {"served", m.method()},
      {"candidates", CandidatesJson(m)},
      {"methods", MethodsJson(m)},
      {"nested_mae_mm", h.nested().mae_mm()},
      {"coverage", ic.count() > 0 ? json(ic.coverage()) : json(nullptr)},
      {"coverage_by_depth", CoverageJson(ic.coverage_by_depth())},
      {"coverage_by_range", CoverageJson(ic.coverage_by_range())},
      {"interval", IntervalJson(ic)},
      {"lateral", {{"x", LateralJson(m.lateral_x())}, {"y", LateralJson(m.lateral_y())}}},
      {"camera_id", m.camera_id()},
      {"version", m.version()},
      {"trained_at_unix", m.trained_at_unix()},
      {"run_ids", std::vector<int64_t>(m.run_ids().begin(), m.run_ids().end())},
      {"boundaries_lux",
       std::vector<double>(m.boundaries_lux().begin(), m.boundaries_lux().end())},
      {"sample_count", m.sample_count()},
      {"server_build", m.server_build()},
      {"aliases", std::vector<std::string>(m.aliases().begin(), m.aliases().end())},
      {"features", std::vector<std::string>(m.features().begin(), m.features().end())},
      {"origin", m.has_origin()
                     ? json{{"camera_id", m.origin().camera_id()},
                            {"version", m.origin().version()},
                            {"server_build", m.origin().server_build()},
                            {"trained_at_unix", m.origin().trained_at_unix()},
                            {"imported_at_unix", m.origin().imported_at_unix()}}
                     : json(nullptr)},
      {"ranges", RangesJson(m)},
      {"simple", FitJson(m.simple())},
      {"raw", FiguresJson(m.raw())},
      {"ranged", FiguresJson(m.ranged())},
      {"raw_mae_mm", m.raw().mae_mm()},
      {"corrected_mae_mm", m.ranged().mae_mm()},
      {"reduction_pct", m.ranged().reduction_pct()},
      {"holdout",
       {{"scheme", h.scheme()},
        {"folds", h.folds()},
        {"raw_mae_mm", h.raw().mae_mm()},
        {"simple_mae_mm", h.simple().mae_mm()},
        {"ranged_mae_mm", h.ranged().mae_mm()},
        {"nested_mae_mm", h.nested().mae_mm()},
        {"nested", FiguresJson(h.nested())},
        {"raw", FiguresJson(h.raw())},
        {"simple", FiguresJson(h.simple())},
        {"ranged", FiguresJson(h.ranged())}}}};
}

namespace {

json Point(const v1::Point3& p) { return {p.x_mm(), p.y_mm(), p.z_mm()}; }

// The answer in the robot's frame, or null when the camera has no extrinsics.
json RobotJson(const v1::Prediction& p) {
  if (!p.has_robot_x_mm()) return nullptr;
  return {{"x_mm", p.robot_x_mm()},
          {"y_mm", p.robot_y_mm()},
          {"z_mm", p.robot_z_mm()},
          {"covariance_mm2", std::vector<double>(p.robot_covariance_mm2().begin(),
                                                 p.robot_covariance_mm2().end())},
          {"z_lo", p.has_robot_z_lo() ? Point(p.robot_z_lo()) : json(nullptr)},
          {"z_hi", p.has_robot_z_hi() ? Point(p.robot_z_hi()) : json(nullptr)},
          {"extrinsics_id", p.extrinsics_id()}};
}

}  // namespace

json ToJson(const v1::Prediction& p) {
  return {{"x_mm", p.x_mm()},
          {"y_mm", p.y_mm()},
          {"z_mm", p.z_mm()},
          {"measured_x_mm", p.measured().x_mm()},
          {"measured_y_mm", p.measured().y_mm()},
          {"measured_z_mm", p.measured().z_mm()},
          {"lux", p.measured().lux()},
          {"range", p.range()},
          {"range_lux_lo", Number(p.range_lux_lo())},
          {"range_lux_hi", Number(p.range_lux_hi())},
          {"version", p.version()},
          {"extrapolated", p.extrapolated()},
          {"z_lo_mm", p.confidence() > 0 ? json(p.z_lo_mm()) : json(nullptr)},
          {"z_hi_mm", p.confidence() > 0 ? json(p.z_hi_mm()) : json(nullptr)},
          {"confidence", p.confidence() > 0 ? json(p.confidence()) : json(nullptr)},
          {"z_sd_mm", p.confidence() > 0 ? json(p.z_sd_mm()) : json(nullptr)},
          {"x_lo_mm", p.x_sd_mm() > 0 ? json(p.x_lo_mm()) : json(nullptr)},
          {"x_hi_mm", p.x_sd_mm() > 0 ? json(p.x_hi_mm()) : json(nullptr)},
          {"x_sd_mm", p.x_sd_mm() > 0 ? json(p.x_sd_mm()) : json(nullptr)},
          {"y_lo_mm", p.y_sd_mm() > 0 ? json(p.y_lo_mm()) : json(nullptr)},
          {"y_hi_mm", p.y_sd_mm() > 0 ? json(p.y_hi_mm()) : json(nullptr)},
          {"y_sd_mm", p.y_sd_mm() > 0 ? json(p.y_sd_mm()) : json(nullptr)},
          {"x_corrected", p.x_corrected()},
          {"y_corrected", p.y_corrected()},
          {"filtered", p.filtered()},
          {"unfiltered_z_mm", p.filtered() ? json(p.unfiltered_z_mm()) : json(nullptr)},
          {"robot_x_mm", p.has_robot_x_mm() ? json(p.robot_x_mm()) : json(nullptr)},
          {"robot_y_mm", p.has_robot_y_mm() ? json(p.robot_y_mm()) : json(nullptr)},
          {"robot_z_mm", p.has_robot_z_mm() ? json(p.robot_z_mm()) : json(nullptr)},
          {"robot", RobotJson(p)}};
}

json ToJson(const v1::VerifyResponse& r) {
  json answers = json::array();
  for (const auto& a : r.answers()) {
    json j = {{"alias", a.alias()},
              {"version", a.version()},
              {"answered", a.answered()},
              {"refusal", a.refusal().empty() ? json(nullptr) : json(a.refusal())},
              {"z_error_mm", nullptr},
              {"covered", nullptr},
              {"x_error_mm", nullptr},
              {"y_error_mm", nullptr},
              {"prediction", nullptr}};
    if (a.answered()) {
      j["prediction"] = ToJson(a.prediction());
      j["z_error_mm"] = Number(a.z_error_mm());
      if (a.prediction().confidence() > 0) j["covered"] = a.covered();
      if (a.has_x_error_mm()) j["x_error_mm"] = Number(a.x_error_mm());
      if (a.has_y_error_mm()) j["y_error_mm"] = Number(a.y_error_mm());
    }
    answers.push_back(std::move(j));
  }
  return {{"verification_id", r.verification_id()},
          {"measured_at_us", r.measured_at_us()},
          {"answers", answers}};
}

json ToJson(const v1::DriftResponse& r) {
  json versions = json::array();
  for (const auto& d : r.versions()) {
    versions.push_back(
        {{"version", d.version()},
         {"alias", d.alias()},
         {"verifications", d.verifications()},
         {"answered", d.answered()},
         {"live_mae_mm", Number(d.live_mae_mm())},
         {"nested_mae_mm", Number(d.nested_mae_mm())},
         {"live_to_nested", Number(d.live_to_nested())},
         {"live_coverage", Number(d.live_coverage())},
         {"with_interval", d.with_interval()},
         {"lux_span", {Number(d.lux_min()), Number(d.lux_max())}},
         {"z_span_mm", {Number(d.z_min_mm()), Number(d.z_max_mm())}},
         {"trained_lux_span", {Number(d.trained_lux_min()), Number(d.trained_lux_max())}},
         {"trained_z_span_mm",
          {Number(d.trained_z_min_mm()), Number(d.trained_z_max_mm())}},
         {"outside_lux", d.outside_lux()},
         {"first_at_us", d.first_at_us()},
         {"last_at_us", d.last_at_us()}});
  }
  return {{"camera_id", r.camera_id()},
          {"verifications", r.verifications()},
          {"versions", versions}};
}

namespace {

json ToJson(const v1::PairedSide& s) {
  return {{"alias", s.alias()},
          {"version", s.version()},
          {"mae_mm", Number(s.mae_mm())},
          {"nested_mae_mm", Number(s.nested_mae_mm())},
          {"coverage", Number(s.coverage())},
          {"with_interval", s.with_interval()}};
}

// "candidate_better" for COMPARE_VERDICT_CANDIDATE_BETTER.
std::string VerdictName(v1::CompareVerdict v) {
  std::string name = v1::CompareVerdict_Name(v);
  const std::string prefix = "COMPARE_VERDICT_";
  if (name.rfind(prefix, 0) == 0) name = name.substr(prefix.size());
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return name;
}

}  // namespace

namespace {

json ExtrinsicsJson(const v1::Extrinsics& e) {
  return {{"id", e.id()},
          {"rotation", std::vector<double>(e.rotation().begin(), e.rotation().end())},
          {"translation_mm", Point(e.translation())},
          {"scale", e.scale()},
          {"axis", Point(e.axis())},
          {"angle_deg", e.angle_deg()},
          {"source", e.source()},
          {"pairs", e.pairs()},
          {"rms_mm", e.rms_mm()},
          {"max_residual_mm", e.max_residual_mm()},
          {"set_by", e.set_by()},
          {"set_at_unix", e.set_at_unix()}};
}

}  // namespace

json ToJson(const v1::ExtrinsicsResponse& r) {
  return {
      {"camera_id", r.camera_id()},
      {"extrinsics", r.has_extrinsics() ? ExtrinsicsJson(r.extrinsics()) : json(nullptr)},
      {"residuals_mm",
       std::vector<double>(r.residuals_mm().begin(), r.residuals_mm().end())}};
}

json ToJson(const v1::ExtrinsicsHistory& h) {
  json changes = json::array();
  for (const auto& c : h.changes()) {
    changes.push_back({{"id", c.id()},
                       {"cleared", c.cleared()},
                       {"rolled_back", c.rolled_back()},
                       {"extrinsics", c.has_extrinsics() ? ExtrinsicsJson(c.extrinsics())
                                                         : json(nullptr)},
                       {"set_by", c.set_by()},
                       {"set_at_unix", c.set_at_unix()}});
  }
  return {
      {"camera_id", h.camera_id()}, {"current_id", h.current_id()}, {"changes", changes}};
}

json ToJson(const v1::CompareResponse& r) {
  return {
      {"camera_id", r.camera_id()},
      {"baseline", ToJson(r.baseline())},
      {"candidate", ToJson(r.candidate())},
      {"verifications", r.verifications()},
      {"pairs", r.pairs()},
      {"mean_difference_mm", Number(r.mean_difference_mm())},
      {"difference_se_mm", Number(r.difference_se_mm())},
      {"difference_95_mm", {Number(r.difference_lo_mm()), Number(r.difference_hi_mm())}},
      {"candidate_closer", r.candidate_closer()},
      {"baseline_closer", r.baseline_closer()},
      {"ties", r.ties()},
      {"verdict", VerdictName(r.verdict())}};
}

json ToJson(const v1::UploadRunResponse& r) {
  json errors = json::array();
  for (const auto& e : r.errors()) {
    errors.push_back({{"row", e.row()},
                      {"source", e.source()},
                      {"field", e.field()},
                      {"reason", e.reason()}});
  }
  json detections = json::array();
  for (const auto& d : r.detections()) {
    detections.push_back({{"row", d.row()},
                          {"source", d.source()},
                          {"frames", d.frames()},
                          {"frames_used", d.frames_used()},
                          {"frames_found", d.frames_found()},
                          {"frames_dropped", d.frames() - d.frames_used()},
                          {"frames_outliers", d.frames_outliers()},
                          {"measured_x_mm", d.measured_x_mm()},
                          {"measured_y_mm", d.measured_y_mm()},
                          {"measured_z_mm", d.measured_z_mm()},
                          {"z_spread_mm", d.z_spread_mm()},
                          {"reprojection_px", d.reprojection_px()},
                          {"ambiguity", d.ambiguity()}});
  }
  return {{"run_id", r.run_id()},
          {"accepted", r.accepted()},
          {"rejected", r.rejected()},
          {"replayed", r.replayed()},
          {"errors", errors},
          {"detections", detections},
          {"warnings",
           json(std::vector<std::string>(r.warnings().begin(), r.warnings().end()))}};
}

json ToJson(const v1::MarkerDetection& m) {
  return {{"id", m.id()},
          {"x_mm", m.x_mm()},
          {"y_mm", m.y_mm()},
          {"z_mm", m.z_mm()},
          {"rotation_rodrigues", {m.rx(), m.ry(), m.rz()}},
          {"reprojection_px", m.reprojection_px()},
          {"ambiguity", m.ambiguity()},
          {"side_px", m.side_px()},
          {"tracked", m.tracked()}};
}

json ToJson(const v1::DetectResponse& d) {
  json markers = json::array();
  for (const auto& m : d.markers()) markers.push_back(ToJson(m));
  return {{"markers", markers},
          {"found", d.found()},
          {"rejected_candidates", d.rejected_candidates()},
          {"detect_ms", d.detect_ms()}};
}

json ToJson(const v1::FramePredictResponse& r) {
  json markers = json::array();
  for (const auto& m : r.markers()) {
    json j = ToJson(m.prediction());
    j["id"] = m.detection().id();
    j["detection"] = ToJson(m.detection());
    markers.push_back(std::move(j));
  }
  json out = markers.empty() ? json::object() : markers[0];
  out["found"] = r.found();
  out["rejected_candidates"] = r.rejected_candidates();
  out["markers"] = markers;
  return out;
}

json ToJson(const v1::AliasState& a) {
  return {{"camera_id", a.camera_id()},
          {"alias", a.alias()},
          {"version", a.version()},
          {"previous_version", a.previous_version()}};
}

}  // namespace luxpose
