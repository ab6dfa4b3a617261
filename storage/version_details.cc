#include "storage/version_details.h"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

namespace luxpose::storage {
namespace {

using nlohmann::json;

json FiguresJson(const Figures& f) {
  return {{"samples", f.samples},
          {"r2", std::isfinite(f.r2) ? json(f.r2) : json(nullptr)},
          {"mae_mm", f.mae_mm},
          {"rmse_mm", f.rmse_mm},
          {"reduction_pct", f.reduction_pct}};
}

Figures FiguresOf(const json& j) {
  Figures f;
  f.samples = j.at("samples").get<size_t>();
  // An undefined R² was stored as null by builds before it read 0 there.
  f.r2 = j.at("r2").is_null() ? 0.0 : j.at("r2").get<double>();
  f.mae_mm = j.at("mae_mm").get<double>();
  f.rmse_mm = j.at("rmse_mm").get<double>();
  f.reduction_pct = j.at("reduction_pct").get<double>();
  return f;
}

// The x and y span, [x_min, x_max, y_min, y_max], and the image span, [u_min, u_max,
// v_min, v_max]; each absent when not known.
void PutLateralSpan(const Span& s, json& j) {
  if (s.LateralKnown()) j["xy_span"] = {s.x_min_mm, s.x_max_mm, s.y_min_mm, s.y_max_mm};
  if (s.ImageKnown()) j["uv_span"] = {s.u_min, s.u_max, s.v_min, s.v_max};
}

void GetLateralSpan(const json& j, Span& s) {
  if (j.contains("xy_span")) {
    auto v = j.at("xy_span").get<std::vector<double>>();
    if (v.size() != 4) throw std::runtime_error("an x and y span needs 4 numbers");
    s.x_min_mm = v[0], s.x_max_mm = v[1], s.y_min_mm = v[2], s.y_max_mm = v[3];
  }
  if (j.contains("uv_span")) {
    auto v = j.at("uv_span").get<std::vector<double>>();
    if (v.size() != 4) throw std::runtime_error("an image span needs 4 numbers");
    s.u_min = v[0], s.u_max = v[1], s.v_min = v[2], s.v_max = v[3];
  }
}

// One edge check: [held_out, covered, tested, passed, reach].
json EdgeJson(const EdgeCheck& e) {
  return {e.held_out, e.covered, e.tested, e.passed ? 1 : 0, e.reach};
}

EdgeCheck EdgeOf(const json& j) {
  auto v = j.get<std::vector<double>>();
  if (v.size() != 5) throw std::runtime_error("an edge check needs 5 numbers");
  if (!(v[0] >= 0 && v[0] <= 1e12 && v[1] >= 0 && v[1] <= v[0]))
    throw std::runtime_error("an edge check's counts are out of range");
  return {static_cast<size_t>(v[0]), static_cast<size_t>(v[1]), v[2], v[3] != 0, v[4]};
}

Edges EdgesOf(const json& j) {
  if (j.size() != 2) throw std::runtime_error("edge checks need a low and a high side");
  return {true, EdgeOf(j[0]), EdgeOf(j[1])};
}

json FitJson(const LinearFit& f) {
  const Coefficients& c = f.coef;
  json j = {{"coef", {c.intercept, c.x, c.y, c.z, c.lux, c.z2, c.lux_z}},
            {"dropped", f.dropped_features},
            {"span", {f.span.lux_min, f.span.lux_max, f.span.z_min_mm, f.span.z_max_mm}},
            {"figures", FiguresJson(f.figures)}};
  PutLateralSpan(f.span, j);
  return j;
}

LinearFit FitOf(const json& j) {
  LinearFit f;
  auto c = j.at("coef").get<std::vector<double>>();
  if (c.size() != 7) throw std::runtime_error("a fit needs 7 coefficients");
  f.coef = {c[0], c[1], c[2], c[3], c[4], c[5], c[6]};
  f.dropped_features = j.at("dropped").get<std::vector<std::string>>();
  auto s = j.at("span").get<std::vector<double>>();
  if (s.size() != 4) throw std::runtime_error("a span needs 4 numbers");
  f.span = {s[0], s[1], s[2], s[3]};
  GetLateralSpan(j, f.span);
  f.figures = FiguresOf(j.at("figures"));
  return f;
}

template <typename T>
T Checked(Result<T> r) {
  if (!r.ok()) throw std::runtime_error(r.status().message());
  return *r;
}

// Coverage groups; an infinite hi (the last light range) is stored as null.
json GroupsJson(const std::vector<CoverageGroup>& groups) {
  json out = json::array();
  for (const CoverageGroup& g : groups) {
    out.push_back({{"label", g.label},
                   {"lo", g.lo},
                   {"hi", std::isfinite(g.hi) ? json(g.hi) : json(nullptr)},
                   {"count", g.count},
                   {"coverage", g.coverage},
                   {"mean_half_width_mm", g.mean_half_width_mm}});
  }
  return out;
}

std::vector<CoverageGroup> GroupsOf(const json& j) {
  std::vector<CoverageGroup> out;
  for (const json& g : j) {
    const json& hi = g.at("hi");
    out.push_back(
        {g.at("label").get<std::string>(), g.at("lo").get<double>(),
         hi.is_null() ? std::numeric_limits<double>::infinity() : hi.get<double>(),
         g.at("count").get<size_t>(), g.at("coverage").get<double>(),
         g.at("mean_half_width_mm").get<double>()});
  }
  return out;
}

// A scale as [kind, intercept, slope, floor]; absent (versions from before): constant.
json ScaleJson(const IntervalScale& s) {
  return {ScaleKindName(s.kind), s.intercept, s.slope, s.floor};
}

IntervalScale ScaleOf(const json& j) {
  auto kind = ParseScaleKind(j.at(0).get<std::string>());
  if (!kind) throw std::runtime_error("unknown interval scale");
  return {*kind, j.at(1).get<double>(), j.at(2).get<double>(), j.at(3).get<double>()};
}

json ScaleCandidatesJson(const std::vector<ScaleCandidate>& candidates) {
  json out = json::array();
  for (const ScaleCandidate& c : candidates) {
    out.push_back({{"kind", ScaleKindName(c.kind)},
                   {"coverage", c.coverage},
                   {"mean_half_width_mm", c.mean_half_width_mm},
                   {"mean_interval_score_mm", c.mean_interval_score_mm},
                   {"coverage_by_depth", GroupsJson(c.by_depth)},
                   {"valid", c.valid},
                   {"chosen", c.chosen}});
  }
  return out;
}

std::vector<ScaleCandidate> ScaleCandidatesOf(const json& j) {
  std::vector<ScaleCandidate> out;
  for (const json& c : j) {
    ScaleCandidate k;
    auto kind = ParseScaleKind(c.at("kind").get<std::string>());
    if (!kind) throw std::runtime_error("unknown interval scale");
    k.kind = *kind;
    k.coverage = c.at("coverage").get<double>();
    k.mean_half_width_mm = c.at("mean_half_width_mm").get<double>();
    k.mean_interval_score_mm = c.at("mean_interval_score_mm").get<double>();
    k.by_depth = GroupsOf(c.at("coverage_by_depth"));
    k.valid = c.at("valid").get<bool>();
    k.chosen = c.at("chosen").get<bool>();
    out.push_back(std::move(k));
  }
  return out;
}

json IntervalJson(const IntervalCalibration& cal) {
  return {{"abs_residuals_mm", cal.abs_residuals},
          {"count", cal.count},
          {"confidence", cal.confidence},
          {"coverage", cal.coverage},
          {"coverage_by_depth", GroupsJson(cal.by_depth)},
          {"coverage_by_range", GroupsJson(cal.by_range)},
          {"scale", ScaleJson(cal.scale)},
          {"score_rms_mm", cal.score_rms},
          {"scale_candidates", ScaleCandidatesJson(cal.scale_candidates)},
          {"required_coverage", cal.required_coverage},
          {"stops", cal.stops}};
}

// Versions stored before coverage was grouped, or before scales, lack those keys.
IntervalCalibration IntervalOf(const json& ic) {
  IntervalCalibration cal;
  cal.abs_residuals = ic.at("abs_residuals_mm").get<std::vector<double>>();
  cal.count = ic.at("count").get<size_t>();
  cal.confidence = ic.at("confidence").get<double>();
  cal.coverage = ic.at("coverage").get<double>();
  if (ic.contains("coverage_by_depth")) cal.by_depth = GroupsOf(ic["coverage_by_depth"]);
  if (ic.contains("coverage_by_range")) cal.by_range = GroupsOf(ic["coverage_by_range"]);
  if (!ic.contains("scale")) return cal;
  cal.scale = ScaleOf(ic.at("scale"));
  cal.score_rms = ic.at("score_rms_mm").get<double>();
  cal.scale_candidates = ScaleCandidatesOf(ic.at("scale_candidates"));
  cal.required_coverage = ic.at("required_coverage").get<double>();
  cal.stops = ic.at("stops").get<size_t>();
  return cal;
}

json LateralJson(const Lateral& l) {
  json j = {{"corrected", l.corrected},
            {"note", l.note},
            {"in_sample", FiguresJson(l.in_sample)},
            {"holdout", FiguresJson(l.holdout)}};
  if (l.corrected) j["interval"] = IntervalJson(l.interval);
  return j;
}

Lateral LateralOf(const json& j) {
  Lateral l{j.at("corrected").get<bool>(),
            j.at("note").get<std::string>(),
            FiguresOf(j.at("in_sample")),
            FiguresOf(j.at("holdout")),
            {}};
  if (j.contains("interval")) l.interval = IntervalOf(j.at("interval"));
  return l;
}

}  // namespace

std::string EncodeDetails(const ModelVersion& m) {
  json ranges = json::array();
  for (const RangeModel& r : m.ranges) {
    json jr = json::object();
    if (r.fit) {
      jr["z2"] = r.fit->coef.z2, jr["lux_z"] = r.fit->coef.lux_z;
      PutLateralSpan(r.fit->span, jr);
    }
    if (r.fallback) jr["fallback"] = true;
    if (r.lux_edges.checked)
      jr["lux_edges"] = {EdgeJson(r.lux_edges.low), EdgeJson(r.lux_edges.high)};
    if (r.z_edges.checked)
      jr["z_edges"] = {EdgeJson(r.z_edges.low), EdgeJson(r.z_edges.high)};
    if (r.x_fit) jr["x_fit"] = FitJson(*r.x_fit);
    if (r.y_fit) jr["y_fit"] = FitJson(*r.y_fit);
    ranges.push_back(jr);
  }
  json candidates = json::array();
  for (const Candidate& c : m.candidates) {
    candidates.push_back({{"method", MethodName(c.method)},
                          {"boundaries", c.boundaries},
                          {"features", c.features.Names()},
                          {"in_sample", FiguresJson(c.in_sample)},
                          {"holdout", FiguresJson(c.holdout)},
                          {"nested", FiguresJson(c.nested)},
                          {"chosen", c.chosen},
                          {"served", c.served},
                          {"stops", c.stops},
                          {"shrink", c.shrink}});
  }
  json methods = json::array();
  for (const MethodSummary& s : m.methods) {
    methods.push_back({{"method", MethodName(s.method)},
                       {"features", s.features.Names()},
                       {"boundaries", s.boundaries},
                       {"nested", FiguresJson(s.nested)},
                       {"stops", s.stops},
                       {"not_compared", s.not_compared}});
  }
  json j = {{"method", MethodName(m.method)},
            {"features", m.features.Names()},
            {"ranges", ranges},
            {"holdout_nested", FiguresJson(m.holdout.nested)},
            {"candidates", candidates},
            {"methods", methods},
            {"lateral_x", LateralJson(m.lateral_x)},
            {"lateral_y", LateralJson(m.lateral_y)},
            {"interval", IntervalJson(m.interval)}};
  json support = json::array();
  for (const FeatureSupport& f : m.feature_support) {
    support.push_back({{"name", f.name},
                       {"identifiable", f.identifiable},
                       {"span", f.span},
                       {"scatter", f.scatter},
                       {"note", f.note}});
  }
  j["feature_support"] = support;
  if (!m.warnings.empty()) j["warnings"] = m.warnings;
  return j.dump();
}

Status DecodeDetails(const std::string& text, ModelVersion& m) {
  try {
    json j = json::parse(text);
    m.method = Checked(ParseMethod(j.at("method").get<std::string>()));
    m.features =
        Checked(FeatureSet::FromNames(j.at("features").get<std::vector<std::string>>()));
    const json& ranges = j.at("ranges");
    if (ranges.size() != m.ranges.size()) throw std::runtime_error("range count differs");
    for (size_t k = 0; k < m.ranges.size(); ++k) {
      RangeModel& r = m.ranges[k];
      const json& jr = ranges[k];
      if (r.fit && jr.contains("z2")) {
        r.fit->coef.z2 = jr.at("z2").get<double>();
        r.fit->coef.lux_z = jr.at("lux_z").get<double>();
      }
      if (r.fit) GetLateralSpan(jr, r.fit->span);
      r.fallback = jr.value("fallback", false);
      if (jr.contains("lux_edges")) r.lux_edges = EdgesOf(jr.at("lux_edges"));
      if (jr.contains("z_edges")) r.z_edges = EdgesOf(jr.at("z_edges"));
      if (jr.contains("x_fit")) r.x_fit = FitOf(jr.at("x_fit"));
      if (jr.contains("y_fit")) r.y_fit = FitOf(jr.at("y_fit"));
    }
    m.holdout.nested = FiguresOf(j.at("holdout_nested"));
    for (const json& c : j.at("candidates")) {
      Candidate k;
      k.method = Checked(ParseMethod(c.at("method").get<std::string>()));
      k.boundaries = c.at("boundaries").get<std::vector<double>>();
      k.features = Checked(
          FeatureSet::FromNames(c.at("features").get<std::vector<std::string>>()));
      k.in_sample = FiguresOf(c.at("in_sample"));
      k.holdout = FiguresOf(c.at("holdout"));
      k.nested = FiguresOf(c.at("nested"));
      k.chosen = c.at("chosen").get<bool>();
      k.served = c.at("served").get<bool>();
      k.stops = c.value("stops", size_t{0});
      k.shrink = c.value("shrink", 0.0);
      m.candidates.push_back(std::move(k));
    }
    for (const json& s : j.at("methods")) {
      MethodSummary k;
      k.method = Checked(ParseMethod(s.at("method").get<std::string>()));
      k.features = Checked(
          FeatureSet::FromNames(s.at("features").get<std::vector<std::string>>()));
      k.boundaries = s.at("boundaries").get<std::vector<double>>();
      k.nested = FiguresOf(s.at("nested"));
      k.stops = s.value("stops", size_t{0});
      k.not_compared = s.value("not_compared", std::string());
      m.methods.push_back(std::move(k));
    }
    m.lateral_x = LateralOf(j.at("lateral_x"));
    m.lateral_y = LateralOf(j.at("lateral_y"));
    m.interval = IntervalOf(j.at("interval"));
    // Versions stored before identifiability lack it.
    for (const json& f : j.value("feature_support", json::array())) {
      m.feature_support.push_back(
          {f.at("name").get<std::string>(), f.at("identifiable").get<bool>(),
           f.at("span").get<double>(), f.at("scatter").get<double>(),
           f.at("note").get<std::string>()});
    }
    // Versions stored before scale checks lack it.
    m.warnings = j.value("warnings", std::vector<std::string>());
  } catch (const std::exception& e) {
    return Internal("stored version " + std::to_string(m.version) +
                    " has malformed details: " + e.what());
  }
  return Status();
}

}  // namespace luxpose::storage
