// The settled frames of one rail stop. A camera refocuses and re-exposes after the rail
// stops, so a stop's first frames read a pose that drifts until it settles; a detector
// also misreads a frame now and then. Both are left out of the stop's median.
#pragma once

#include <vector>

namespace luxpose::vision {

struct SettledFrames {
  // Frames before `first` are unsettled: from it on, the poses agree.
  int first = 0;
  // Per frame: in the settled tail, found, and within tolerance of the tail's median.
  std::vector<bool> used;
  int outliers = 0;  // found in the settled tail but outside the tolerance
};

// `z_mm` per frame in order, NaN where the marker was not found. The tail's median and
// spread are taken over the later half of the frames found; a frame agrees when it is
// within max(4 standard deviations (from the median absolute deviation), 0.2% of the
// median, 0.5 mm) of that median. The settled tail starts at the earliest agreeing
// frame from which at most a quarter of the frames found disagree. With fewer than
// three frames found, every frame found is used.
SettledFrames FindSettledFrames(const std::vector<double>& z_mm);

}  // namespace luxpose::vision
