#include "vision/dictionary.h"

#include <opencv2/aruco.hpp>
#include <set>
#include <utility>

#include "common/text.h"

namespace luxpose::vision {
namespace {

const std::vector<std::pair<std::string, int>>& Table() {
  using namespace cv::aruco;
  static const std::vector<std::pair<std::string, int>> table = {
      {"DICT_4X4_50", DICT_4X4_50},
      {"DICT_4X4_100", DICT_4X4_100},
      {"DICT_4X4_250", DICT_4X4_250},
      {"DICT_4X4_1000", DICT_4X4_1000},
      {"DICT_5X5_50", DICT_5X5_50},
      {"DICT_5X5_100", DICT_5X5_100},
      {"DICT_5X5_250", DICT_5X5_250},
      {"DICT_5X5_1000", DICT_5X5_1000},
      {"DICT_6X6_50", DICT_6X6_50},
      {"DICT_6X6_100", DICT_6X6_100},
      {"DICT_6X6_250", DICT_6X6_250},
      {"DICT_6X6_1000", DICT_6X6_1000},
      {"DICT_7X7_50", DICT_7X7_50},
      {"DICT_7X7_100", DICT_7X7_100},
      {"DICT_7X7_250", DICT_7X7_250},
      {"DICT_7X7_1000", DICT_7X7_1000},
      {"DICT_ARUCO_ORIGINAL", DICT_ARUCO_ORIGINAL},
      {"DICT_APRILTAG_16h5", DICT_APRILTAG_16h5},
      {"DICT_APRILTAG_25h9", DICT_APRILTAG_25h9},
      {"DICT_APRILTAG_36h10", DICT_APRILTAG_36h10},
      {"DICT_APRILTAG_36h11", DICT_APRILTAG_36h11},
  };
  return table;
}

}  // namespace

Result<int> DictionaryId(const std::string& name) {
  for (const auto& [n, id] : Table()) {
    if (n == name) return id;
  }
  std::string names;
  for (const auto& [n, id] : Table()) names += (names.empty() ? "" : ", ") + n;
  return InvalidArgument("marker dictionary " + Quoted(name) +
                         " is not one of OpenCV's: " + names);
}

const std::vector<std::string>& DictionaryNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& entry : Table()) out.push_back(entry.first);
    return out;
  }();
  return names;
}

Result<int> DictionarySize(const std::string& name) {
  LUXPOSE_ASSIGN_OR_RETURN(int id, DictionaryId(name));
  return cv::aruco::getPredefinedDictionary(id)->bytesList.rows;
}

Status CheckMarkerSpec(const MarkerSpec& marker) {
  LUXPOSE_ASSIGN_OR_RETURN(int size, DictionarySize(marker.dictionary));
  std::set<int> seen;
  for (int id : marker.ids) {
    if (id < 0 || id >= size) {
      return InvalidArgument("marker id " + std::to_string(id) + " is not in " +
                             marker.dictionary + "; accepted: 0 to " +
                             std::to_string(size - 1));
    }
    if (!seen.insert(id).second) {
      return InvalidArgument("marker id " + std::to_string(id) +
                             " is listed twice; accepted: each id once");
    }
  }
  return Status::Ok();
}

}  // namespace luxpose::vision
