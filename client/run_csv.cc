#include "client/run_csv.h"

#include <array>
#include <charconv>
#include <fstream>
#include <optional>
#include <sstream>

namespace luxpose {
namespace {

enum Column { kTrueX, kTrueY, kTrueZ, kMeasX, kMeasY, kMeasZ, kLux, kStop, kColumns };
constexpr std::array<const char*, kColumns> kColumnNames = {
    "true_x_mm",     "true_y_mm",     "true_z_mm", "measured_x_mm",
    "measured_y_mm", "measured_z_mm", "lux",       "stop"};

std::vector<std::string> SplitCells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::stringstream in(line);
  while (std::getline(in, cell, ',')) {
    size_t b = cell.find_first_not_of(" \t");
    size_t e = cell.find_last_not_of(" \t\r");
    cells.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') cells.push_back("");
  return cells;
}

template <typename T>
std::optional<T> ParseNumber(const std::string& s) {
  T v{};
  const char* end = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(s.data(), end, v);
  if (s.empty() || ec != std::errc() || ptr != end) return std::nullopt;
  return v;
}

}  // namespace

Result<std::vector<Sample>> ParseRunCsv(const std::string& text) {
  std::stringstream in(text);
  std::string line;
  if (!std::getline(in, line))
    return InvalidArgument("CSV is empty; expected a header line");
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte order mark

  std::array<int, kColumns> index;
  index.fill(-1);
  auto header = SplitCells(line);
  for (size_t i = 0; i < header.size(); ++i) {
    int found = -1;
    for (int c = 0; c < kColumns; ++c) {
      if (header[i] == kColumnNames[c]) found = c;
    }
    if (found < 0) {
      return InvalidArgument(
          "line 1: unknown column '" + header[i] +
          "'; accepted: true_x_mm, true_y_mm, true_z_mm, measured_x_mm, "
          "measured_y_mm, measured_z_mm, lux, stop");
    }
    if (index[found] >= 0) {
      return InvalidArgument("line 1: column '" + header[i] + "' appears twice");
    }
    index[found] = static_cast<int>(i);
  }
  for (int c = 0; c < kStop; ++c) {
    if (index[c] < 0) {
      return InvalidArgument(std::string("line 1: required column '") + kColumnNames[c] +
                             "' is missing");
    }
  }

  std::vector<Sample> samples;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    auto cells = SplitCells(line);
    if (cells.size() != header.size()) {
      return InvalidArgument("line " + std::to_string(line_no) + ": " +
                             std::to_string(cells.size()) + " cells, the header has " +
                             std::to_string(header.size()));
    }
    std::array<double, kStop> v{};
    for (int c = 0; c < kStop; ++c) {
      auto parsed = ParseNumber<double>(cells[index[c]]);
      if (!parsed) {
        return InvalidArgument("line " + std::to_string(line_no) + ", column '" +
                               kColumnNames[c] + "': '" + cells[index[c]] +
                               "' is not a number");
      }
      v[c] = *parsed;
    }
    Sample s;
    s.true_x_mm = v[kTrueX];
    s.true_y_mm = v[kTrueY];
    s.true_z_mm = v[kTrueZ];
    s.measured = {v[kMeasX], v[kMeasY], v[kMeasZ], v[kLux]};
    if (index[kStop] >= 0 && !cells[index[kStop]].empty()) {
      auto stop = ParseNumber<int32_t>(cells[index[kStop]]);
      if (!stop) {
        return InvalidArgument("line " + std::to_string(line_no) + ", column 'stop': '" +
                               cells[index[kStop]] + "' is not a whole number");
      }
      s.stop = *stop;
    }
    samples.push_back(s);
  }
  return samples;
}

Result<std::vector<Sample>> ReadRunCsv(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return NotFound("cannot read '" + path + "'");
  std::stringstream buf;
  buf << file.rdbuf();
  return ParseRunCsv(buf.str());
}

}  // namespace luxpose
