// A small CSV reader for luxpose's input files: a header naming the columns (in any
// order), comma-separated cells, blank lines skipped, CRLF and a UTF-8 BOM accepted. No
// quoting: none of our files need it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/status.h"

namespace luxpose {

class CsvTable {
 public:
  struct Row {
    int line = 0;  // 1-based line number in the file
    std::vector<std::string> cells;
  };

  // INVALID_ARGUMENT for an unknown, repeated or missing column, or a row whose cell
  // count differs from the header's.
  static Result<CsvTable> Parse(const std::string& text,
                                const std::vector<std::string>& required,
                                const std::vector<std::string>& optional);

  const std::vector<Row>& rows() const { return rows_; }
  // The cell of `column` in `row`; empty when the column is absent.
  std::string Cell(const Row& row, const std::string& column) const;
  // The cell as a number; INVALID_ARGUMENT naming line and column otherwise.
  Result<double> Number(const Row& row, const std::string& column) const;
  // The cell as a whole number, or nothing when absent or empty.
  Result<std::optional<int32_t>> OptionalInt(const Row& row,
                                             const std::string& column) const;

 private:
  std::vector<std::string> header_;
  std::vector<Row> rows_;
};

// The whole file; NOT_FOUND when it cannot be read.
Result<std::string> ReadFile(const std::string& path);

}  // namespace luxpose
