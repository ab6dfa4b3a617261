// Held-out error of per-range fits over lux bins, and the search for light-range
// boundaries by it.
//
// Samples are split into lux bins by cut points and into cross-validation folds; the
// moments of every (bin, fold) are summed once, so that the fit of any run of
// consecutive bins without any fold costs a subtraction and a small solve. Pure
// computation; a BinnedSet is immutable once built and safe to share between threads.
#pragma once

#include <cstddef>
#include <vector>

#include "model/features.h"
#include "model/regression.h"
#include "model/sample.h"

namespace luxpose {

class BinnedSet {
 public:
  // `cuts` ascending: bin i holds lux in [cuts[i-1], cuts[i]). Rows whose index is a
  // multiple of `search_stride` are the ones a search evaluates (all when 1).
  BinnedSet(const std::vector<Sample>& samples, const std::vector<int>& fold, int folds,
            std::vector<double> cuts, size_t search_stride);

  int bins() const { return static_cast<int>(cuts_.size()) + 1; }
  int folds() const { return folds_; }
  size_t search_stride() const { return search_stride_; }
  const std::vector<double>& cuts() const { return cuts_; }
  const std::vector<Sample>& samples() const { return samples_; }
  const Moments::Vector& origin() const { return origin_; }

  // Moments of bins [a, b): of every fold, and of fold f alone.
  Moments Sum(int a, int b) const;
  Moments SumFold(int a, int b, int f) const;

  // Rows of bins [a, b) in fold f.
  size_t Count(int a, int b, int f) const {
    return count_prefix_[static_cast<size_t>(b) * folds_ + f] -
           count_prefix_[static_cast<size_t>(a) * folds_ + f];
  }

  // Calls fn(row) for the rows of bins [a, b) in fold f; only the search's rows when
  // `search_only`.
  template <typename Fn>
  void ForEachRow(int a, int b, int f, bool search_only, Fn fn) const {
    for (int bin = a; bin < b; ++bin) {
      size_t block = static_cast<size_t>(bin) * folds_ + f;
      size_t end = search_only ? search_end_[block] : start_[block + 1];
      for (size_t i = start_[block]; i < end; ++i) fn(rows_[i]);
    }
  }

 private:
  const std::vector<Sample>& samples_;
  int folds_;
  size_t search_stride_;
  std::vector<double> cuts_;
  Moments::Vector origin_;
  // prefix_[b * folds + f]: moments of fold f over bins [0, b); total_[b] over folds.
  std::vector<Moments> prefix_;
  std::vector<Moments> total_;
  std::vector<size_t> count_prefix_;  // like prefix_, of row counts
  // Rows grouped by (bin, fold), the search's rows first in every group.
  std::vector<size_t> rows_;
  std::vector<size_t> start_;       // [bin * folds + f], one past the end at the back
  std::vector<size_t> search_end_;  // [bin * folds + f]
};

// The fits of target on `features` over bins [a, b), one per fold held out.
struct SegmentHeldOut {
  double abs_sum = 0;  // |prediction - truth| over the rows predicted
  size_t rows = 0;
  // Every fold with rows in the segment could be refitted without it, from at least
  // features + 2 stops.
  bool complete = true;
};

// Each fold's rows of bins [a, b) predicted by the segment's fit without that fold,
// with fold `skip` (-1: none) left out of everything. A search (`search_only`) over a
// set whose every row it evaluates gets the same predictions in closed form for folds
// of few rows: from the fit on all the segment's folds and the rows' leverage. Writes the
// prediction of every row predicted into `predictions` (indexed by row) when it is not
// null.
SegmentHeldOut HeldOutOfSegment(const BinnedSet& set, int a, int b, FeatureSet features,
                                Target target, int skip, size_t min_samples,
                                bool search_only, std::vector<double>* predictions);

// A partition of the bins into consecutive segments: segment k is bins
// [starts[k], starts[k + 1]), the last one ending at bins().
struct Partition {
  std::vector<int> starts;
  double holdout_mae = 0;  // over the search's rows
  bool found = false;
};

// Fewer options unless a later one improves by more than `margin` (relative): walks
// `mae` in order (simplest first; non-finite entries are unavailable) and moves to an
// option only when it beats the one chosen so far by the margin. -1 when none is
// available.
int ChooseParsimonious(const std::vector<double>& mae, double margin);

// The held-out |error| sum (over the search's rows) of every segment [a, b) at
// a * (bins + 1) + b, with fold `skip` left out (-1: none); infinity where the segment
// cannot be a range: not fitted completely (see SegmentHeldOut) from at least
// `min_samples` samples. With `base`, the table of skip -1, segments without rows of
// fold `skip` are copied from it instead of refitted.
std::vector<double> SegmentErrors(const BinnedSet& set, FeatureSet features, int skip,
                                  size_t min_samples, const std::vector<double>* base);

// The partition of lowest held-out MAE over 1..max_ranges ranges, from a SegmentErrors
// table made with the same `skip`. Among range counts, ChooseParsimonious with
// `margin`. Deterministic: ties go to the earlier cut.
Partition BestPartition(const BinnedSet& set, const std::vector<double>& errors, int skip,
                        int max_ranges, double margin);

}  // namespace luxpose
