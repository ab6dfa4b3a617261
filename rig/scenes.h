// Frames of set pieces the detector tests and the peer benchmark share: markers of a
// given size in pixels, and markers turned away from the camera, each with the truth.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "rig/render.h"

namespace luxpose::rig {

// Eight markers of `side_px` pixels (the detected square's side) in one ideal frame of
// `scene`'s camera, ids 1..8 of its dictionary, spread over the view.
cv::Mat EightMarkersOfSide(const RigScene& scene, double side_px);

// One ideal frame of a marker turned `yaw_deg` about the vertical axis, and its truth.
struct TiltedFrame {
  cv::Mat image;
  int id = 0;
  double true_z_mm = 0;
};

// At `angle_deg`, turned either way: five ids at three places across a 1920x1080 view
// (f = 1000 px) and two depths (500, 900 mm), 60 frames, a 40 mm DICT_6X6_250 marker with
// a two-cell quiet zone (with less, bare ArUco loses markers to its
// minMarkerDistanceRate).
std::vector<TiltedFrame> TiltedFrames(int angle_deg);

// The camera TiltedFrames renders through.
RigScene TiltScene();

}  // namespace luxpose::rig
