// Lux edges: how far beyond its trained light a range may answer.
//
// A range [lo, hi) is trained on the lux its stops happened to get: a range [100, 200)
// may have seen 117 to 196 lux, and light between 100 and 117 was never tested. Whether
// it may answer there is decided by leaving the edge out: hold out the range's lowest
// (then highest) lux stops, fit the range's features on the rest, and predict them. When
// the version's interval covers them as it promises, the range answers that side as far
// beyond its trained lux as the held-out stops lay beyond the rest (never past the
// range's bound); otherwise it answers its trained lux only, and a refusal there names
// the gap (luxposectl plan says which light to add).
//
// Pure; safe from any thread.
#pragma once

#include <cstddef>
#include <vector>

#include "model/features.h"
#include "model/sample.h"

namespace luxpose {

struct IntervalCalibration;

// One side of a range.
struct LuxEdge {
  size_t held_out = 0;    // stops held out; 0 when the range had too few to check
  size_t covered = 0;     // of them, inside the interval
  double tested_lux = 0;  // how far beyond the rest's light they lay
  bool passed = false;
  double reach = 0;  // the lux the range answers to on this side
};

struct LuxEdges {
  bool checked = false;  // false for versions from before (then: the trained lux)
  LuxEdge low, high;
};

struct EdgeCheckInput {
  const std::vector<Sample>& samples;
  std::vector<size_t> rows;  // the range's
  FeatureSet features;
  double range_lo = 0, range_hi = 0;  // the range's bounds (hi may be infinite)
  size_t min_samples = 0;
};

// The share of held-out edge stops the interval must cover.
inline constexpr double kEdgeCoverage = 0.8;
// Held out per side: this share of the range's stops, at least kMinEdgeStops.
inline constexpr double kEdgeShare = 0.15;
inline constexpr size_t kMinEdgeStops = 2;

// Both edges of one range, judged with `interval` at `confidence`.
LuxEdges CheckLuxEdges(const EdgeCheckInput& in, const IntervalCalibration& interval,
                       double confidence);

}  // namespace luxpose
