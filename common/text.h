// Text of client input quoted in messages: never unbounded.
//
// Pure; safe from any thread.
#pragma once

#include <string>
#include <string_view>

namespace luxpose {

// `value` in single quotes when it is short; its first 32 characters, an ellipsis and
// its length when it is longer than `max`.
inline std::string Quoted(std::string_view value, size_t max = 64) {
  if (value.size() <= max) return "'" + std::string(value) + "'";
  return "'" + std::string(value.substr(0, 32)) + "...' (" +
         std::to_string(value.size()) + " characters)";
}

}  // namespace luxpose
