#include "vision/stop.h"

#include <algorithm>
#include <cmath>

#include "model/median.h"
#include "vision/settle.h"

namespace luxpose::vision {

Result<StopMeasurement> AggregateStop(const std::vector<Detection>& detections,
                                      int frames, Settling settling) {
  std::vector<double> all_z;
  int rejected = 0;
  for (const Detection& d : detections) {
    rejected += d.rejected_candidates;
    const MarkerPose* m = d.FirstTracked();
    all_z.push_back(m ? m->z_mm : NAN);
  }
  SettledFrames settled;
  if (settling == Settling::kFind) {
    settled = FindSettledFrames(all_z);
  } else {
    for (double z : all_z) settled.used.push_back(!std::isnan(z));
  }
  std::vector<double> x, y, z, reprojection, ambiguity;
  for (size_t i = 0; i < detections.size(); ++i) {
    if (!settled.used[i]) continue;
    const MarkerPose* m = detections[i].FirstTracked();
    x.push_back(m->x_mm);
    y.push_back(m->y_mm);
    z.push_back(m->z_mm);
    reprojection.push_back(m->reprojection_px);
    ambiguity.push_back(m->ambiguity);
  }
  if (z.empty()) {
    return FailedPrecondition("tracked marker not found in any of the " +
                              std::to_string(detections.size()) + " frames used (" +
                              std::to_string(frames) + " received, " +
                              std::to_string(rejected) + " candidates rejected)");
  }
  StopMeasurement s;
  s.x_mm = Median(x);
  s.y_mm = Median(y);
  s.z_mm = Median(z);
  s.stats.frames = frames;
  s.stats.frames_used = static_cast<int32_t>(detections.size()) - settled.first;
  s.stats.frames_found = static_cast<int32_t>(z.size()) + settled.outliers;
  s.stats.frames_outliers = settled.outliers;
  s.stats.x_spread_mm = MedianAbsoluteDeviation(x, s.x_mm);
  s.stats.y_spread_mm = MedianAbsoluteDeviation(y, s.y_mm);
  s.stats.z_spread_mm = MedianAbsoluteDeviation(z, s.z_mm);
  s.stats.reprojection_px = Median(reprojection);
  s.stats.ambiguity = Median(ambiguity);
  return s;
}

}  // namespace luxpose::vision
