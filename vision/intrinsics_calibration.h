// Intrinsics calibration from views of a printed board (see board_image.h): the corners
// of a ChArUco board (OpenCV 4.6's cv::aruco) or a chessboard, fitted by
// cv::calibrateCamera. The camera matrix and OpenCV's 5-term distortion (k3 may be held
// at 0, or the rational model's 8 terms fitted) with each term's standard deviation, and
// the terms the views do not determine; or the fisheye model's 4 terms through
// cv::fisheye::calibrate. Refused when the fit is no calibration. Pure: no I/O.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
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

// The standard deviation of each fitted term, OpenCV's estimate from the fit's Jacobian
// and residuals (cv::calibrateCamera's stdDeviationsIntrinsics, Python's
// calibrateCameraExtended); 0 for a term held fixed.
struct IntrinsicsStdDev {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::vector<double> distortion;  // term for term as Intrinsics::distortion
};

struct IntrinsicsFit {
  Intrinsics intrinsics;       // image size of the views
  double rms_px = 0;           // over every corner of every used view
  std::vector<ViewFit> views;  // in the order given
  int views_used = 0;
  // None for the fisheye model: cv::fisheye::calibrate gives no standard deviations.
  std::optional<IntrinsicsStdDev> std_dev;
  // DistortionWarning() of each of IllDeterminedTerms(); empty when the views determine
  // every term.
  std::vector<std::string> warnings;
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

// A distortion term fitted but not determined by the views: its standard deviation is
// at least kIllDeterminedShare of its value (a value of at least kNegligibleTerm; below,
// the term does not matter) or at least kIllDeterminedStdDev outright; or k3 of OpenCV's
// 5-term model beyond kRunawayK3 (a real lens's k3 is a few tenths at most; a larger one
// is k3 trading against k1 and k2 on views that do not reach the image's corners).
inline constexpr double kIllDeterminedShare = 0.5;
inline constexpr double kNegligibleTerm = 1e-3;
inline constexpr double kIllDeterminedStdDev = 0.1;
inline constexpr double kRunawayK3 = 0.5;

struct IllDeterminedTerm {
  std::string name;  // OpenCV's: k1 k2 p1 p2 k3, k4 k5 k6 of the rational model
  double value = 0;
  double std_dev = 0;
  // Why; one or more of the three above.
  bool comparable = false;  // std_dev at least kIllDeterminedShare of value
  bool large = false;       // std_dev at least kIllDeterminedStdDev
  bool runaway_k3 = false;  // beyond kRunawayK3
  bool k3_free = false;     // k3 was fitted: holding it at 0 (--fix-k3) may settle this
};

// The ill-determined terms of a fit of OpenCV's model (not the fisheye one), in
// OpenCV's order; a term held fixed (standard deviation 0) never is.
std::vector<IllDeterminedTerm> IllDeterminedTerms(const Intrinsics& fitted,
                                                  const IntrinsicsStdDev& std_dev);

// What a user reads about `term`: its value, standard deviation and why it is not
// determined, and what to do (--fix-k3, views with the board at the image's edges and
// corners).
std::string DistortionWarning(const IllDeterminedTerm& term);

// INVALID_ARGUMENT for a bad board, views of different sizes, too few views with enough
// corners (the message says how many each view had), or a fit that is no calibration
// (the message gives its RMS and focal lengths and the likely cause: the board's
// geometry given does not match the printed one).
Result<IntrinsicsFit> CalibrateIntrinsics(const BoardSpec& board,
                                          const std::vector<CalibrationView>& views,
                                          const LensModelChoice& lens = {});

}  // namespace luxpose::vision
