// OpenCV's predefined ArUco/AprilTag dictionaries, by name.
#pragma once

#include <string>
#include <vector>

#include "common/status.h"

namespace luxpose::vision {

// The cv::aruco::PREDEFINED_DICTIONARY_NAME of `name` ("DICT_6X6_250"); INVALID_ARGUMENT
// listing the accepted names otherwise.
Result<int> DictionaryId(const std::string& name);
const std::vector<std::string>& DictionaryNames();

}  // namespace luxpose::vision
