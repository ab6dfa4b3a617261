// Intrinsics calibration from views of a printed board (see board_image.h): ChArUco
// through OpenCV 4.6's cv::aruco::calibrateCameraCharuco, a chessboard through
// cv::calibrateCamera. The camera matrix and OpenCV's 5-term distortion (k3 may be held
// at 0, or the rational model's 8 terms fitted), or the fisheye model's 4 terms through
// cv::fisheye::calibrate; refused when the fit is no calibration.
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

// The lens model fitted: OpenCV's 5 terms (k1 k2 p1 p2 k3) by default; k3 held at 0 for
// a lens where it runs away on views that do not reach the image's corners; the
// rational model's 8 terms for a wide lens; the fisheye model's 4 (k1 k2 k3 k4 of
// cv::fisheye, ROS's equidistant) for a lens of 120 degrees and more. One at most.
struct LensModelChoice {
  bool fix_k3 = false;
  bool rational = false;
  bool fisheye = false;
};

// A fit is a calibration only with an RMS reprojection error of at most kMaxFitRmsPx
// and focal lengths within kFocalRange times the image's larger side (fields of view
// from about 3 to 160 degrees), fx and fy within 2x of each other.
inline constexpr double kMaxFitRmsPx = 1.0;
inline constexpr double kFocalRange[2] = {0.1, 20.0};

// INVALID_ARGUMENT for a bad board, views of different sizes, too few views with enough
// corners (the message says how many each view had), or a fit that is no calibration
// (the message gives its RMS and focal lengths and the likely cause: the board's
// geometry given does not match the printed one).
Result<IntrinsicsFit> CalibrateIntrinsics(const BoardSpec& board,
                                          const std::vector<CalibrationView>& views,
                                          const LensModelChoice& lens = {});

}  // namespace luxpose::vision
