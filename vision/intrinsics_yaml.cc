#include "vision/intrinsics_yaml.h"

#include <fstream>
#include <opencv2/core.hpp>
#include <sstream>

namespace luxpose::vision {

Result<Intrinsics> ParseIntrinsicsYaml(const std::string& text) {
  cv::FileStorage fs;
  try {
    if (!fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY)) {
      return InvalidArgument("intrinsics: not an OpenCV YAML/XML file");
    }
  } catch (const cv::Exception& e) {
    return InvalidArgument(std::string("intrinsics: cannot parse: ") + e.err);
  }
  cv::Mat k, d;
  fs["camera_matrix"] >> k;
  fs["distortion_coefficients"] >> d;
  if (k.empty() || k.rows != 3 || k.cols != 3) {
    return InvalidArgument("intrinsics: 'camera_matrix' is missing or not 3x3");
  }
  if (!d.empty() && d.total() != 4 && d.total() != 5 && d.total() != 8 &&
      d.total() != 12 && d.total() != 14) {
    return InvalidArgument("intrinsics: 'distortion_coefficients' has " +
                           std::to_string(d.total()) +
                           " terms; accepted: 4, 5, 8, 12 or 14");
  }
  k.convertTo(k, CV_64F);
  Intrinsics in;
  in.fx = k.at<double>(0, 0);
  in.fy = k.at<double>(1, 1);
  in.cx = k.at<double>(0, 2);
  in.cy = k.at<double>(1, 2);
  if (!d.empty()) {
    d.convertTo(d, CV_64F);
    d = d.reshape(1, 1);
    if (d.total() > 5 && cv::countNonZero(d.colRange(5, static_cast<int>(d.total())))) {
      return InvalidArgument(
          "intrinsics: distortion terms beyond k3 are not supported; accepted: k1 k2 p1 "
          "p2 k3");
    }
    double* t[] = {&in.k1, &in.k2, &in.p1, &in.p2, &in.k3};
    for (int i = 0; i < 5 && i < static_cast<int>(d.total()); ++i)
      *t[i] = d.at<double>(0, i);
  }
  fs["image_width"] >> in.width;
  fs["image_height"] >> in.height;
  if (in.width <= 0 || in.height <= 0) {
    return InvalidArgument("intrinsics: 'image_width' and 'image_height' are missing");
  }
  return in;
}

Result<Intrinsics> ReadIntrinsicsYaml(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return NotFound("cannot read intrinsics file '" + path + "'");
  std::stringstream text;
  text << file.rdbuf();
  auto in = ParseIntrinsicsYaml(text.str());
  if (!in.ok()) return Status(in.status().code(), path + ": " + in.status().message());
  return in;
}

std::string IntrinsicsToYaml(const Intrinsics& in) {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  cv::Mat k = (cv::Mat_<double>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
  cv::Mat d = (cv::Mat_<double>(1, 5) << in.k1, in.k2, in.p1, in.p2, in.k3);
  fs << "image_width" << in.width << "image_height" << in.height;
  fs << "camera_matrix" << k << "distortion_coefficients" << d;
  return fs.releaseAndGetString();
}

}  // namespace luxpose::vision
