// A candidate correction's layout (which lux bins of a BinnedSet form each light range,
// with the features it uses) and its fits and predictions: in-sample, held out by fold.
//
// For the trainer and tests. Pure computation; safe to call from any thread.
#pragma once

#include <algorithm>
#include <cstddef>
#include <optional>
#include <vector>

#include "model/features.h"
#include "model/range_search.h"
#include "model/regression.h"
#include "model/sample.h"
#include "model/shrinkage.h"

namespace luxpose {

// One way to correct: which bins of `set` form each light range, and the features.
// Empty `starts`: nothing could be fitted.
struct RangeConfig {
  const BinnedSet* set = nullptr;
  std::vector<int> starts;  // segment k is bins [starts[k], starts[k + 1] or bins())
  FeatureSet features;
  // A segment that cannot be fitted is predicted by the fit over all bins instead.
  bool fallback = false;
  // Above 0: each segment's slopes shrunk toward the fit over all bins by this
  // strength (see SolveShrunk).
  double shrink = 0;

  int segments() const { return static_cast<int>(starts.size()); }
  int end(int k) const { return k + 1 < segments() ? starts[k + 1] : set->bins(); }
  std::vector<double> Boundaries() const {
    std::vector<double> b;
    for (int k = 1; k < segments(); ++k) b.push_back(set->cuts()[starts[k] - 1]);
    return b;
  }
  int SegmentOf(double lux) const {
    const auto& cuts = set->cuts();
    int bin =
        static_cast<int>(std::upper_bound(cuts.begin(), cuts.end(), lux) - cuts.begin());
    return static_cast<int>(std::upper_bound(starts.begin(), starts.end(), bin) -
                            starts.begin()) -
           1;
  }
};

// Every bin of `set` a range of its own (with `fallback`, see RangeConfig).
RangeConfig EveryBin(const BinnedSet& set, FeatureSet features, bool fallback = false);

// The true and the tracker's measured value of a target.
double TruthOf(const Sample& s, Target t);
double RawOf(const Sample& s, Target t);

// Every fold predicted by each range's fit without it, fold `skip` left out; the
// predictions (NaN where none) go to `pred` when it is not null.
SegmentHeldOut HeldOutOf(const RangeConfig& c, Target t, int skip, size_t min_samples,
                         bool search_only, std::vector<double>* pred);
// Its mean absolute error; infinity when it predicted nothing.
double MaeOf(const SegmentHeldOut& h);

// Each range's fit without fold `skip` (-1: none), empty where it cannot be fitted.
std::vector<std::optional<Coefficients>> FitsOf(const RangeConfig& c, Target t, int skip,
                                                size_t min_samples);

// The figures of predictions `pred` (NaN: none) of every sample.
Figures FiguresOf(const std::vector<Sample>& samples, const std::vector<double>& pred,
                  Target t);

// The predictions of a config fitted on all rows (NaN where none).
std::vector<double> InSample(const RangeConfig& c, Target t, size_t min_samples);
// Each fold's rows predicted without that fold (NaN where none).
std::vector<double> HeldOutPredictions(const RangeConfig& c, Target t, size_t min_samples,
                                       const std::vector<int>& fold);
// The figures of InSample and HeldOutPredictions, without keeping the predictions.
Figures InSampleFigures(const RangeConfig& c, Target t, size_t min_samples);
Figures HeldOutFigures(const RangeConfig& c, Target t, size_t min_samples,
                       const std::vector<int>& fold);

// Per strength of kShrinkStrengths, the mean absolute z error over every `stride`-th
// row (of `rows`, the rows of each fold) of every fold but `skip`, each predicted by
// `c` shrunk at that strength and fitted without it and without `skip` (-1: none);
// infinity where none could be predicted. Refits every segment per fold from one
// decomposition for all strengths: the closed-form held-out errors do not cover
// shrunk configs.
PerStrength ShrunkHeldOutMaes(const RangeConfig& c,
                              const std::vector<std::vector<size_t>>& rows, int skip,
                              size_t min_samples, size_t stride);

// The z of the rows of fold o predicted by `c` fitted without fold o, into `pred`.
void PredictFold(const RangeConfig& c, const std::vector<size_t>& rows, int o,
                 size_t min_samples, std::vector<double>& pred);

}  // namespace luxpose
