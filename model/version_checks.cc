#include "model/version_checks.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "model/camera.h"

namespace luxpose {
namespace {

using L = VersionLimits;

Status Bad(const std::string& field, const std::string& why) {
  return InvalidArgument(field + " " + why);
}

Status CheckFinite(const std::string& field, double v) {
  if (std::isfinite(v) && std::abs(v) <= L::kMaxAbsValue) return Status::Ok();
  return Bad(field, "must be a finite number of magnitude at most 1e9");
}

Status CheckFraction(const std::string& field, double v) {
  if (v >= 0 && v <= 1) return Status::Ok();
  return Bad(field, "must lie in [0, 1]");
}

Status CheckText(const std::string& field, const std::string& text) {
  if (text.size() <= L::kMaxTextBytes) return Status::Ok();
  return Bad(field, "is " + std::to_string(text.size()) +
                        " bytes long; accepted: at most " +
                        std::to_string(L::kMaxTextBytes));
}

Status CheckCount(const std::string& field, size_t n, size_t max) {
  if (n <= max) return Status::Ok();
  return Bad(field, "holds " + std::to_string(n) + " entries; accepted: at most " +
                        std::to_string(max));
}

Status CheckFigures(const Figures& f, const std::string& field) {
  LUXPOSE_RETURN_IF_ERROR(CheckFinite(field + ".r2", f.r2));
  LUXPOSE_RETURN_IF_ERROR(CheckFinite(field + ".mae_mm", f.mae_mm));
  LUXPOSE_RETURN_IF_ERROR(CheckFinite(field + ".rmse_mm", f.rmse_mm));
  LUXPOSE_RETURN_IF_ERROR(CheckFinite(field + ".reduction_pct", f.reduction_pct));
  if (f.mae_mm < 0 || f.rmse_mm < 0) return Bad(field, "errors must be at least 0");
  return Status::Ok();
}

// Two intervals recorded together: unset (each -inf, inf) or four finite, ordered ends.
struct SpanPair {
  double a_lo, a_hi, b_lo, b_hi;
  const char* both;    // "x and y span"
  const char* either;  // "x or y span"
};

Status CheckSpanPair(const SpanPair& p, const std::string& field) {
  const bool unknown = p.a_lo == -Span::kInf && p.a_hi == Span::kInf &&
                       p.b_lo == -Span::kInf && p.b_hi == Span::kInf;
  if (unknown) return Status::Ok();
  for (double v : {p.a_lo, p.a_hi, p.b_lo, p.b_hi}) {
    if (!std::isfinite(v) || std::abs(v) > L::kMaxAbsValue)
      return Bad(field, std::string(p.both) + " must be four finite numbers or unset");
  }
  if (p.a_lo > p.a_hi || p.b_lo > p.b_hi)
    return Bad(field, std::string(p.either) + " is empty (min above max)");
  return Status::Ok();
}

Status CheckLateralSpan(const Span& s, const std::string& field) {
  return CheckSpanPair(
      {s.x_min_mm, s.x_max_mm, s.y_min_mm, s.y_max_mm, "x and y span", "x or y span"},
      field);
}

Status CheckImageSpan(const Span& s, const std::string& field) {
  return CheckSpanPair({s.u_min, s.u_max, s.v_min, s.v_max, "image span", "image span"},
                       field);
}

// A side's reach lies between how far it may go and the fit's trained span.
Status CheckEdge(const EdgeCheck& e, const RangeModel& r, double lo, double hi,
                 const std::string& field) {
  if (e.covered > e.held_out || e.held_out > r.samples)
    return Bad(field, "covered must not exceed held_out, nor held_out the samples");
  LUXPOSE_RETURN_IF_ERROR(CheckFinite(field + ".tested", e.tested));
  LUXPOSE_RETURN_IF_ERROR(CheckFinite(field + ".reach", e.reach));
  if (e.tested < 0) return Bad(field + ".tested", "must be at least 0");
  if (e.reach < lo || e.reach > hi)
    return Bad(field + ".reach",
               "must lie between the range's bound and its trained span");
  return Status::Ok();
}

// The lux edges reach at most the range's bounds, the z edges at most 0 and the
// physical limit.
Status CheckRangeEdges(const RangeModel& r, double lo, double hi,
                       const std::string& field) {
  if (!r.fit) return Status::Ok();  // a skipped range answers none
  const Span& s = r.fit->span;
  if (r.lux_edges.checked) {
    LUXPOSE_RETURN_IF_ERROR(
        CheckEdge(r.lux_edges.low, r, lo, s.lux_min, field + ".lux_low"));
    LUXPOSE_RETURN_IF_ERROR(
        CheckEdge(r.lux_edges.high, r, s.lux_max, hi, field + ".lux_high"));
  }
  if (!r.z_edges.checked) return Status::Ok();
  LUXPOSE_RETURN_IF_ERROR(CheckEdge(r.z_edges.low, r, 0, s.z_min_mm, field + ".z_near"));
  return CheckEdge(r.z_edges.high, r, s.z_max_mm, L::kMaxAbsValue, field + ".z_far");
}

Status CheckFit(const LinearFit& f, const std::string& field) {
  const Coefficients& c = f.coef;
  for (double v : {c.intercept, c.x, c.y, c.z, c.lux, c.z2, c.lux_z}) {
    if (!std::isfinite(v)) return Bad(field, "coefficients must be finite");
  }
  const Span& s = f.span;
  for (double v : {s.lux_min, s.lux_max, s.z_min_mm, s.z_max_mm})
    LUXPOSE_RETURN_IF_ERROR(CheckFinite(field + " span", v));
  if (s.lux_min > s.lux_max || s.z_min_mm > s.z_max_mm)
    return Bad(field, "trained span is empty (min above max)");
  LUXPOSE_RETURN_IF_ERROR(CheckLateralSpan(s, field));
  LUXPOSE_RETURN_IF_ERROR(CheckImageSpan(s, field));
  LUXPOSE_RETURN_IF_ERROR(CheckCount(field + ".dropped_features",
                                     f.dropped_features.size(), kAllFeatureNames.size()));
  for (const std::string& name : f.dropped_features) {
    if (std::find(kAllFeatureNames.begin(), kAllFeatureNames.end(), name) ==
        kAllFeatureNames.end())
      return Bad(field + ".dropped_features",
                 "must name features (x, y, z, lux, z2, lux_z)");
  }
  return CheckFigures(f.figures, field + ".figures");
}

Status CheckBoundaries(const std::vector<double>& b, const std::string& field) {
  LUXPOSE_RETURN_IF_ERROR(CheckCount(field, b.size(), L::kMaxBoundaries));
  for (double v : b) LUXPOSE_RETURN_IF_ERROR(CheckFinite(field, v));
  if (!std::is_sorted(b.begin(), b.end())) return Bad(field, "must be ascending");
  return Status::Ok();
}

Status CheckGroups(const std::vector<CoverageGroup>& groups, const std::string& field) {
  LUXPOSE_RETURN_IF_ERROR(
      CheckCount(field, groups.size(), IntervalCalibration::kMaxGroups));
  for (const CoverageGroup& g : groups) {
    LUXPOSE_RETURN_IF_ERROR(CheckText(field + ".label", g.label));
    LUXPOSE_RETURN_IF_ERROR(CheckFinite(field + ".lo", g.lo));
    if (!(g.hi == Span::kInf || (std::isfinite(g.hi) && g.hi >= g.lo)))
      return Bad(field + ".hi", "must be finite and at least lo, or infinite");
    LUXPOSE_RETURN_IF_ERROR(CheckFraction(field + ".coverage", g.coverage));
    LUXPOSE_RETURN_IF_ERROR(
        CheckFinite(field + ".mean_half_width_mm", g.mean_half_width_mm));
  }
  return Status::Ok();
}

Status CheckScaleCandidates(const IntervalCalibration& cal, const std::string& field) {
  LUXPOSE_RETURN_IF_ERROR(CheckCount(field, cal.scale_candidates.size(), 8));
  for (const ScaleCandidate& c : cal.scale_candidates) {
    LUXPOSE_RETURN_IF_ERROR(CheckFraction(field + ".coverage", c.coverage));
    LUXPOSE_RETURN_IF_ERROR(
        CheckFinite(field + ".mean_half_width_mm", c.mean_half_width_mm));
    LUXPOSE_RETURN_IF_ERROR(
        CheckFinite(field + ".mean_interval_score_mm", c.mean_interval_score_mm));
    LUXPOSE_RETURN_IF_ERROR(CheckGroups(c.by_depth, field + ".coverage_by_depth"));
  }
  return Status::Ok();
}

Status CheckResiduals(const IntervalCalibration& cal, const std::string& field) {
  const std::vector<double>& r = cal.abs_residuals;
  const std::string f = field + ".abs_residuals_mm";
  LUXPOSE_RETURN_IF_ERROR(CheckCount(f, r.size(), IntervalCalibration::kMaxStored));
  for (double v : r) LUXPOSE_RETURN_IF_ERROR(CheckFinite(f, v));
  if (!std::is_sorted(r.begin(), r.end()) || (!r.empty() && r.front() < 0))
    return Bad(f, "must be sorted ascending and at least 0");
  if (r.size() > cal.count || (cal.count > 0 && r.empty()))
    return Bad(f, "must hold at most count values, and some when count > 0");
  // A held-out interval of zero width promises what no measurement keeps.
  if (!r.empty() && r.back() == 0)
    return Bad(f, "are all zero; a held-out interval has width");
  return Status::Ok();
}

Status CheckInterval(const IntervalCalibration& cal, const std::string& field) {
  LUXPOSE_RETURN_IF_ERROR(CheckResiduals(cal, field));
  if (!cal.abs_residuals.empty() && !(cal.confidence > 0 && cal.confidence < 1))
    return Bad(field + ".confidence", "must lie in (0, 1)");
  LUXPOSE_RETURN_IF_ERROR(CheckFraction(field + ".confidence", cal.confidence));
  LUXPOSE_RETURN_IF_ERROR(CheckFraction(field + ".coverage", cal.coverage));
  LUXPOSE_RETURN_IF_ERROR(
      CheckFraction(field + ".required_coverage", cal.required_coverage));
  if (!cal.scale.Valid())
    return Bad(field + ".scale", "must be finite with a floor above 0");
  LUXPOSE_RETURN_IF_ERROR(CheckFinite(field + ".score_rms_mm", cal.score_rms));
  if (cal.score_rms < 0) return Bad(field + ".score_rms_mm", "must be at least 0");
  LUXPOSE_RETURN_IF_ERROR(CheckGroups(cal.by_depth, field + ".coverage_by_depth"));
  LUXPOSE_RETURN_IF_ERROR(CheckGroups(cal.by_range, field + ".coverage_by_range"));
  return CheckScaleCandidates(cal, field + ".scale_candidates");
}

Status CheckLateral(const Lateral& l, const std::string& field) {
  LUXPOSE_RETURN_IF_ERROR(CheckText(field + ".note", l.note));
  LUXPOSE_RETURN_IF_ERROR(CheckFigures(l.in_sample, field + ".in_sample"));
  LUXPOSE_RETURN_IF_ERROR(CheckFigures(l.holdout, field + ".holdout"));
  return CheckInterval(l.interval, field + ".interval");
}

Status CheckRanges(const ModelVersion& m) {
  if (m.ranges.size() != m.light_ranges.count()) {
    return InvalidArgument("model has " + std::to_string(m.ranges.size()) +
                           " range models for " + std::to_string(m.light_ranges.count()) +
                           " light ranges");
  }
  LUXPOSE_RETURN_IF_ERROR(CheckBoundaries(m.light_ranges.boundaries(), "boundaries_lux"));
  bool any = false;
  for (size_t i = 0; i < m.ranges.size(); ++i) {
    const RangeModel& r = m.ranges[i];
    const std::string field = "ranges[" + std::to_string(i) + "]";
    LUXPOSE_RETURN_IF_ERROR(CheckText(field + ".skipped_reason", r.skipped_reason));
    if (r.fit) LUXPOSE_RETURN_IF_ERROR(CheckFit(*r.fit, field + ".fit"));
    if (r.x_fit) LUXPOSE_RETURN_IF_ERROR(CheckFit(*r.x_fit, field + ".x_fit"));
    if (r.y_fit) LUXPOSE_RETURN_IF_ERROR(CheckFit(*r.y_fit, field + ".y_fit"));
    LUXPOSE_RETURN_IF_ERROR(CheckRangeEdges(r, m.light_ranges.lo(static_cast<int>(i)),
                                            m.light_ranges.hi(static_cast<int>(i)),
                                            field));
    any = any || r.fit.has_value();
  }
  if (!any) return InvalidArgument("model has no fitted light range");
  return Status::Ok();
}

Status CheckChoices(const ModelVersion& m) {
  LUXPOSE_RETURN_IF_ERROR(
      CheckCount("candidates", m.candidates.size(), L::kMaxCandidates));
  for (const Candidate& c : m.candidates) {
    LUXPOSE_RETURN_IF_ERROR(CheckBoundaries(c.boundaries, "candidates.boundaries_lux"));
    LUXPOSE_RETURN_IF_ERROR(CheckFinite("candidates.shrink", c.shrink));
    if (c.shrink < 0) return Bad("candidates.shrink", "must be at least 0");
    LUXPOSE_RETURN_IF_ERROR(CheckFigures(c.in_sample, "candidates.in_sample"));
    LUXPOSE_RETURN_IF_ERROR(CheckFigures(c.holdout, "candidates.holdout"));
    LUXPOSE_RETURN_IF_ERROR(CheckFigures(c.nested, "candidates.nested"));
  }
  LUXPOSE_RETURN_IF_ERROR(CheckCount("methods", m.methods.size(), L::kMaxMethods));
  for (const MethodSummary& s : m.methods) {
    LUXPOSE_RETURN_IF_ERROR(CheckBoundaries(s.boundaries, "methods.boundaries_lux"));
    LUXPOSE_RETURN_IF_ERROR(CheckText("methods.not_compared", s.not_compared));
    LUXPOSE_RETURN_IF_ERROR(CheckFigures(s.nested, "methods.nested"));
  }
  return Status::Ok();
}

Status CheckFiguresOf(const ModelVersion& m) {
  LUXPOSE_RETURN_IF_ERROR(CheckFigures(m.raw, "raw"));
  LUXPOSE_RETURN_IF_ERROR(CheckFigures(m.ranged, "ranged"));
  LUXPOSE_RETURN_IF_ERROR(CheckText("holdout.scheme", m.holdout.scheme));
  LUXPOSE_RETURN_IF_ERROR(CheckFigures(m.holdout.raw, "holdout.raw"));
  LUXPOSE_RETURN_IF_ERROR(CheckFigures(m.holdout.simple, "holdout.simple"));
  LUXPOSE_RETURN_IF_ERROR(CheckFigures(m.holdout.ranged, "holdout.ranged"));
  return CheckFigures(m.holdout.nested, "holdout.nested");
}

Status CheckSupport(const std::vector<FeatureSupport>& support) {
  LUXPOSE_RETURN_IF_ERROR(
      CheckCount("feature_support", support.size(), L::kMaxFeatureSupport));
  for (const FeatureSupport& f : support) {
    if (std::find(kAllFeatureNames.begin(), kAllFeatureNames.end(), f.name) ==
        kAllFeatureNames.end())
      return Bad("feature_support.name", "must name a feature");
    LUXPOSE_RETURN_IF_ERROR(CheckFinite("feature_support.span", f.span));
    LUXPOSE_RETURN_IF_ERROR(CheckFinite("feature_support.scatter", f.scatter));
    LUXPOSE_RETURN_IF_ERROR(CheckText("feature_support.note", f.note));
  }
  return Status::Ok();
}

Status CheckProvenance(const ModelVersion& m) {
  // An import's own camera id becomes its origin's.
  if (!m.camera_id.empty()) LUXPOSE_RETURN_IF_ERROR(ValidateId("camera_id", m.camera_id));
  LUXPOSE_RETURN_IF_ERROR(CheckText("server_build", m.server_build));
  LUXPOSE_RETURN_IF_ERROR(CheckCount("run_ids", m.run_ids.size(), L::kMaxRunIds));
  LUXPOSE_RETURN_IF_ERROR(CheckCount("warnings", m.warnings.size(), L::kMaxWarnings));
  for (const std::string& w : m.warnings) LUXPOSE_RETURN_IF_ERROR(CheckText("warnings", w));
  if (!m.origin) return Status::Ok();
  if (!m.origin->camera_id.empty())
    LUXPOSE_RETURN_IF_ERROR(ValidateId("origin.camera_id", m.origin->camera_id));
  return CheckText("origin.server_build", m.origin->server_build);
}

}  // namespace

Status CheckVersion(const ModelVersion& m) {
  LUXPOSE_RETURN_IF_ERROR(CheckProvenance(m));
  LUXPOSE_RETURN_IF_ERROR(CheckSupport(m.feature_support));
  LUXPOSE_RETURN_IF_ERROR(CheckRanges(m));
  LUXPOSE_RETURN_IF_ERROR(CheckFit(m.simple, "simple"));
  LUXPOSE_RETURN_IF_ERROR(CheckFiguresOf(m));
  LUXPOSE_RETURN_IF_ERROR(CheckChoices(m));
  LUXPOSE_RETURN_IF_ERROR(CheckLateral(m.lateral_x, "lateral_x"));
  LUXPOSE_RETURN_IF_ERROR(CheckLateral(m.lateral_y, "lateral_y"));
  return CheckInterval(m.interval, "interval");
}

}  // namespace luxpose
