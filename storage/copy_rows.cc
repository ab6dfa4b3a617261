#include "storage/copy_rows.h"

#include <bit>
#include <cmath>
#include <cstring>

namespace luxpose::storage {
namespace {

// PGCOPY\n\377\r\n\0, flags 0, header extension length 0.
constexpr char kHeader[] = "PGCOPY\n\377\r\n\0\0\0\0\0\0\0\0\0";
constexpr size_t kHeaderBytes = 19;

}  // namespace

CopyRows::CopyRows() : data_(kHeader, kHeaderBytes) {}

void CopyRows::Raw(uint64_t bits, int bytes) {
  for (int shift = 8 * (bytes - 1); shift >= 0; shift -= 8)
    data_ += static_cast<char>((bits >> shift) & 0xff);  // network order
}

void CopyRows::Field(uint32_t length) {
  if (row_start_ == std::string::npos) {
    row_start_ = data_.size();
    data_.append(2, '\0');  // the field count, set by EndRow
  }
  ++fields_;
  Raw(length, 4);
}

CopyRows& CopyRows::Int(int64_t v) {
  Field(8);
  Raw(static_cast<uint64_t>(v), 8);
  return *this;
}

CopyRows& CopyRows::Double(double v) {
  if (std::isnan(v)) return Null();  // NOT NULL columns refuse it, as a bound NaN
  Field(8);
  Raw(std::bit_cast<uint64_t>(v), 8);
  return *this;
}

CopyRows& CopyRows::Text(std::string_view v) {
  Field(static_cast<uint32_t>(v.size()));
  data_.append(v);
  return *this;
}

CopyRows& CopyRows::Null() {
  Field(0xffffffffu);  // length -1
  return *this;
}

void CopyRows::EndRow() {
  if (row_start_ == std::string::npos) {
    row_start_ = data_.size();
    data_.append(2, '\0');
  }
  data_[row_start_] = static_cast<char>(fields_ >> 8);
  data_[row_start_ + 1] = static_cast<char>(fields_ & 0xff);
  row_start_ = std::string::npos;
  fields_ = 0;
  ++rows_;
}

std::string CopyRows::Take() {
  data_.append(2, '\xff');  // trailer: field count -1
  return std::move(data_);
}

}  // namespace luxpose::storage
