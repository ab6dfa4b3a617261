// Camera intrinsics in the calibration file formats other tools write, through
// cv::FileStorage (YAML or XML):
//   OpenCV's:  camera_matrix (3x3 opencv-matrix), distortion_coefficients (4, 5, 8, 12
//              or 14 terms; 4 with fisheye_model: 1 or distortion_model: fisheye),
//              image_width and image_height (optional);
//   ROS's camera_calibration: camera_matrix {rows, cols, data}, distortion_model
//              plumb_bob | rational_polynomial | equidistant, distortion_coefficients
//              {rows, cols, data}, image_width and image_height.
#pragma once

#include <string>

#include "common/status.h"
#include "model/camera.h"

namespace luxpose::vision {

// INVALID_ARGUMENT naming the missing or malformed node.
Result<Intrinsics> ParseIntrinsicsYaml(const std::string& text);
// NOT_FOUND when the file cannot be read.
Result<Intrinsics> ReadIntrinsicsYaml(const std::string& path);
// The YAML text OpenCV's calibration tools would write for `in`, with
// distortion_model (and image size when known) added.
std::string IntrinsicsToYaml(const Intrinsics& in);

}  // namespace luxpose::vision
