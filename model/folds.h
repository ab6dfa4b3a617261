// Fold assignment for cross-validation: which fold holds out each training row, with
// the rows of one rail position always in the same fold.
//
// A position is a true (x, y, z) across every run that visited it (each rounded to
// kSamePositionMm): the runs of one rail share their stops, so holding out a stop of
// one run while another run's sample at the same place stays in would test the model
// where it was trained. The "stops" of the scheme names are these positions.
//
// For the trainer and tests. Pure computation; safe to call from any thread.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "model/sample.h"

namespace luxpose {

// True positions that round to the same multiple of this (mm, in x, y and z) are one.
inline constexpr double kSamePositionMm = 1.0;

// The position of every row, numbered from 0 in order of first appearance, and how
// many there are.
struct PositionGroups {
  std::vector<size_t> of_row;
  size_t count = 0;
};
PositionGroups GroupByPosition(const std::vector<Sample>& samples);

// Whether the samples hold more than one true position (O(n), no grouping).
bool HoldsSeveralPositions(const std::vector<Sample>& samples);

struct FoldAssignment {
  std::vector<int> fold;  // of every row, in 0..folds - 1
  int folds = 0;
  std::string scheme;        // "leave-one-stop-out" or "k-fold by stop"
  PositionGroups positions;  // of every row, grouped once for every later count
};

// Rows at one true position share a fold. Positions are numbered in order of first
// appearance; with up to `max_leave_one_out_stops` positions (and
// `max_leave_one_out_samples` samples) every position is a fold of its own, otherwise
// position g goes to fold g % k_folds.
FoldAssignment AssignFolds(const std::vector<Sample>& samples,
                           size_t max_leave_one_out_stops,
                           size_t max_leave_one_out_samples, int k_folds);

// The positions with at least one row whose `pred` is not NaN.
size_t StopsPredicted(const PositionGroups& positions, const std::vector<double>& pred);

}  // namespace luxpose
