#include "storage/copy_rows.h"

#include <charconv>
#include <cmath>

namespace luxpose::storage {

void CopyRows::Separate() {
  if (row_open_) data_ += '\t';
  row_open_ = true;
}

CopyRows& CopyRows::Int(int64_t v) {
  Separate();
  char buf[24];
  auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
  data_.append(buf, end);
  return *this;
}

CopyRows& CopyRows::Double(double v) {
  if (std::isnan(v)) return Null();  // as Statement binds it: NOT NULL columns refuse it
  Separate();
  char buf[32];
  // Shortest form that reads back as the same double.
  auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
  data_.append(buf, end);
  return *this;
}

CopyRows& CopyRows::Text(std::string_view v) {
  Separate();
  for (char c : v) {
    switch (c) {
      case '\\':
        data_ += "\\\\";
        break;
      case '\t':
        data_ += "\\t";
        break;
      case '\n':
        data_ += "\\n";
        break;
      case '\r':
        data_ += "\\r";
        break;
      default:
        data_ += c;
    }
  }
  return *this;
}

CopyRows& CopyRows::Null() {
  Separate();
  data_ += "\\N";
  return *this;
}

void CopyRows::EndRow() {
  data_ += '\n';
  row_open_ = false;
  ++rows_;
}

}  // namespace luxpose::storage
