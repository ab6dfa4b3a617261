// Camera intrinsics in OpenCV's calibration file format (YAML or XML through
// cv::FileStorage): camera_matrix (3x3), distortion_coefficients (1x5 or 5x1, fewer
// terms are zero-filled), image_width and image_height.
#pragma once

#include <string>

#include "common/status.h"
#include "model/camera.h"

namespace luxpose::vision {

// INVALID_ARGUMENT naming the missing or malformed node.
Result<Intrinsics> ParseIntrinsicsYaml(const std::string& text);
// NOT_FOUND when the file cannot be read.
Result<Intrinsics> ReadIntrinsicsYaml(const std::string& path);
// The YAML text OpenCV's calibration tools would write for `in`.
std::string IntrinsicsToYaml(const Intrinsics& in);

}  // namespace luxpose::vision
