// Text of client input quoted in messages: never unbounded.
//
// Pure; safe from any thread.
#pragma once

#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace luxpose {

// The number of UTF-8 characters in `value` (bytes that do not continue one).
inline size_t CharacterCount(std::string_view value) {
  size_t n = 0;
  for (char c : value) n += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  return n;
}

// The bytes of the first `count` UTF-8 characters of `value`: never a character cut.
inline std::string_view FirstCharacters(std::string_view value, size_t count) {
  size_t seen = 0;
  for (size_t i = 0; i < value.size(); ++i) {
    if ((static_cast<unsigned char>(value[i]) & 0xC0) == 0x80) continue;
    if (seen++ == count) return value.substr(0, i);
  }
  return value;
}

// `value` in single quotes when it is short; its first 32 characters, an ellipsis and
// its length in characters when it holds more than `max` (UTF-8 kept whole).
inline std::string Quoted(std::string_view value, size_t max = 64) {
  const size_t characters = CharacterCount(value);
  if (characters <= max) return "'" + std::string(value) + "'";
  return "'" + std::string(FirstCharacters(value, 32)) + "...' (" +
         std::to_string(characters) + " characters)";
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
