#include "model/folds.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <unordered_map>

namespace luxpose {
namespace {

// The distinct stops, ascending, and how many rows have none.
std::vector<int32_t> DistinctStops(const std::vector<Sample>& samples, size_t* stopless) {
  std::vector<int32_t> stops;
  *stopless = 0;
  for (const Sample& s : samples) {
    if (s.stop) {
      // A run's frames of one stop come together: the repeats need no sorting.
      if (stops.empty() || stops.back() != *s.stop) stops.push_back(*s.stop);
    } else {
      ++*stopless;
    }
  }
  std::sort(stops.begin(), stops.end());
  stops.erase(std::unique(stops.begin(), stops.end()), stops.end());
  return stops;
}

}  // namespace

FoldAssignment AssignFolds(const std::vector<Sample>& samples,
                           size_t max_leave_one_out_stops,
                           size_t max_leave_one_out_samples, int k_folds) {
  size_t stopless = 0;
  const std::vector<int32_t> stops = DistinctStops(samples, &stopless);
  const size_t groups = stops.size() + stopless;
  const bool one_out =
      groups <= max_leave_one_out_stops && samples.size() <= max_leave_one_out_samples;
  FoldAssignment out;
  out.folds = one_out ? static_cast<int>(groups) : k_folds;
  out.scheme = one_out ? "leave-one-stop-out" : "k-fold by stop";

  std::unordered_map<int32_t, size_t> group_of_stop;
  group_of_stop.reserve(stops.size());
  for (size_t g = 0; g < stops.size(); ++g) group_of_stop[stops[g]] = g;
  out.fold.resize(samples.size());
  size_t next_stopless = stops.size();
  std::optional<int32_t> last_stop;
  size_t last_group = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const auto& stop = samples[i].stop;
    if (stop && stop != last_stop) {
      last_stop = stop;
      last_group = group_of_stop[*stop];
    }
    size_t g = stop ? last_group : next_stopless++;
    out.fold[i] = one_out ? static_cast<int>(g) : static_cast<int>(g % out.folds);
  }
  return out;
}

size_t StopsPredicted(const std::vector<Sample>& samples,
                      const std::vector<double>& pred) {
  int64_t lo = INT32_MAX, hi = INT32_MIN;
  for (const Sample& s : samples) {
    if (s.stop) lo = std::min<int64_t>(lo, *s.stop), hi = std::max<int64_t>(hi, *s.stop);
  }
  // Stops need not come in order: a bitmap over their values when it is small enough,
  // else the sorted distinct values.
  const bool bitmap = hi >= lo && hi - lo < (int64_t{1} << 24);
  std::vector<char> seen(bitmap ? static_cast<size_t>(hi - lo + 1) : 0);
  std::vector<int32_t> stops;
  size_t stopless = 0, distinct = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (std::isnan(pred[i])) continue;
    const auto& stop = samples[i].stop;
    if (!stop) {
      ++stopless;
    } else if (bitmap) {
      char& s = seen[static_cast<size_t>(*stop - lo)];
      distinct += !s;
      s = 1;
    } else if (stops.empty() || stops.back() != *stop) {
      stops.push_back(*stop);
    }
  }
  if (bitmap) return distinct + stopless;
  std::sort(stops.begin(), stops.end());
  return static_cast<size_t>(std::unique(stops.begin(), stops.end()) - stops.begin()) +
         stopless;
}

}  // namespace luxpose
