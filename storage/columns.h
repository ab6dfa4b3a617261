// A table's columns named once: the SQL list to select or insert them, and each one's
// position looked up by name at compile time (an unknown name does not compile).
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

namespace luxpose::storage {

template <size_t N>
struct Columns {
  std::array<std::string_view, N> names;

  // The 0-based position of `name` in a row read with List().
  consteval int operator[](std::string_view name) const {
    for (size_t i = 0; i < N; ++i) {
      if (names[i] == name) return static_cast<int>(i);
    }
    throw "no such column";  // not a constant expression: a compile error
  }
  // The 1-based parameter of `name` in an INSERT of List() with Placeholders().
  consteval int Param(std::string_view name) const { return (*this)[name] + 1; }

  // "a, b, c"
  std::string List() const {
    std::string out;
    for (size_t i = 0; i < N; ++i)
      out += std::string(i ? ", " : "") + std::string(names[i]);
    return out;
  }
  // "?, ?, ?"
  std::string Placeholders() const {
    std::string out;
    for (size_t i = 0; i < N; ++i) out += i ? ", ?" : "?";
    return out;
  }
};

template <typename... Name>
Columns(Name...) -> Columns<sizeof...(Name)>;

}  // namespace luxpose::storage
