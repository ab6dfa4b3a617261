// Shared by the wire tests (wire/*_test.cc): field-by-field comparisons of model
// versions and their parts, and an interval calibration with every field set.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "model/model_version.h"

namespace luxpose::wire::testdata {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// Equal, or both NaN (a figure that could not be computed).
inline void ExpectSameNumber(double a, double b, const char* what) {
  if (std::isnan(a) && std::isnan(b)) return;
  EXPECT_EQ(a, b) << what;
}

inline void ExpectSameFigures(const Figures& a, const Figures& b) {
  EXPECT_EQ(a.samples, b.samples);
  ExpectSameNumber(a.r2, b.r2, "r2");
  ExpectSameNumber(a.mae_mm, b.mae_mm, "mae_mm");
  ExpectSameNumber(a.rmse_mm, b.rmse_mm, "rmse_mm");
  ExpectSameNumber(a.reduction_pct, b.reduction_pct, "reduction_pct");
}

inline void ExpectSameSpan(const Span& a, const Span& b) {
  EXPECT_EQ(std::vector<double>({a.lux_min, a.lux_max, a.z_min_mm, a.z_max_mm}),
            std::vector<double>({b.lux_min, b.lux_max, b.z_min_mm, b.z_max_mm}));
  EXPECT_EQ(std::vector<double>({a.x_min_mm, a.x_max_mm, a.y_min_mm, a.y_max_mm}),
            std::vector<double>({b.x_min_mm, b.x_max_mm, b.y_min_mm, b.y_max_mm}));
  EXPECT_EQ(std::vector<double>({a.u_min, a.u_max, a.v_min, a.v_max}),
            std::vector<double>({b.u_min, b.u_max, b.v_min, b.v_max}));
}

inline void ExpectSameFit(const LinearFit& a, const LinearFit& b) {
  const Coefficients &x = a.coef, &y = b.coef;
  EXPECT_EQ(std::vector<double>({x.intercept, x.x, x.y, x.z, x.lux, x.z2, x.lux_z}),
            std::vector<double>({y.intercept, y.x, y.y, y.z, y.lux, y.z2, y.lux_z}));
  EXPECT_EQ(a.dropped_features, b.dropped_features);
  ExpectSameSpan(a.span, b.span);
  ExpectSameFigures(a.figures, b.figures);
}

inline void ExpectSameFit(const std::optional<LinearFit>& a,
                          const std::optional<LinearFit>& b) {
  ASSERT_EQ(a.has_value(), b.has_value());
  if (a) ExpectSameFit(*a, *b);
}

inline void ExpectSameEdge(const EdgeCheck& a, const EdgeCheck& b) {
  EXPECT_EQ(a.held_out, b.held_out);
  EXPECT_EQ(a.covered, b.covered);
  EXPECT_EQ(a.tested, b.tested);
  EXPECT_EQ(a.passed, b.passed);
  EXPECT_EQ(a.reach, b.reach);
}

inline void ExpectSameEdges(const Edges& a, const Edges& b) {
  ASSERT_EQ(a.checked, b.checked);
  if (!a.checked) return;
  ExpectSameEdge(a.low, b.low);
  ExpectSameEdge(a.high, b.high);
}

inline void ExpectSameRange(const RangeModel& a, const RangeModel& b) {
  SCOPED_TRACE("range " + std::to_string(a.index));
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.lux_lo, b.lux_lo);
  EXPECT_EQ(a.lux_hi, b.lux_hi);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.skipped_reason, b.skipped_reason);
  EXPECT_EQ(a.fallback, b.fallback);
  ExpectSameFit(a.fit, b.fit);
  ExpectSameFit(a.x_fit, b.x_fit);
  ExpectSameFit(a.y_fit, b.y_fit);
  ExpectSameEdges(a.lux_edges, b.lux_edges);
  ExpectSameEdges(a.z_edges, b.z_edges);
}

inline void ExpectSameGroups(const std::vector<CoverageGroup>& a,
                             const std::vector<CoverageGroup>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].label, b[i].label);
    EXPECT_EQ(a[i].lo, b[i].lo);
    EXPECT_EQ(a[i].hi, b[i].hi);
    EXPECT_EQ(a[i].count, b[i].count);
    EXPECT_EQ(a[i].coverage, b[i].coverage);
    EXPECT_EQ(a[i].mean_half_width_mm, b[i].mean_half_width_mm);
  }
}

inline void ExpectSameScaleCandidate(const ScaleCandidate& a, const ScaleCandidate& b) {
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.coverage, b.coverage);
  EXPECT_EQ(a.mean_half_width_mm, b.mean_half_width_mm);
  EXPECT_EQ(a.mean_interval_score_mm, b.mean_interval_score_mm);
  ExpectSameGroups(a.by_depth, b.by_depth);
  EXPECT_EQ(a.valid, b.valid);
  EXPECT_EQ(a.chosen, b.chosen);
}

inline void ExpectSameInterval(const IntervalCalibration& a,
                               const IntervalCalibration& b) {
  EXPECT_EQ(a.scale.kind, b.scale.kind);
  EXPECT_EQ(a.scale.intercept, b.scale.intercept);
  EXPECT_EQ(a.scale.slope, b.scale.slope);
  EXPECT_EQ(a.scale.floor, b.scale.floor);
  EXPECT_EQ(a.abs_residuals, b.abs_residuals);
  EXPECT_EQ(a.count, b.count);
  EXPECT_EQ(a.score_rms, b.score_rms);
  EXPECT_EQ(a.confidence, b.confidence);
  EXPECT_EQ(a.coverage, b.coverage);
  ExpectSameGroups(a.by_depth, b.by_depth);
  ExpectSameGroups(a.by_range, b.by_range);
  ASSERT_EQ(a.scale_candidates.size(), b.scale_candidates.size());
  for (size_t i = 0; i < a.scale_candidates.size(); ++i)
    ExpectSameScaleCandidate(a.scale_candidates[i], b.scale_candidates[i]);
  EXPECT_EQ(a.required_coverage, b.required_coverage);
  EXPECT_EQ(a.stops, b.stops);
}

inline void ExpectSameCandidate(const Candidate& a, const Candidate& b) {
  SCOPED_TRACE(std::string("candidate ") + MethodName(a.method));
  EXPECT_EQ(a.method, b.method);
  EXPECT_EQ(a.boundaries, b.boundaries);
  EXPECT_EQ(a.features, b.features);
  EXPECT_EQ(a.shrink, b.shrink);
  ExpectSameFigures(a.in_sample, b.in_sample);
  ExpectSameFigures(a.holdout, b.holdout);
  ExpectSameFigures(a.nested, b.nested);
  EXPECT_EQ(a.stops, b.stops);
  EXPECT_EQ(a.chosen, b.chosen);
  EXPECT_EQ(a.served, b.served);
}

inline void ExpectSameSummary(const MethodSummary& a, const MethodSummary& b) {
  EXPECT_EQ(a.method, b.method);
  EXPECT_EQ(a.features, b.features);
  EXPECT_EQ(a.boundaries, b.boundaries);
  ExpectSameFigures(a.nested, b.nested);
  EXPECT_EQ(a.stops, b.stops);
  EXPECT_EQ(a.not_compared, b.not_compared);
}

inline void ExpectSameLateral(const Lateral& a, const Lateral& b) {
  EXPECT_EQ(a.corrected, b.corrected);
  EXPECT_EQ(a.note, b.note);
  ExpectSameFigures(a.in_sample, b.in_sample);
  ExpectSameFigures(a.holdout, b.holdout);
  ExpectSameInterval(a.interval, b.interval);
}

inline void ExpectSameHoldout(const Holdout& a, const Holdout& b) {
  EXPECT_EQ(a.scheme, b.scheme);
  EXPECT_EQ(a.folds, b.folds);
  ExpectSameFigures(a.raw, b.raw);
  ExpectSameFigures(a.simple, b.simple);
  ExpectSameFigures(a.ranged, b.ranged);
  ExpectSameFigures(a.nested, b.nested);
}

inline void ExpectSameOrigin(const std::optional<Origin>& a,
                             const std::optional<Origin>& b) {
  ASSERT_EQ(a.has_value(), b.has_value());
  if (!a) return;
  EXPECT_EQ(a->camera_id, b->camera_id);
  EXPECT_EQ(a->version, b->version);
  EXPECT_EQ(a->server_build, b->server_build);
  EXPECT_EQ(a->trained_at_unix, b->trained_at_unix);
  EXPECT_EQ(a->imported_at_unix, b->imported_at_unix);
}

inline void ExpectSameSupport(const std::vector<FeatureSupport>& a,
                              const std::vector<FeatureSupport>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].name, b[i].name);
    EXPECT_EQ(a[i].identifiable, b[i].identifiable);
    EXPECT_EQ(a[i].span, b[i].span);
    EXPECT_EQ(a[i].scatter, b[i].scatter);
    EXPECT_EQ(a[i].note, b[i].note);
  }
}

// What serves: identity, ranges and figures.
inline void ExpectSameServing(const ModelVersion& a, const ModelVersion& b) {
  EXPECT_EQ(a.camera_id, b.camera_id);
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.trained_at_unix, b.trained_at_unix);
  EXPECT_EQ(a.run_ids, b.run_ids);
  EXPECT_EQ(a.server_build, b.server_build);
  ExpectSameOrigin(a.origin, b.origin);
  ExpectSameSupport(a.feature_support, b.feature_support);
  EXPECT_EQ(a.method, b.method);
  EXPECT_EQ(a.light_ranges.boundaries(), b.light_ranges.boundaries());
  EXPECT_EQ(a.features, b.features);
  EXPECT_EQ(a.sample_count, b.sample_count);
  ASSERT_EQ(a.ranges.size(), b.ranges.size());
  for (size_t i = 0; i < a.ranges.size(); ++i) ExpectSameRange(a.ranges[i], b.ranges[i]);
  ExpectSameFit(a.simple, b.simple);
  ExpectSameFigures(a.raw, b.raw);
  ExpectSameFigures(a.ranged, b.ranged);
  ExpectSameHoldout(a.holdout, b.holdout);
}

// What judged it: candidates, methods, lateral corrections and the interval.
inline void ExpectSameVersion(const ModelVersion& a, const ModelVersion& b) {
  ExpectSameServing(a, b);
  ASSERT_EQ(a.candidates.size(), b.candidates.size());
  for (size_t i = 0; i < a.candidates.size(); ++i)
    ExpectSameCandidate(a.candidates[i], b.candidates[i]);
  ASSERT_EQ(a.methods.size(), b.methods.size());
  for (size_t i = 0; i < a.methods.size(); ++i)
    ExpectSameSummary(a.methods[i], b.methods[i]);
  ExpectSameLateral(a.lateral_x, b.lateral_x);
  ExpectSameLateral(a.lateral_y, b.lateral_y);
  ExpectSameInterval(a.interval, b.interval);
  EXPECT_EQ(a.quarantined, b.quarantined);
}

inline Figures Figs(size_t samples, double mae_mm) {
  return {samples, 0.9989, mae_mm, mae_mm * 1.25, 97.5};
}

inline std::vector<CoverageGroup> ByDepth() {
  return {{"near [220, 500) mm", 220, 500, 14, 13.0 / 14, 3.5},
          {"middle [500, 780) mm", 500, 780, 14, 1, 6.25},
          {"far [780, 1060] mm", 780, 1060, 13, 12.0 / 13, 9.75}};
}

// Light ranges to infinity: the last group's hi is infinite.
inline std::vector<CoverageGroup> ByRange() {
  return {{"0 [0, 120) lux", 0, 120, 15, 14.0 / 15, 4.5},
          {"1 [120, 240) lux", 120, 240, 4, 0.75, 7},
          {"2 [240, inf) lux", 240, kInf, 22, 1, 8.25}};
}

// Every scale kind a candidate, the depth scale chosen.
inline IntervalCalibration Interval() {
  IntervalCalibration ic;
  ic.scale = {ScaleKind::kDepth, 0.4, 0.0012, 0.1};
  ic.abs_residuals = {0.5, 1.25, 2.5, 4, 8.5};
  ic.count = 41;
  ic.score_rms = 2.75;
  ic.confidence = 0.95;
  ic.coverage = 39.0 / 41;
  ic.by_depth = ByDepth();
  ic.by_range = ByRange();
  for (ScaleKind kind : kScaleKinds) {
    const double k = static_cast<int>(kind);
    ic.scale_candidates.push_back({kind,
                                   0.9 + 0.01 * k,
                                   6 - k,
                                   20 - k,
                                   {ByDepth()[0]},
                                   kind != ScaleKind::kLux,
                                   kind == ScaleKind::kDepth});
  }
  ic.required_coverage = 0.882;
  ic.stops = 41;
  return ic;
}

}  // namespace luxpose::wire::testdata
