// Scale checks: whether the poses luxpose measured itself from a run's frames read
// depth and lateral position at the rail's scale.
//
// luxpose's own detector reads depth within about 2% on a correctly described camera,
// so a run whose measured depth is 1.25x the true one at every stop is a configuration
// error (the marker side or the focal length registered wrong), not a tracker error to
// correct. The two causes differ in x and y: a wrong marker side scales lateral
// position as much as depth, a wrong focal length leaves it right. Poses from another
// tracker (a CSV) are not checked: errors of 30% are normal there.
//
// Pure; safe from any thread.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "model/camera.h"
#include "model/sample.h"

namespace luxpose {

// How far measured depth or lateral position may be from the true one before the run
// is suspect: 1 +- 5%.
inline constexpr double kScaleTolerance = 0.05;
// A stop tells the lateral scale only this far off the optical axis (mm, in x or y).
inline constexpr double kMinLateralMm = 20;
// Fewer stops measured from frames give no reading.
inline constexpr size_t kMinScaleStops = 3;

// The scale of the stops measured from frames.
struct ScaleReading {
  size_t stops = 0;             // stops measured from frames
  double depth_ratio = 1;       // median of measured z / true z over them
  size_t lateral_readings = 0;  // x and y values off the axis (see kMinLateralMm)
  // Median of measured / true x and y over the stops off the axis; none with fewer
  // than kMinScaleStops of them.
  std::optional<double> lateral_ratio;
};

// The reading of the samples measured from frames (`detection` set); none with fewer
// than kMinScaleStops of them.
std::optional<ScaleReading> ReadScale(const std::vector<Sample>& samples);

// What the camera was registered with: the marker side (mm) and the focal length (px).
struct RegisteredScale {
  double marker_mm = 0;
  double focal_px = 0;
  // Where the operator sets each, written after its question in parentheses; the
  // caller names them (model/ names no tool), empty for none.
  std::string marker_where, focal_where;
};

// What `camera` was registered with; none when it has no vision config (it sends
// poses, not frames).
std::optional<RegisteredScale> RegisteredScaleOf(const Camera& camera);

// A warning naming the likely cause when the reading is off by more than
// kScaleTolerance, with the factor and the value that would fit: "measured depth is
// 1.25x the true depth ...: is the marker 40 mm, not 50?". None when it is within.
std::optional<std::string> ScaleWarning(const ScaleReading& reading,
                                        const RegisteredScale& registered);

// ReadScale and ScaleWarning together: the warnings of a set of samples (none or one).
std::vector<std::string> ScaleWarnings(const std::vector<Sample>& samples,
                                       const RegisteredScale& registered);

}  // namespace luxpose
