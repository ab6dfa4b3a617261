#include "model/edge_checks.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "model/interval.h"
#include "model/regression.h"

namespace luxpose {
namespace {

using Value = double (*)(const Sample&);

Value ValueOf(EdgeInput input) {
  if (input == EdgeInput::kLux) return [](const Sample& s) { return s.measured.lux; };
  return [](const Sample& s) { return s.measured.z_mm; };
}

// How many of the sorted rows form the edge to hold out: the share of them, at least
// kMinEdgeStops, never splitting rows of one value; 0 when the rest would be too few
// to fit.
size_t EdgeCount(const std::vector<Sample>& samples, const std::vector<size_t>& sorted,
                 Value value, size_t min_samples) {
  size_t n =
      std::max(kMinEdgeStops, static_cast<size_t>(std::ceil(kEdgeShare * sorted.size())));
  while (n < sorted.size() && value(samples[sorted[n]]) == value(samples[sorted[n - 1]]))
    ++n;
  return sorted.size() >= n + std::max(min_samples, kMinSamplesFloor) ? n : 0;
}

// Holds out the first `n` of `sorted` and predicts them with the rest's fit.
EdgeCheck HoldOutEdge(const EdgeCheckInput& in, const std::vector<size_t>& sorted,
                      size_t n, Value value, const IntervalCalibration& interval,
                      double confidence) {
  EdgeCheck e;
  // The rest summed in the rows' own order, as the samples lie in memory.
  std::vector<char> held(in.samples.size());
  for (size_t i = 0; i < n; ++i) held[sorted[i]] = 1;
  const Sample& origin = in.samples[sorted[n]];
  const Moments::Vector about = Moments::Origin(origin);
  Moments m;
  for (size_t r : in.rows) {
    if (!held[r]) m.Add(Moments::Row(in.samples[r], about));
  }
  auto fit = SolveMoments(m, origin, in.min_samples, in.features);
  if (!fit.ok()) return e;
  e.held_out = n;
  e.tested = std::abs(value(origin) - value(in.samples[sorted.front()]));
  for (size_t i = 0; i < n; ++i) {
    const Sample& s = in.samples[sorted[i]];
    const double z = fit->coef.Apply(s.measured);
    const double half = HalfWidthAt(interval, confidence, z, s.measured.lux);
    if (std::isfinite(half) && std::abs(z - s.true_z_mm) <= half) ++e.covered;
  }
  e.passed = e.tested > 0 &&
             static_cast<double>(e.covered) >= kEdgeCoverage * static_cast<double>(n);
  return e;
}

// One side: `sorted` runs from that edge inwards; `toward` is -1 for the low side.
EdgeCheck CheckSide(const EdgeCheckInput& in, const std::vector<size_t>& sorted,
                    Value value, int toward, double bound,
                    const IntervalCalibration& interval, double confidence) {
  const double edge = value(in.samples[sorted.front()]);
  const size_t n = EdgeCount(in.samples, sorted, value, in.min_samples);
  EdgeCheck e =
      n > 0 ? HoldOutEdge(in, sorted, n, value, interval, confidence) : EdgeCheck{};
  e.reach = edge;
  if (e.passed) {
    const double far = edge + toward * kReachShare * e.tested;
    e.reach = toward < 0 ? std::max(bound, far) : std::min(bound, far);
  }
  return e;
}

}  // namespace

Edges CheckEdges(const EdgeCheckInput& in, EdgeInput input,
                 const IntervalCalibration& interval, double confidence) {
  Edges out;
  if (in.rows.empty()) return out;
  const Value value = ValueOf(input);
  // Sorted as (value, row) pairs: the values read once, in row order.
  std::vector<std::pair<double, size_t>> keyed;
  keyed.reserve(in.rows.size());
  for (size_t r : in.rows) keyed.emplace_back(value(in.samples[r]), r);
  std::stable_sort(keyed.begin(), keyed.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<size_t> up;
  up.reserve(keyed.size());
  for (const auto& [v, r] : keyed) up.push_back(r);
  const std::vector<size_t> down(up.rbegin(), up.rend());
  out.checked = true;
  out.low = CheckSide(in, up, value, -1, in.lo, interval, confidence);
  out.high = CheckSide(in, down, value, +1, in.hi, interval, confidence);
  return out;
}

}  // namespace luxpose
