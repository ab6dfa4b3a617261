// Data the model's tests train on: the bundled real run, and synthetic rail runs.
// For tests only (gtest assertions inside).
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <random>
#include <string>
#include <vector>

#include "formats/run_csv.h"
#include "model/trainer.h"
#include "testing/bundled_run.h"

namespace luxpose::testdata {

// data/acteck_cw760.csv: 41 stops, true x = y = 0.
inline std::vector<Sample> ActeckRun() { return luxpose::testing::BundledRun(); }

// The published method forced: the fixed ranges `b`, the published features.
inline TrainOptions Boundaries(std::vector<double> b) {
  TrainOptions o;
  o.light_ranges = *LightRanges::Make(std::move(b));
  o.method = Method::kFixed;
  o.features = FeatureSet();
  return o;
}

// A rail run along z (by default 220 to 1060 mm, 20 mm steps) at a lateral offset, stops
// numbered from `first_stop`: the tracker reads z too far (more with distance and
// light), x and y with 0.2 mm of noise. Light drawn in lux_lo..lux_hi (by default
// 45..300), the first two stops at its ends.
inline std::vector<Sample> Rail(double x_mm, double y_mm, int first_stop, uint32_t seed,
                                double lux_lo = 45, double lux_hi = 300,
                                double z_from = 220, double z_to = 1060,
                                double z_step = 20) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 0.2);
  std::uniform_real_distribution<double> light(lux_lo, lux_hi);
  std::vector<Sample> out;
  for (int k = 0; z_from + z_step * k <= z_to + 1e-9; ++k) {
    Sample s;
    s.true_x_mm = x_mm, s.true_y_mm = y_mm, s.true_z_mm = z_from + z_step * k;
    const double lux = k == 0 ? lux_lo : k == 1 ? lux_hi : light(rng);
    const double z = s.true_z_mm;
    s.measured = {x_mm + noise(rng), y_mm + noise(rng),
                  z + 2e-4 * z * z + 0.05 * lux + 5 * noise(rng), lux};
    s.stop = first_stop + k;
    out.push_back(s);
  }
  return out;
}

// A rail that moves only in z: measured x = y = 0 everywhere.
inline std::vector<Sample> ZOnlyRail(size_t n, double lux_base) {
  std::vector<Sample> out;
  for (size_t i = 0; i < n; ++i) {
    Sample s;
    s.true_z_mm = 250 + 10.0 * i;
    double lux = lux_base + 7.0 * ((i * 5) % 11);
    s.measured = {0, 0, 1.3 * s.true_z_mm + 0.05 * lux + 0.5 * std::sin(i), lux};
    out.push_back(s);
  }
  return out;
}

// Asserts `actual` rounds to `printed`, to the number of decimals printed; with
// `last_digit_units`, within that many units of the last printed digit instead.
inline void ExpectPrinted(double actual, const std::string& printed,
                          double last_digit_units = 0.5) {
  size_t dot = printed.find('.');
  int decimals =
      dot == std::string::npos ? 0 : static_cast<int>(printed.size() - dot - 1);
  EXPECT_NEAR(actual, std::stod(printed),
              last_digit_units * std::pow(10.0, -decimals) + 1e-12)
      << "printed " << printed;
}

}  // namespace luxpose::testdata
