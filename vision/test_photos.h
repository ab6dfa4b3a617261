// The photos scripts/setup unpacks for the detector's tests: every PNG and JPEG in a
// folder, in name order (none when the folder is missing).
#pragma once

#include <algorithm>
#include <filesystem>
#include <vector>

namespace luxpose::testdata {

inline std::vector<std::filesystem::path> PhotosIn(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> out;
  if (!std::filesystem::is_directory(dir)) return out;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    auto ext = e.path().extension();
    if (ext == ".png" || ext == ".jpg") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace luxpose::testdata
