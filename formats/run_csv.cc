#include "formats/run_csv.h"

#include "formats/csv.h"

namespace luxpose {

Result<std::vector<Sample>> ParseRunCsv(const std::string& text) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto table, CsvTable::Parse(text,
                                  {"true_x_mm", "true_y_mm", "true_z_mm", "measured_x_mm",
                                   "measured_y_mm", "measured_z_mm", "lux"},
                                  {"stop"}));
  std::vector<Sample> samples;
  samples.reserve(table.rows().size());
  for (const auto& row : table.rows()) {
    Sample s;
    double* fields[] = {&s.true_x_mm,     &s.true_y_mm,     &s.true_z_mm,
                        &s.measured.x_mm, &s.measured.y_mm, &s.measured.z_mm,
                        &s.measured.lux};
    const char* names[] = {"true_x_mm",     "true_y_mm",     "true_z_mm", "measured_x_mm",
                           "measured_y_mm", "measured_z_mm", "lux"};
    for (size_t c = 0; c < std::size(fields); ++c) {
      LUXPOSE_ASSIGN_OR_RETURN(auto v, table.Number(row, names[c]));
      *fields[c] = v;
    }
    LUXPOSE_ASSIGN_OR_RETURN(auto stop, table.OptionalInt(row, "stop"));
    s.stop = stop;
    samples.push_back(s);
  }
  return samples;
}

Result<std::vector<Sample>> ReadRunCsv(const std::string& path) {
  LUXPOSE_ASSIGN_OR_RETURN(auto text, ReadFile(path));
  return ParseRunCsv(text);
}

}  // namespace luxpose
