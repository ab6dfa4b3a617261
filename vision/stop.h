// One rail stop measured from several frames: autofocus needs time to settle, so the
// unsettled first frames are left out (found by FindSettledFrames, or a fixed number
// dropped by the client) and the rest aggregated robustly (median, with the median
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

enum class Settling {
  kFind,  // the settled tail and its outliers found from the poses (FindSettledFrames)
  kNone,  // every frame given is used: the client dropped the unsettled ones itself
};

// `detections` are those of the frames kept (after any the client dropped), in order;
// `frames` the count received. FAILED_PRECONDITION when the tracked marker is in none.
Result<StopMeasurement> AggregateStop(const std::vector<Detection>& detections,
                                      int frames, Settling settling);

}  // namespace luxpose::vision
