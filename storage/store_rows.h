// Lists the Store keeps in one text column: ids as "3,5,8". Internal to storage/.
#pragma once

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

namespace luxpose::storage {

template <typename Int>
std::string JoinIds(const std::vector<Int>& ids) {
  std::string out;
  for (size_t i = 0; i < ids.size(); ++i) out += (i ? "," : "") + std::to_string(ids[i]);
  return out;
}

inline std::vector<int64_t> SplitIds(const std::string& text) {
  std::vector<int64_t> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(std::stoll(item));
  return out;
}

}  // namespace luxpose::storage
