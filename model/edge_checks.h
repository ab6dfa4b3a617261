// Edge checks: how far beyond its trained light and depth a range may answer.
//
// A range [lo, hi) is trained on the lux its stops happened to get: a range [100, 200)
// may have seen 117 to 196 lux, and light between 100 and 117 was never tested; so with
// its depth, where light drawn stop by stop left its farthest stop at 1020 mm of a rail
// that went to 1060. Whether it may answer beyond is decided by leaving the edge out:
// hold out the range's lowest (then highest) stops in that input, fit the range's
// features on the rest, and predict them. When the version's interval covers them as it
// promises, the range answers that side half as far beyond its trained span as the
// held-out stops lay beyond the rest (a fit tested over a distance is trusted over half
// of it beyond all its data; never past the range's bound); otherwise it answers its
// trained span only, and a refusal there names the gap (the plan says which runs to
// add).
//
// Pure; safe from any thread.
#pragma once

#include <cstddef>
#include <vector>

#include "model/features.h"
#include "model/sample.h"

namespace luxpose {

struct IntervalCalibration;

// One side of a range in one input.
struct EdgeCheck {
  size_t held_out = 0;  // stops held out; 0 when the range had too few to check
  size_t covered = 0;   // of them, inside the interval
  double tested = 0;    // how far beyond the rest they lay (lux, or mm of measured z)
  bool passed = false;
  double reach = 0;  // how far the range answers on this side (kReachShare * tested)
};

struct Edges {
  bool checked = false;  // false for versions from before (then: the trained span)
  EdgeCheck low, high;
};

// The inputs whose edges are checked: the measured lux, and the measured z.
enum class EdgeInput { kLux, kZ };

struct EdgeCheckInput {
  const std::vector<Sample>& samples;
  std::vector<size_t> rows;  // the range's
  FeatureSet features;
  double lo = 0, hi = 0;  // how far a reach may go (the range's bounds; hi may be inf)
  size_t min_samples = 0;
};

// The share of held-out edge stops the interval must cover.
inline constexpr double kEdgeCoverage = 0.8;
// Held out per side: this share of the range's stops, at least kMinEdgeStops.
inline constexpr double kEdgeShare = 0.15;
inline constexpr size_t kMinEdgeStops = 2;
// A side that passed answers this share of `tested` beyond the trained span.
inline constexpr double kReachShare = 0.5;

// Both edges of one range in `input`, judged with `interval` at `confidence`.
Edges CheckEdges(const EdgeCheckInput& in, EdgeInput input,
                 const IntervalCalibration& interval, double confidence);

}  // namespace luxpose
