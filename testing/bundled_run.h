// The bundled real calibration run (data/acteck_cw760.csv: 41 stops of the Acteck
// CW760 webcam, true x = y = 0), as every test layer reads it.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "formats/run_csv.h"
#include "model/sample.h"

namespace luxpose::testing {

inline constexpr size_t kBundledRunStops = 41;

inline std::string BundledRunPath() {
  return std::string(LUXPOSE_DATA_DIR) + "/acteck_cw760.csv";
}

// Its samples; a failed gtest expectation when the file cannot be read.
inline std::vector<Sample> BundledRun() {
  auto samples = ReadRunCsv(BundledRunPath());
  EXPECT_TRUE(samples.ok()) << samples.status().ToString();
  if (!samples.ok()) return {};
  EXPECT_EQ(samples->size(), kBundledRunStops);
  return *samples;
}

}  // namespace luxpose::testing
