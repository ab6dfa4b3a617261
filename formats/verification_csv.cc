#include "formats/verification_csv.h"

#include <cstdlib>

#include "formats/csv.h"

namespace luxpose {
namespace {

// The cell as a number, or nothing when empty.
Result<std::optional<double>> OptionalNumber(const CsvTable& table,
                                             const CsvTable::Row& row,
                                             const std::string& column) {
  if (table.Cell(row, column).empty()) return std::optional<double>();
  LUXPOSE_ASSIGN_OR_RETURN(double v, table.Number(row, column));
  return std::optional<double>(v);
}

Result<int64_t> Timestamp(const CsvTable& table, const CsvTable::Row& row) {
  const std::string cell = table.Cell(row, "timestamp_us");
  if (cell.empty()) return int64_t{0};
  char* end = nullptr;
  const long long v = std::strtoll(cell.c_str(), &end, 10);
  if (end != cell.c_str() + cell.size() || v < 0) {
    return InvalidArgument("line " + std::to_string(row.line) +
                           ", column timestamp_us: not a whole number of microseconds "
                           "since the Unix epoch");
  }
  return static_cast<int64_t>(v);
}

}  // namespace

Result<std::vector<Verification>> ParseVerificationCsv(const std::string& text) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto table,
      CsvTable::Parse(
          text, {"measured_x_mm", "measured_y_mm", "measured_z_mm", "lux", "true_z_mm"},
          {"true_x_mm", "true_y_mm", "timestamp_us", "stop"}));
  std::vector<Verification> out;
  out.reserve(table.rows().size());
  for (const auto& row : table.rows()) {
    Verification v;
    double* fields[] = {&v.measured.x_mm, &v.measured.y_mm, &v.measured.z_mm,
                        &v.measured.lux, &v.true_z_mm};
    const char* names[] = {"measured_x_mm", "measured_y_mm", "measured_z_mm", "lux",
                           "true_z_mm"};
    for (size_t c = 0; c < std::size(fields); ++c) {
      LUXPOSE_ASSIGN_OR_RETURN(*fields[c], table.Number(row, names[c]));
    }
    LUXPOSE_ASSIGN_OR_RETURN(v.true_x_mm, OptionalNumber(table, row, "true_x_mm"));
    LUXPOSE_ASSIGN_OR_RETURN(v.true_y_mm, OptionalNumber(table, row, "true_y_mm"));
    LUXPOSE_ASSIGN_OR_RETURN(v.measured_at_us, Timestamp(table, row));
    out.push_back(std::move(v));
  }
  return out;
}

Result<std::vector<Verification>> ReadVerificationCsv(const std::string& path) {
  LUXPOSE_ASSIGN_OR_RETURN(auto text, ReadFile(path));
  return ParseVerificationCsv(text);
}

}  // namespace luxpose
