// A model version: the corrections of one camera from one training (the candidate
// that serves, fitted per light range), the simple-regression baseline, every candidate
// with the figures that judge it, and the calibration of its prediction intervals.
//
// Immutable once built: the server shares it between request threads behind a
// shared_ptr<const ModelVersion>.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "model/edge_checks.h"
#include "model/features.h"
#include "model/identifiability.h"
#include "model/interval_scale.h"
#include "model/light_ranges.h"
#include "model/regression.h"

namespace luxpose {

struct RangeModel {
  int index = 0;
  double lux_lo = 0;
  double lux_hi = 0;
  // Samples of the training set that fall into the range.
  size_t samples = 0;
  // Set when the range could not be fitted, with the reason; `fit` is then empty,
  // unless `fallback`: then `fit` is the one-range fit of the same features.
  std::string skipped_reason;
  bool fallback = false;
  std::optional<LinearFit> fit;
  // Corrections of x and y, set when the training runs varied them (see Lateral).
  std::optional<LinearFit> x_fit;
  std::optional<LinearFit> y_fit;
  // How far beyond the fit's trained lux and measured z the range answers (see
  // model/edge_checks.h).
  Edges lux_edges;
  Edges z_edges;

  // The light and measured z the range answers in: the fit's trained span, widened
  // where an edge check passed. Only for a fitted range.
  double AnswersLuxFrom() const {
    return lux_edges.checked && lux_edges.low.passed ? lux_edges.low.reach
                                                     : fit->span.lux_min;
  }
  double AnswersLuxTo() const {
    return lux_edges.checked && lux_edges.high.passed ? lux_edges.high.reach
                                                      : fit->span.lux_max;
  }
  double AnswersZFrom() const {
    return z_edges.checked && z_edges.low.passed ? z_edges.low.reach : fit->span.z_min_mm;
  }
  double AnswersZTo() const {
    return z_edges.checked && z_edges.high.passed ? z_edges.high.reach
                                                  : fit->span.z_max_mm;
  }
};

// How a version chooses its light ranges: none (one range for all lux), the camera's
// fixed boundaries, those with a fallback (a range with too few samples is served by
// the one-range fit of the same features), or boundaries searched by held-out error.
// Or the camera's boundaries with every range's slopes shrunk toward the one-range fit,
// the strength chosen by held-out error.
enum class Method {
  kSimple = 0,
  kFixed = 1,
  kAuto = 2,
  kFixedFallback = 3,
  kFixedShrunk = 4
};
// "simple", "fixed", "auto", "fixed-fallback", "fixed-shrunk".
const char* MethodName(Method m);
// INVALID_ARGUMENT unless one of those names.
Result<Method> ParseMethod(const std::string& name);

// One way to correct a camera, fitted and judged at training.
struct Candidate {
  Method method = Method::kSimple;
  std::vector<double> boundaries;
  FeatureSet features;
  // fixed-shrunk: the strength chosen on all the data (see SolveShrunk); 0 otherwise.
  double shrink = 0;
  // In-sample; held out by stop with these boundaries and features; and nested, with
  // the boundary search redone inside every fold (for simple and fixed nothing is
  // chosen, so nested is the held-out figure).
  Figures in_sample;
  Figures holdout;
  Figures nested;
  size_t stops = 0;  // the stops its nested figures were judged on
  // The features this method picks on all the data (held-out MAE, parsimony rule).
  bool chosen = false;
  bool served = false;
};

// A method as a whole procedure: its feature choice (and for auto its boundaries) redone
// inside every fold; `nested` is what ranks the methods.
struct MethodSummary {
  Method method = Method::kSimple;
  FeatureSet features;  // chosen on all the data
  std::vector<double> boundaries;
  Figures nested;
  // The stops its nested figures were judged on, and why it was not compared with the
  // others when it was judged on fewer stops than some (empty when compared).
  size_t stops = 0;
  std::string not_compared;
};

// The held-out coverage of the samples in one part of the data: a third of the depth
// span (by true z), or a light range of the served model.
struct CoverageGroup {
  std::string label;      // "near [220, 500) mm", "0 [0, 100) lux"
  double lo = 0, hi = 0;  // true z in mm, or lux (hi may be infinite)
  size_t count = 0;
  double coverage = 0;            // a fraction; 0 when count is 0
  double mean_half_width_mm = 0;  // of the intervals that judged them
};

// One scale an interval could follow, judged like the served one: each stop by the
// scale and quantile calibrated without it.
struct ScaleCandidate {
  ScaleKind kind = ScaleKind::kConstant;
  double coverage = 0;
  // Both 0 when some stop had no finite interval under this scale (it is then not
  // valid): never infinite.
  double mean_half_width_mm = 0;
  // Mean interval (Winkler) score, mm: the width plus 2 / (1 - confidence) times the
  // miss of every residual outside; lower is better, and wide or missing both cost.
  double mean_interval_score_mm = 0;
  std::vector<CoverageGroup> by_depth;
  // Its coverage, overall and in every depth third, is within binomial noise of the
  // confidence (see IntervalCalibration::required_coverage).
  bool valid = false;
  bool chosen = false;
};

struct IntervalCalibration {
  // How the interval's width follows the measurement; constant for versions from before.
  IntervalScale scale;
  // Sorted ascending; at most kMaxStored order statistics of the `count` held-out
  // residuals normalized by the scale (|residual| / scale, in mm), evenly spaced by rank
  // and always including the smallest and the largest.
  std::vector<double> abs_residuals;
  size_t count = 0;
  // Root mean square of the normalized residuals (mm): times the scale, the standard
  // deviation of an answer. 0 for versions from before (then taken from abs_residuals).
  double score_rms = 0;
  // Held-out coverage of the `confidence` interval: each stop judged by the interval
  // calibrated without it.
  double confidence = 0;
  double coverage = 0;
  // The same coverage within each third of the depth span, and each light range.
  std::vector<CoverageGroup> by_depth;
  std::vector<CoverageGroup> by_range;
  static constexpr size_t kMaxGroups = 16;
  // Every scale tried, simplest first, and the coverage a valid one had to reach
  // overall (the thirds: the same noise on a third of the stops).
  std::vector<ScaleCandidate> scale_candidates;
  double required_coverage = 0;
  size_t stops = 0;  // the stops the residuals come from

  static constexpr size_t kMaxStored = 1001;
  // Residuals beyond this many are thinned to every k-th (in row order) first; `count`
  // is then the number kept.
  static constexpr size_t kMaxResiduals = 100000;
};

// The correction of x or y: fitted when the training runs moved the marker along that
// axis, passed through otherwise. `note` says which and why.
struct Lateral {
  bool corrected = false;
  std::string note;
  Figures in_sample;
  Figures holdout;
  IntervalCalibration interval;  // of the corrected axis, when corrected
};

// Cross-validated figures: each stop predicted by models fitted without it.
struct Holdout {
  std::string scheme;
  int folds = 0;
  Figures raw;
  Figures simple;
  // Over the held-out samples whose range could be refitted without them.
  Figures ranged;
  // The served method as a whole procedure, its choices redone in every fold.
  Figures nested;
};

// Where an imported version was trained.
struct Origin {
  std::string camera_id;
  int64_t version = 0;
  std::string server_build;
  int64_t trained_at_unix = 0;
  int64_t imported_at_unix = 0;
};

struct ModelVersion {
  // Identity and provenance, set by whoever stores the version.
  std::string camera_id;
  int64_t version = 0;
  int64_t trained_at_unix = 0;
  std::vector<int64_t> run_ids;
  std::string server_build;
  // Set for a version imported from another server.
  std::optional<Origin> origin;

  // What the runs moved beyond noise (x, y, z, lux): unless the training forced its
  // features, no candidate uses one they did not.
  std::vector<FeatureSupport> feature_support;
  // What looked wrong with the training samples (see model/scale_check.h); empty when
  // nothing did.
  std::vector<std::string> warnings;

  // What serves: the method, its light ranges and features, and a fit per range.
  Method method = Method::kFixed;
  LightRanges light_ranges;
  FeatureSet features;
  size_t sample_count = 0;
  std::vector<RangeModel> ranges;
  // The published simple regression (one range, x, y, z, lux), the baseline.
  LinearFit simple;
  // In-sample figures of the raw tracker over all samples.
  Figures raw;
  // In-sample figures of the served correction over the samples of fitted ranges.
  Figures ranged;
  Holdout holdout;

  std::vector<Candidate> candidates;
  std::vector<MethodSummary> methods;
  Lateral lateral_x;
  Lateral lateral_y;
  IntervalCalibration interval;

  // Why this stored version serves nothing, "" when it is sound: it could not be read
  // whole, or it failed CheckVersion (model/version_checks.h). A quarantined version
  // keeps only its identity and provenance (see Quarantined); Correct refuses it.
  std::string quarantined;
};

// A stand-in for a stored version that cannot serve: `identity`'s camera, number,
// training time, runs, build and origin, one unfitted range, and `reason` (at most
// 512 bytes kept).
ModelVersion Quarantined(const ModelVersion& identity, const std::string& reason);

// Where in the image any of the version's runs saw the marker: the union of its fitted
// ranges' x/z and y/z spans (the other fields are left empty); unbounded when a range
// lacks one (a version from before image spans).
Span ImageSpanOf(const ModelVersion& v);

// A version shared read-only between its users (it is immutable once made).
using ModelHandle = std::shared_ptr<const ModelVersion>;

}  // namespace luxpose
