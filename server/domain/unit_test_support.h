// What the server's unit tests share: a temporary SQLite file of their own and the
// bundled real calibration run. No server process.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <string>
#include <vector>

#include "formats/run_csv.h"
#include "model/sample.h"

namespace luxpose::server {

// A fresh directory under the system's temporary one, removed with everything in it.
class ScratchDir {
 public:
  ScratchDir() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "luxpose-unit-XXXXXX").string();
    path_ = mkdtemp(pattern.data());
  }
  ~ScratchDir() { std::filesystem::remove_all(path_); }
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline std::vector<Sample> BundledRun() {
  auto samples = ReadRunCsv(std::string(LUXPOSE_DATA_DIR) + "/acteck_cw760.csv");
  EXPECT_TRUE(samples.ok()) << samples.status().ToString();
  return samples.ok() ? *samples : std::vector<Sample>();
}

}  // namespace luxpose::server
