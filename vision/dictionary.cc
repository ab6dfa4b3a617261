#include "vision/dictionary.h"

#include <opencv2/aruco.hpp>
#include <set>
#include <utility>

extern "C" {
#include <apriltag/apriltag.h>
}

#include "common/text.h"
#include "vision/apriltag_family.h"

namespace luxpose::vision {
namespace {

constexpr char kAprilTagPrefix[] = "apriltag:";

const std::vector<std::pair<std::string, int>>& ArucoTable() {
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
  };
  return table;
}

// OpenCV's names for the AprilTag families it also ships.
const std::vector<std::pair<std::string, std::string>>& OpenCvAprilTagNames() {
  static const std::vector<std::pair<std::string, std::string>> table = {
      {"DICT_APRILTAG_16h5", "tag16h5"},
      {"DICT_APRILTAG_25h9", "tag25h9"},
      {"DICT_APRILTAG_36h10", "tag36h10"},
      {"DICT_APRILTAG_36h11", "tag36h11"},
  };
  return table;
}

// The libapriltag family a name stands for, or "" when it is not an AprilTag name.
std::string AprilTagFamilyOf(const std::string& name) {
  for (const auto& [opencv, family] : OpenCvAprilTagNames()) {
    if (name == opencv) return family;
  }
  std::string prefix = kAprilTagPrefix;
  if (name.compare(0, prefix.size(), prefix) != 0) return "";
  std::string family = name.substr(prefix.size());
  for (const std::string& f : AprilTagFamilyNames()) {
    if (f == family) return family;
  }
  return "";
}

Result<Dictionary> AprilTagDictionary(const std::string& name,
                                      const std::string& family) {
  AprilTagFamilyPtr f = CreateAprilTagFamily(family);
  if (!f) return Internal("libapriltag could not create family " + family);
  Dictionary d;
  d.name = name;
  d.apriltag = true;
  d.family = family;
  d.size = static_cast<int>(f->ncodes);
  d.border_cells = f->width_at_border;
  d.total_cells = f->total_width;
  d.min_hamming = static_cast<int>(f->h);
  d.data_bits = static_cast<int>(f->nbits);
  return d;
}

}  // namespace

Result<Dictionary> FindDictionary(const std::string& name) {
  for (const auto& [n, id] : ArucoTable()) {
    if (n != name) continue;
    auto dict = cv::aruco::getPredefinedDictionary(id);
    Dictionary d;
    d.name = name;
    d.aruco_id = id;
    d.size = dict->bytesList.rows;
    d.border_cells = d.total_cells = dict->markerSize + 2;
    return d;
  }
  if (std::string family = AprilTagFamilyOf(name); !family.empty()) {
    return AprilTagDictionary(name, family);
  }
  std::string names;
  for (const std::string& n : DictionaryNames()) names += (names.empty() ? "" : ", ") + n;
  return InvalidArgument("marker dictionary " + Quoted(name) +
                         " is not one of the accepted: " + names);
}

const std::vector<std::string>& DictionaryNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& entry : ArucoTable()) out.push_back(entry.first);
    for (const auto& entry : OpenCvAprilTagNames()) out.push_back(entry.first);
    for (const std::string& f : AprilTagFamilyNames()) out.push_back(kAprilTagPrefix + f);
    return out;
  }();
  return names;
}

Result<int> DictionaryId(const std::string& name) {
  LUXPOSE_ASSIGN_OR_RETURN(Dictionary d, FindDictionary(name));
  if (d.apriltag) {
    return InvalidArgument("marker dictionary " + Quoted(name) +
                           " is an AprilTag family, detected by libapriltag, not an "
                           "OpenCV ArUco dictionary");
  }
  return d.aruco_id;
}

Result<int> DictionarySize(const std::string& name) {
  LUXPOSE_ASSIGN_OR_RETURN(Dictionary d, FindDictionary(name));
  return d.size;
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
