// Board views: what a camera of known intrinsics sees of a printed calibration board
// (board_image.h) held at a range of poses. The ground truth for intrinsics
// calibration in tests and the demo.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "model/camera.h"
#include "vision/board_image.h"

namespace luxpose::rig {

struct BoardPose {
  double tilt_x_deg = 0, tilt_y_deg = 0;  // rotation about the board's own axes
  double x_mm = 0, y_mm = 0, z_mm = 500;  // the board's centre, camera frame
};

// `count` poses spread over tilts of up to +-35 degrees and distances that keep the
// board inside the frame of `in`, the same for the same arguments.
std::vector<BoardPose> SpreadBoardPoses(const Intrinsics& in,
                                        const vision::BoardSpec& board, int count);

// An 8-bit gray view of the board through `in` (its distortion included), on a grey
// background; `ideal` false adds a little blur and sensor noise from `rng`.
cv::Mat RenderBoardView(const Intrinsics& in, const vision::BoardSpec& board,
                        const BoardPose& pose, bool ideal, cv::RNG& rng);

}  // namespace luxpose::rig
