// Training: fits one model per light range plus the simple baseline, and judges both
// in-sample and by cross-validation over rail stops.
//
// Pure computation; safe to call from any thread.
#pragma once

#include <vector>

#include "common/status.h"
#include "model/model_version.h"
#include "model/sample.h"

namespace luxpose {

struct TrainOptions {
  LightRanges light_ranges = LightRanges::Default();
  // A range with fewer samples is skipped. Never below kMinSamplesFloor.
  size_t min_samples_per_range = 8;
  // Up to this many stops, hold out one stop at a time; above it, k folds of stops.
  size_t max_leave_one_out_stops = 200;
  int k_folds = 10;
};

// The model for `samples` (identity and provenance left empty). FAILED_PRECONDITION
// when no light range can be fitted, INVALID_ARGUMENT for bad options or samples.
Result<ModelVersion> TrainModel(const std::vector<Sample>& samples,
                                const TrainOptions& options);

}  // namespace luxpose
