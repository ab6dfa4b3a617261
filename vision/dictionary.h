// The marker dictionaries luxpose detects, by name: OpenCV's predefined ArUco
// dictionaries ("DICT_6X6_250", detected by OpenCV's aruco module) and libapriltag's
// families ("apriltag:tag36h11", detected by libapriltag). OpenCV's AprilTag names
// (DICT_APRILTAG_36h11, ...) are the same codes and go to libapriltag too.
#pragma once

#include <string>
#include <vector>

#include "common/status.h"
#include "model/camera.h"

namespace luxpose::vision {

struct Dictionary {
  std::string name;       // as the camera names it
  bool apriltag = false;  // detected by libapriltag, else by OpenCV's aruco
  int aruco_id = -1;      // cv::aruco::PREDEFINED_DICTIONARY_NAME, ArUco only
  std::string family;     // libapriltag family ("tag36h11"), AprilTag only
  int size = 0;           // markers 0 to size - 1
  // The detected square (the black border's outer edge for ArUco and the classic tag
  // families; the border square inside the tag for tagStandard/Circle/Custom), and
  // the whole printed tag, in cells. MarkerSpec::side_mm is border_cells wide.
  int border_cells = 0;
  int total_cells = 0;
  int min_hamming = 0;  // between any two codes, AprilTag only (the "h" of tag36h11)
  int data_bits = 0;    // bits per code, AprilTag only (the "36" of tag36h11)
};

// INVALID_ARGUMENT listing the accepted names when `name` is none of them.
Result<Dictionary> FindDictionary(const std::string& name);
const std::vector<std::string>& DictionaryNames();

// The cv::aruco::PREDEFINED_DICTIONARY_NAME of an OpenCV ArUco dictionary;
// INVALID_ARGUMENT for any other name.
Result<int> DictionaryId(const std::string& name);

// The number of markers in dictionary `name` (ids 0 to size - 1).
Result<int> DictionarySize(const std::string& name);

// OK when the dictionary is known and every marker id is one of its markers, each once.
Status CheckMarkerSpec(const MarkerSpec& marker);

}  // namespace luxpose::vision
