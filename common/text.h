// Text of client input quoted in messages: never unbounded.
//
// Pure; safe from any thread.
#pragma once

#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace luxpose {

// `value` in single quotes when it is short; its first 32 characters, an ellipsis and
// its length when it is longer than `max`.
inline std::string Quoted(std::string_view value, size_t max = 64) {
  if (value.size() <= max) return "'" + std::string(value) + "'";
  return "'" + std::string(value.substr(0, 32)) + "...' (" +
         std::to_string(value.size()) + " characters)";
}

// `value` fit to be shown as it is: its printable ASCII, each other byte as '?', at
// most `max` characters (cut with "...").
inline std::string Printable(std::string_view value, size_t max) {
  std::string out;
  const size_t kept = value.size() <= max ? max : (max > 3 ? max - 3 : 0);
  for (char c : value.substr(0, kept)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  return value.size() > max ? out + "..." : out;
}

// `v` as a client would write it: at most `precision` significant digits, no trailing
// zeros ("0.5", "1e+308", "nan").
inline std::string ShowNumber(double v, int precision = 10) {
  std::ostringstream out;
  out.precision(precision);
  out << v;
  return out.str();
}

// "a,b,c" to 17 significant digits (each value reads back exactly); empty for none.
inline std::string JoinNumbers(const std::vector<double>& values) {
  std::string out;
  for (size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += ",";
    out += ShowNumber(values[i], 17);
  }
  return out;
}

}  // namespace luxpose
