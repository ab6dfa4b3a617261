// Lens: a camera's intrinsics as OpenCV takes them, for the frame size at hand.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "common/status.h"
#include "model/camera.h"

namespace luxpose::vision {

struct Lens {
  cv::Mat camera_matrix;  // 3x3, CV_64F
  cv::Mat distortion;     // 1xN, CV_64F (N = 0 for none)
  bool fisheye = false;

  // The lens of `in`, for frames of the size `in` holds for.
  static Lens Of(const Intrinsics& in);
  // For frames of `size`: scaled when its aspect ratio is that of the intrinsics
  // (see IntrinsicsForSize), INVALID_ARGUMENT for another.
  static Result<Lens> ForFrame(const Intrinsics& in, cv::Size size);

  // The pose of a planar square (IPPE_SQUARE) with `object` corners seen at `image`:
  // every solution, best first by RMS reprojection error (px). A fisheye lens's points
  // are undistorted first, and the errors measured there.
  int SolveSquare(const std::vector<cv::Point3d>& object,
                  const std::vector<cv::Point2d>& image, std::vector<cv::Mat>& rvecs,
                  std::vector<cv::Mat>& tvecs, cv::Mat& errors) const;
};

}  // namespace luxpose::vision
