// FlipGate: keeps each marker's orientation continuous across a video stream. A planar
// marker seen nearly head-on, small or blurred, has two poses that reproject almost
// equally well (IPPE square's two solutions, mirror images about the line of sight);
// which one wins can change from one frame to the next, and the marker's orientation
// flips (and its position moves a little). When a frame's pose is ambiguous
// (ambiguity >= kAmbiguous) and the other solution's orientation is nearer the marker's
// orientation in the last frame, the gate takes the other solution, before the stream's
// One Euro filter smooths. Clear poses pass as they are and set the reference.
//
// One per stream (inside MarkerTracker); not thread-safe.
#pragma once

#include <map>
#include <opencv2/core.hpp>

#include "vision/detector.h"

namespace luxpose::vision {

class FlipGate {
 public:
  // Best over other reprojection error. Measured on rig streams (vision/tracker_test):
  // a 40 px marker's flips come with ratios from about 0.2 up, and a large turned
  // marker's clear poses stay below it.
  static constexpr double kAmbiguous = 0.2;

  // Switches the flipped markers of `d` to their other solution (marking them
  // flip_corrected) and remembers every marker's orientation; returns how many it
  // switched. Markers not seen in `d` are forgotten.
  int Apply(Detection& d);

  // The angle between two rotations given as Rodrigues vectors, in degrees.
  static double AngleDeg(const double a[3], const double b[3]);

 private:
  std::map<int, cv::Vec3d> last_;
};

}  // namespace luxpose::vision
