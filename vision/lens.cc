#include "vision/lens.h"

#include <opencv2/calib3d.hpp>

namespace luxpose::vision {

Lens Lens::Of(const Intrinsics& in) {
  Lens lens;
  lens.camera_matrix =
      (cv::Mat_<double>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
  if (!in.distortion.empty())
    lens.distortion = cv::Mat(in.distortion, true).reshape(1, 1);
  lens.fisheye = in.model == DistortionModel::kFisheye;
  return lens;
}

Result<Lens> Lens::ForFrame(const Intrinsics& in, cv::Size size) {
  LUXPOSE_ASSIGN_OR_RETURN(Intrinsics scaled,
                           IntrinsicsForSize(in, size.width, size.height));
  return Of(scaled);
}

int Lens::SolveSquare(const std::vector<cv::Point3d>& object,
                      const std::vector<cv::Point2d>& image, std::vector<cv::Mat>& rvecs,
                      std::vector<cv::Mat>& tvecs, cv::Mat& errors) const {
  if (!fisheye) {
    return cv::solvePnPGeneric(object, image, camera_matrix, distortion, rvecs, tvecs,
                               false, cv::SOLVEPNP_IPPE_SQUARE, cv::noArray(),
                               cv::noArray(), errors);
  }
  std::vector<cv::Point2d> ideal;
  cv::fisheye::undistortPoints(image, ideal, camera_matrix, distortion, cv::noArray(),
                               camera_matrix);
  return cv::solvePnPGeneric(object, ideal, camera_matrix, cv::noArray(), rvecs, tvecs,
                             false, cv::SOLVEPNP_IPPE_SQUARE, cv::noArray(),
                             cv::noArray(), errors);
}

}  // namespace luxpose::vision
