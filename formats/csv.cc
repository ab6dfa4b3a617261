#include "formats/csv.h"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>

namespace luxpose {
namespace {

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

std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

Result<CsvTable> CsvTable::Parse(const std::string& text,
                                 const std::vector<std::string>& required,
                                 const std::vector<std::string>& optional) {
  std::stringstream in(text);
  std::string line;
  if (!std::getline(in, line))
    return InvalidArgument("CSV is empty; expected a header line");
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte order mark

  CsvTable table;
  table.header_ = SplitCells(line);
  std::vector<std::string> accepted = required;
  accepted.insert(accepted.end(), optional.begin(), optional.end());
  for (size_t i = 0; i < table.header_.size(); ++i) {
    const std::string& name = table.header_[i];
    if (std::find(accepted.begin(), accepted.end(), name) == accepted.end()) {
      return InvalidArgument("line 1: unknown column '" + name +
                             "'; accepted: " + Join(accepted));
    }
    if (std::find(table.header_.begin(), table.header_.begin() + i, name) !=
        table.header_.begin() + i) {
      return InvalidArgument("line 1: column '" + name + "' appears twice");
    }
  }
  for (const auto& name : required) {
    if (std::find(table.header_.begin(), table.header_.end(), name) ==
        table.header_.end()) {
      return InvalidArgument("line 1: required column '" + name + "' is missing");
    }
  }

  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    Row row{line_no, SplitCells(line)};
    if (row.cells.size() != table.header_.size()) {
      return InvalidArgument(
          "line " + std::to_string(line_no) + ": " + std::to_string(row.cells.size()) +
          " cells, the header has " + std::to_string(table.header_.size()));
    }
    table.rows_.push_back(std::move(row));
  }
  return table;
}

std::string CsvTable::Cell(const Row& row, const std::string& column) const {
  auto it = std::find(header_.begin(), header_.end(), column);
  return it == header_.end() ? "" : row.cells[it - header_.begin()];
}

Result<double> CsvTable::Number(const Row& row, const std::string& column) const {
  std::string cell = Cell(row, column);
  double v = 0;
  const char* end = cell.data() + cell.size();
  auto [ptr, ec] = std::from_chars(cell.data(), end, v);
  if (cell.empty() || ec != std::errc() || ptr != end) {
    return InvalidArgument("line " + std::to_string(row.line) + ", column '" + column +
                           "': '" + cell + "' is not a number");
  }
  return v;
}

Result<std::optional<int32_t>> CsvTable::OptionalInt(const Row& row,
                                                     const std::string& column) const {
  std::string cell = Cell(row, column);
  if (cell.empty()) return std::optional<int32_t>();
  int32_t v = 0;
  const char* end = cell.data() + cell.size();
  auto [ptr, ec] = std::from_chars(cell.data(), end, v);
  if (ec != std::errc() || ptr != end) {
    return InvalidArgument("line " + std::to_string(row.line) + ", column '" + column +
                           "': '" + cell + "' is not a whole number");
  }
  return std::optional<int32_t>(v);
}

Result<std::string> ReadFile(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return NotFound("cannot read '" + path + "'");
  std::stringstream buf;
  buf << file.rdbuf();
  return buf.str();
}

}  // namespace luxpose
