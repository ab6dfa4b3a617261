#include "model/lux_edges.h"

#include <algorithm>
#include <cmath>

#include "model/interval.h"
#include "model/regression.h"

namespace luxpose {
namespace {

double LuxOf(const Sample& s) { return s.measured.lux; }

// How many of the lux-sorted rows form the edge to hold out: the share of them, at
// least kMinEdgeStops, never splitting rows of one light; 0 when the rest would be too
// few to fit.
size_t EdgeCount(const std::vector<Sample>& samples, const std::vector<size_t>& sorted,
                 size_t min_samples) {
  size_t n =
      std::max(kMinEdgeStops, static_cast<size_t>(std::ceil(kEdgeShare * sorted.size())));
  while (n < sorted.size() && LuxOf(samples[sorted[n]]) == LuxOf(samples[sorted[n - 1]]))
    ++n;
  return sorted.size() >= n + std::max(min_samples, kMinSamplesFloor) ? n : 0;
}

// Holds out the first `n` of `sorted` and predicts them with the rest's fit.
LuxEdge HoldOutEdge(const EdgeCheckInput& in, const std::vector<size_t>& sorted, size_t n,
                    const IntervalCalibration& interval, double confidence) {
  LuxEdge e;
  const std::vector<size_t> rest(sorted.begin() + n, sorted.end());
  Moments m;
  const Sample& origin = in.samples[rest.front()];
  for (size_t r : rest) m.Add(in.samples[r], origin);
  auto fit = SolveMoments(m, origin, in.min_samples, in.features);
  if (!fit.ok()) return e;
  e.held_out = n;
  const double edge = LuxOf(in.samples[sorted.front()]);
  e.tested_lux = std::abs(LuxOf(in.samples[rest.front()]) - edge);
  for (size_t i = 0; i < n; ++i) {
    const Sample& s = in.samples[sorted[i]];
    const double z = fit->coef.Apply(s.measured);
    const double half = HalfWidthAt(interval, confidence, z, s.measured.lux);
    if (std::isfinite(half) && std::abs(z - s.true_z_mm) <= half) ++e.covered;
  }
  e.passed = e.tested_lux > 0 &&
             static_cast<double>(e.covered) >= kEdgeCoverage * static_cast<double>(n);
  return e;
}

// One side: `sorted` runs from that edge inwards; `toward` is -1 for the low side.
LuxEdge CheckSide(const EdgeCheckInput& in, const std::vector<size_t>& sorted, int toward,
                  double bound, const IntervalCalibration& interval, double confidence) {
  const double edge = LuxOf(in.samples[sorted.front()]);
  const size_t n = EdgeCount(in.samples, sorted, in.min_samples);
  LuxEdge e = n > 0 ? HoldOutEdge(in, sorted, n, interval, confidence) : LuxEdge{};
  e.reach = edge;
  if (e.passed) {
    const double far = edge + toward * e.tested_lux;
    e.reach = toward < 0 ? std::max(bound, far) : std::min(bound, far);
  }
  return e;
}

}  // namespace

LuxEdges CheckLuxEdges(const EdgeCheckInput& in, const IntervalCalibration& interval,
                       double confidence) {
  LuxEdges out;
  if (in.rows.empty()) return out;
  std::vector<size_t> up = in.rows;
  std::stable_sort(up.begin(), up.end(), [&](size_t a, size_t b) {
    return LuxOf(in.samples[a]) < LuxOf(in.samples[b]);
  });
  const std::vector<size_t> down(up.rbegin(), up.rend());
  out.checked = true;
  out.low = CheckSide(in, up, -1, in.range_lo, interval, confidence);
  out.high = CheckSide(in, down, +1, in.range_hi, interval, confidence);
  return out;
}

}  // namespace luxpose
