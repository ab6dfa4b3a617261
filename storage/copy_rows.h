// CopyRows: rows for PostgreSQL's COPY ... FROM STDIN (FORMAT binary), built in memory,
// so that a batch of rows goes to the server in one round trip instead of one per row,
// and the server parses no numbers. Values must match the columns' types exactly:
// Int for BIGINT, Double for DOUBLE PRECISION, Text for TEXT.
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
  CopyRows();

  // Values of the current row, in the column order of the COPY statement.
  CopyRows& Int(int64_t v);
  // NaN is written as NULL, as Statement binds it.
  CopyRows& Double(double v);
  CopyRows& Text(std::string_view v);
  CopyRows& Null();
  CopyRows& Int(std::optional<int64_t> v) { return v ? Int(*v) : Null(); }
  CopyRows& Double(std::optional<double> v) { return v ? Double(*v) : Null(); }
  // Ends the current row.
  void EndRow();

  size_t rows() const { return rows_; }
  // The whole COPY data (header, rows, trailer); the builder is spent.
  std::string Take();

 private:
  void Field(uint32_t length);
  void Raw(uint64_t bits, int bytes);

  std::string data_;
  size_t rows_ = 0;
  size_t row_start_ = std::string::npos;  // where the current row's field count goes
  uint16_t fields_ = 0;
};

}  // namespace luxpose::storage
