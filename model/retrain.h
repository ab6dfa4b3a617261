// Retraining a stored version: the training options that redo its training the same
// way, on the same samples (for the calibration report).
//
// For the server's engine and tests. Pure; safe to call from any thread.
#pragma once

#include <cstddef>

#include "common/status.h"
#include "model/model_version.h"
#include "model/trainer.h"

namespace luxpose {

// The options that retrain version `m` as it was trained: its fixed boundaries and what
// it forced (one method, one feature set) are read from its candidates; a version
// without candidates (an older one) forces its own ranges, method and features. The
// confidence is its interval's (kDefaultConfidence when it has none), and
// `min_samples_per_range` the camera's, which a version does not record.
// INVALID_ARGUMENT when the fixed boundaries it records are not valid light ranges.
Result<TrainOptions> RetrainOptionsOf(const ModelVersion& m,
                                      size_t min_samples_per_range);

}  // namespace luxpose
