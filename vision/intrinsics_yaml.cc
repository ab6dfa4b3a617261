#include "vision/intrinsics_yaml.h"

#include <fstream>
#include <opencv2/core.hpp>
#include <sstream>

#include "vision/lens.h"

namespace luxpose::vision {
namespace {

bool TryOpen(const std::string& text, cv::FileStorage& fs, std::string* error) {
  try {
    return fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  } catch (const cv::Exception& e) {
    *error = e.err.substr(0, 200);
    return false;
  }
}

Status OpenText(const std::string& text, cv::FileStorage& fs) {
  std::string error;
  if (TryOpen(text, fs, &error)) return Status::Ok();
  // ROS writes YAML without OpenCV's directive line.
  bool plain = text.rfind("%YAML", 0) != 0 && text.rfind("<?xml", 0) != 0;
  if (plain && TryOpen("%YAML:1.0\n" + text, fs, &error)) return Status::Ok();
  const std::string expected =
      "intrinsics: not a camera calibration file; expected OpenCV's YAML or XML "
      "(camera_matrix, distortion_coefficients, image_width, image_height, as "
      "calibrate-intrinsics writes) or ROS's camera_info YAML";
  if (!error.empty()) return InvalidArgument(expected + " (the parser: " + error + ")");
  return InvalidArgument(expected);
}

// An opencv-matrix node, or ROS's {rows, cols, data}: a 1-row CV_64F matrix of its
// elements (rows and cols in *rows, *cols); empty when absent or malformed.
cv::Mat ReadMatrix(const cv::FileNode& node, int* rows, int* cols) {
  cv::Mat m;
  *rows = *cols = 0;
  if (node.empty()) return m;
  try {
    if (node.isMap() && node["data"].isSeq() && node["dt"].empty()) {
      *rows = static_cast<int>(node["rows"]);
      *cols = static_cast<int>(node["cols"]);
      std::vector<double> data;
      node["data"] >> data;
      if (*rows <= 0 || *cols <= 0 || data.size() != size_t(*rows) * size_t(*cols))
        return cv::Mat();
      return cv::Mat(data, true).reshape(1, 1);
    }
    node >> m;
  } catch (const cv::Exception&) {
    return cv::Mat();
  }
  if (m.empty()) return m;
  *rows = m.rows;
  *cols = m.cols;
  m.convertTo(m, CV_64F);
  return m.reshape(1, 1).clone();
}

Result<DistortionModel> ReadModel(const cv::FileStorage& fs) {
  cv::FileNode named = fs["distortion_model"];
  if (named.isString()) {
    std::string name = named.string();
    auto model = ParseDistortionModel(name);
    if (!model) {
      return InvalidArgument("intrinsics: distortion_model '" + name.substr(0, 40) +
                             "' is not known; accepted: plumb_bob, rational_polynomial, "
                             "equidistant, radial_tangential or fisheye");
    }
    return *model;
  }
  cv::FileNode flag = fs["fisheye_model"];
  if (!flag.empty() && flag.isInt() && static_cast<int>(flag) != 0)
    return DistortionModel::kFisheye;
  return DistortionModel::kRadialTangential;
}

Status ReadCameraMatrix(const cv::FileStorage& fs, Intrinsics& in) {
  int rows = 0, cols = 0;
  cv::Mat k = ReadMatrix(fs["camera_matrix"], &rows, &cols);
  if (k.empty() || rows != 3 || cols != 3) {
    return InvalidArgument("intrinsics: 'camera_matrix' is missing or not 3x3");
  }
  in.fx = k.at<double>(0);
  in.cx = k.at<double>(2);
  in.fy = k.at<double>(4);
  in.cy = k.at<double>(5);
  return Status::Ok();
}

Status ReadDistortion(const cv::FileStorage& fs, Intrinsics& in) {
  LUXPOSE_ASSIGN_OR_RETURN(in.model, ReadModel(fs));
  int rows = 0, cols = 0;
  cv::Mat d = ReadMatrix(fs["distortion_coefficients"], &rows, &cols);
  if (!fs["distortion_coefficients"].empty() && d.empty())
    return InvalidArgument("intrinsics: 'distortion_coefficients' is not a matrix");
  // (An empty Mat's iterators divide by zero.)
  if (!d.empty()) in.distortion.assign(d.ptr<double>(), d.ptr<double>() + d.total());
  // A plumb_bob file with no distortion at all may list five zeros or none.
  if (!IsAcceptedDistortionTerms(in.model, in.distortion.size())) {
    return InvalidArgument("intrinsics: 'distortion_coefficients' has " +
                           std::to_string(in.distortion.size()) + " terms for the " +
                           DistortionModelName(in.model) +
                           " model; accepted: " + AcceptedDistortionTerms(in.model));
  }
  return Status::Ok();
}

Status ReadImageSize(const cv::FileStorage& fs, Intrinsics& in) {
  cv::FileNode w = fs["image_width"], h = fs["image_height"];
  if (w.empty() && h.empty()) return Status::Ok();  // the first frame sets it
  if (!w.isInt() || !h.isInt() || static_cast<int>(w) <= 0 || static_cast<int>(h) <= 0) {
    return InvalidArgument(
        "intrinsics: 'image_width' and 'image_height' must both be given as positive "
        "integers, or both left out");
  }
  in.width = static_cast<int>(w);
  in.height = static_cast<int>(h);
  return Status::Ok();
}

}  // namespace

Result<Intrinsics> ParseIntrinsicsYaml(const std::string& text) {
  cv::FileStorage fs;
  LUXPOSE_RETURN_IF_ERROR(OpenText(text, fs));
  Intrinsics in;
  LUXPOSE_RETURN_IF_ERROR(ReadCameraMatrix(fs, in));
  LUXPOSE_RETURN_IF_ERROR(ReadDistortion(fs, in));
  LUXPOSE_RETURN_IF_ERROR(ReadImageSize(fs, in));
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
  if (in.HasImageSize()) fs << "image_width" << in.width << "image_height" << in.height;
  fs << "camera_matrix" << Lens::Of(in).camera_matrix;
  fs << "distortion_model" << DistortionModelName(in.model);
  // Other tools expect the node: no distortion is five zeros.
  std::vector<double> terms = in.distortion;
  if (terms.empty()) terms.assign(5, 0.0);
  fs << "distortion_coefficients" << cv::Mat(terms, true).reshape(1, 1);
  return fs.releaseAndGetString();
}

}  // namespace luxpose::vision
