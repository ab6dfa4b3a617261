// Fold assignment for cross-validation: which fold holds out each training row, with
// the rows of one rail stop always in the same fold.
//
// For the trainer and tests. Pure computation; safe to call from any thread.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "model/sample.h"

namespace luxpose {

struct FoldAssignment {
  std::vector<int> fold;  // of every row, in 0..folds - 1
  int folds = 0;
  std::string scheme;  // "leave-one-stop-out" or "k-fold by stop"
};

// Rows that share a rail stop share a fold. Stops are taken in ascending order, then
// stop-less rows (each a stop of its own) in row order; with up to
// `max_leave_one_out_stops` stops (and `max_leave_one_out_samples` samples) every stop
// is a fold of its own, otherwise stop g goes to fold g % k_folds.
FoldAssignment AssignFolds(const std::vector<Sample>& samples,
                           size_t max_leave_one_out_stops,
                           size_t max_leave_one_out_samples, int k_folds);

// The stops (a stop-less row counts as a stop of its own) with at least one row whose
// `pred` is not NaN.
size_t StopsPredicted(const std::vector<Sample>& samples,
                      const std::vector<double>& pred);

}  // namespace luxpose
