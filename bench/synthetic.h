// Synthetic calibration runs of any size for benchmarks: rail stops with a light- and
// depth-dependent error like the real tracker's. Deterministic for a seed.
#pragma once

#include <cstdint>
#include <vector>

#include "model/sample.h"

namespace luxpose::bench {

// `n` samples, 100 per rail stop, lux sweeping 120..216 (the three default ranges).
std::vector<Sample> SyntheticRun(size_t n, uint32_t seed);

}  // namespace luxpose::bench
