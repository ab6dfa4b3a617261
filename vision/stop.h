// One rail stop measured from several frames: autofocus needs time to settle, so the
// first frames are dropped and the rest aggregated robustly (median, with the median
// absolute deviation as spread).
#pragma once

#include <vector>

#include "common/status.h"
#include "model/sample.h"
#include "vision/detector.h"

namespace luxpose::vision {

struct StopMeasurement {
  double x_mm = 0, y_mm = 0, z_mm = 0;
  DetectionStats stats;
};

// `detections` are those of the frames kept (after dropping), `frames` the count
// received. FAILED_PRECONDITION when the tracked marker is in none of them.
Result<StopMeasurement> AggregateStop(const std::vector<Detection>& detections,
                                      int frames);

}  // namespace luxpose::vision
