#include "bench/synthetic.h"

#include <random>

namespace luxpose::bench {

std::vector<Sample> SyntheticRun(size_t n, uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0, 2.0);
  std::vector<Sample> out(n);
  for (size_t i = 0; i < n; ++i) {
    Sample& s = out[i];
    int stop = static_cast<int>(i / 100);
    s.stop = stop;
    s.true_x_mm = 0;
    s.true_y_mm = 0;
    s.true_z_mm = 400 + (stop % 100) * 10;
    s.measured.lux = 120 + static_cast<double>(i % 97);
    s.measured.x_mm = noise(rng);
    s.measured.y_mm = noise(rng);
    s.measured.z_mm =
        s.true_z_mm * (1.15 + 0.001 * (s.measured.lux - 150)) + 20 + noise(rng);
  }
  return out;
}

}  // namespace luxpose::bench
