// Intrinsics calibration from views of a printed board (see board_image.h): ChArUco
// through OpenCV 4.6's cv::aruco::calibrateCameraCharuco, a chessboard through
// cv::calibrateCamera. The camera matrix and OpenCV's 5-term distortion.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "common/status.h"
#include "model/camera.h"
#include "vision/board_image.h"

namespace luxpose::vision {

struct CalibrationView {
  std::string name;  // for messages: the file it came from
  cv::Mat gray;      // 8-bit
};

struct ViewFit {
  std::string name;
  int corners = 0;      // board corners found
  bool used = false;    // enough corners to take part
  double error_px = 0;  // RMS reprojection error of its corners (used views)
};

struct IntrinsicsFit {
  Intrinsics intrinsics;       // image size of the views
  double rms_px = 0;           // over every corner of every used view
  std::vector<ViewFit> views;  // in the order given
  int views_used = 0;
};

// A view takes part with at least kMinBoardCorners corners (ChArUco; a chessboard's
// corners are found all or none); a calibration needs kMinCalibrationViews such views.
inline constexpr int kMinBoardCorners = 6;
inline constexpr int kMinCalibrationViews = 4;

// INVALID_ARGUMENT for a bad board, views of different sizes, or too few views with
// enough corners (the message says how many each view had).
Result<IntrinsicsFit> CalibrateIntrinsics(const BoardSpec& board,
                                          const std::vector<CalibrationView>& views);

}  // namespace luxpose::vision
