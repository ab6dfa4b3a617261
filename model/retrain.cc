#include "model/retrain.h"

#include <vector>

#include "model/interval.h"

namespace luxpose {

Result<TrainOptions> RetrainOptionsOf(const ModelVersion& m,
                                      size_t min_samples_per_range) {
  TrainOptions options;
  options.min_samples_per_range = min_samples_per_range;
  options.confidence =
      m.interval.confidence > 0 ? m.interval.confidence : kDefaultConfidence;
  std::vector<double> fixed;
  bool one_method = !m.candidates.empty(), one_features = !m.candidates.empty();
  for (const Candidate& c : m.candidates) {
    if (c.method == Method::kFixed || c.method == Method::kFixedFallback ||
        c.method == Method::kFixedShrunk)
      fixed = c.boundaries;
    one_method = one_method && c.method == m.candidates.front().method;
    one_features = one_features && c.features == m.candidates.front().features;
  }
  if (m.candidates.empty()) fixed = m.light_ranges.boundaries();  // an older version
  LUXPOSE_ASSIGN_OR_RETURN(auto ranges, LightRanges::Make(fixed));
  options.light_ranges = ranges;
  if (one_method || m.candidates.empty()) options.method = m.method;
  if (one_features || m.candidates.empty()) options.features = m.features;
  return options;
}

}  // namespace luxpose
