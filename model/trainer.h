// Training: builds a model version from calibration samples, choosing its method,
// light ranges and features by held-out error.
//
// For the server's engine, tests and benchmarks. Pure computation; safe from any thread.
#pragma once

#include <optional>
#include <vector>

#include "common/status.h"
#include "model/model_version.h"
#include "model/sample.h"

namespace luxpose {

struct TrainOptions {
  // The camera's fixed boundaries: the "fixed" method's light ranges.
  LightRanges light_ranges = LightRanges::Default();
  // Forces a method or a feature set; unset, each is chosen by held-out error.
  std::optional<Method> method;
  std::optional<FeatureSet> features;
  // The automatic search tries 1 to this many light ranges.
  int max_ranges = 4;
  // A method or feature set with more coefficients is chosen only when it lowers the
  // held-out MAE by more than this fraction of the simpler one's; so is another range.
  double parsimony_margin = 0.05;
  // The confidence whose held-out coverage the version reports.
  double confidence = 0.95;
  // Force the interval's scale; unset: the narrowest valid by interval score.
  std::optional<ScaleKind> interval_scale;
  // The boundary search evaluates at most about this many rows (every k-th row); all
  // rows still go into every fit and every reported figure.
  size_t max_search_rows = 2000;
  // At most this many candidate cuts (midpoints between observed lux values, thinned
  // by quantile when there are more).
  size_t max_cuts = 40;
  // x or y is corrected only when its true value spans more than this in the runs.
  double lateral_min_span_mm = 1.0;
  // A range with fewer samples is skipped. Never below kMinSamplesFloor.
  size_t min_samples_per_range = 8;
  // Up to this many stops, hold out one stop at a time; above it, k folds of stops.
  size_t max_leave_one_out_stops = 200;
  // ... and up to this many samples: the nested search refits every range without every
  // fold, so its cost grows with samples times folds.
  size_t max_leave_one_out_samples = 20000;
  int k_folds = 10;
};

// What a training predicted for each of its samples (NaN where a model could not
// predict it), for the calibration report.
struct TrainingTrace {
  // The published simple regression and the per-range model with the fixed boundaries
  // (linear features): in-sample and held out by stop.
  std::vector<double> simple_z, simple_holdout_z;
  std::vector<double> ranged_z, ranged_holdout_z;
  std::vector<int> ranged_range;
  // The served method as a whole procedure, its choices redone without each fold (the
  // residuals that calibrate the intervals).
  std::vector<double> served_holdout_z;
  std::vector<int> served_range;
};

// The model for `samples` (identity and provenance left empty), and its predictions of
// every sample into `trace` when not null. Fits every candidate (simple, the camera's
// fixed light ranges, searched light ranges; each with every feature set), judges each
// in-sample, held out by rail stop and by nested cross-validation, and builds the
// version from the winner, with x and y corrections where the runs moved them and
// calibrated prediction intervals. FAILED_PRECONDITION when no light range can be
// fitted, INVALID_ARGUMENT for bad options or samples.
Result<ModelVersion> TrainModel(const std::vector<Sample>& samples,
                                const TrainOptions& options,
                                TrainingTrace* trace = nullptr);

}  // namespace luxpose
