#include "client/extrinsics_files.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <regex>
#include <vector>

#include "formats/csv.h"

namespace luxpose {
namespace {

using nlohmann::json;

constexpr const char* kPairColumns[] = {"camera_x_mm", "camera_y_mm", "camera_z_mm",
                                        "robot_x_mm",  "robot_y_mm",  "robot_z_mm"};

// Every number of a JSON value, depth first.
void Numbers(const json& j, std::vector<double>& out) {
  if (j.is_number()) {
    out.push_back(j.get<double>());
  } else if (j.is_array()) {
    for (const json& e : j) Numbers(e, out);
  }
}

// The numbers of a YAML matrix: after "data:" (OpenCV's form) when present, else every
// number in the file (comments dropped; keys hold no digits).
std::vector<double> YamlNumbers(std::string text) {
  text = std::regex_replace(text, std::regex("#[^\n]*"), "");
  if (size_t at = text.find("data:"); at != std::string::npos) text = text.substr(at + 5);
  text = std::regex_replace(text, std::regex("!![A-Za-z-]+"), "");
  std::vector<double> out;
  static const std::regex number(R"([-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), number);
       it != std::sregex_iterator(); ++it)
    out.push_back(std::stod(it->str()));
  return out;
}

Result<v1::Extrinsics> FromNumbers(const std::vector<double>& m) {
  if (m.size() != 16 && m.size() != 12)
    return InvalidArgument(
        "a transform is a 4x4 or 3x4 row-major matrix: 16 or 12 numbers; found " +
        std::to_string(m.size()));
  for (double v : m)
    if (!std::isfinite(v)) return InvalidArgument("the matrix holds a non-finite number");
  if (m.size() == 16 && (std::abs(m[12]) > 1e-9 || std::abs(m[13]) > 1e-9 ||
                         std::abs(m[14]) > 1e-9 || std::abs(m[15] - 1) > 1e-9))
    return InvalidArgument("the last row of a 4x4 transform must be 0 0 0 1");
  v1::Extrinsics e;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) e.add_rotation(m[static_cast<size_t>(4 * r + c)]);
  }
  e.mutable_translation()->set_x_mm(m[3]);
  e.mutable_translation()->set_y_mm(m[7]);
  e.mutable_translation()->set_z_mm(m[11]);
  return e;
}

}  // namespace

Result<v1::PointPairs> ParsePointPairsCsv(const std::string& text) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto table, CsvTable::Parse(text,
                                  std::vector<std::string>(std::begin(kPairColumns),
                                                           std::end(kPairColumns)),
                                  {}));
  v1::PointPairs out;
  for (const auto& row : table.rows()) {
    double v[6];
    for (int c = 0; c < 6; ++c) {
      LUXPOSE_ASSIGN_OR_RETURN(v[c], table.Number(row, kPairColumns[c]));
    }
    v1::PointPair* p = out.add_pairs();
    p->set_camera_x_mm(v[0]), p->set_camera_y_mm(v[1]), p->set_camera_z_mm(v[2]);
    p->set_robot_x_mm(v[3]), p->set_robot_y_mm(v[4]), p->set_robot_z_mm(v[5]);
  }
  return out;
}

Result<v1::Extrinsics> ParseTransformText(const std::string& text) {
  json doc = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return FromNumbers(YamlNumbers(text));
  if (doc.is_object()) {
    for (const char* key : {"matrix", "robot_T_camera"}) {
      if (doc.contains(key)) {
        doc = doc[key];
        break;
      }
    }
  }
  std::vector<double> numbers;
  Numbers(doc, numbers);
  return FromNumbers(numbers);
}

Result<v1::PointPairs> ReadPointPairsCsv(const std::string& path) {
  LUXPOSE_ASSIGN_OR_RETURN(auto text, ReadFile(path));
  return ParsePointPairsCsv(text);
}

Result<v1::Extrinsics> ReadTransformFile(const std::string& path) {
  LUXPOSE_ASSIGN_OR_RETURN(auto text, ReadFile(path));
  return ParseTransformText(text);
}

}  // namespace luxpose
