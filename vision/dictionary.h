// OpenCV's predefined ArUco/AprilTag dictionaries, by name.
#pragma once

#include <string>
#include <vector>

#include "common/status.h"
#include "model/camera.h"

namespace luxpose::vision {

// The cv::aruco::PREDEFINED_DICTIONARY_NAME of `name` ("DICT_6X6_250"); INVALID_ARGUMENT
// listing the accepted names otherwise.
Result<int> DictionaryId(const std::string& name);
const std::vector<std::string>& DictionaryNames();

// The number of markers in dictionary `name` (ids 0 to size - 1).
Result<int> DictionarySize(const std::string& name);

// OK when the dictionary is known and every marker id is one of its markers, each once.
Status CheckMarkerSpec(const MarkerSpec& marker);

}  // namespace luxpose::vision
