// CopyRows: rows for PostgreSQL's COPY ... FROM STDIN in its text format, built in
// memory (columns tab-separated, rows newline-terminated, NULL as \N, text escaped), so
// that a batch of rows goes to the server in one round trip instead of one per row.
//
// Not thread-safe; one builder per batch.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace luxpose::storage {

class CopyRows {
 public:
  // Values of the current row, in the column order of the COPY statement.
  CopyRows& Int(int64_t v);
  // Printed to round-trip exactly; NaN is written as NULL, as Statement binds it.
  CopyRows& Double(double v);
  CopyRows& Text(std::string_view v);
  CopyRows& Null();
  CopyRows& Int(std::optional<int64_t> v) { return v ? Int(*v) : Null(); }
  CopyRows& Double(std::optional<double> v) { return v ? Double(*v) : Null(); }
  // Ends the current row.
  void EndRow();

  const std::string& data() const { return data_; }
  size_t rows() const { return rows_; }

 private:
  void Separate();

  std::string data_;
  size_t rows_ = 0;
  bool row_open_ = false;
};

}  // namespace luxpose::storage
