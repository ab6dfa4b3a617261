// A paired comparison of two versions of one camera on the same verifications: each
// version's live error and coverage, and the mean per-verification difference of their
// absolute errors with its standard error and 95% interval, so a shadow version can be
// judged against production before it is promoted.
//
// Pure arithmetic; no I/O. Safe from any thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "model/verification.h"

namespace luxpose {

// One version's record over the paired verifications.
struct PairedSide {
  int64_t version = 0;
  double mae_mm = 0;  // mean |corrected - true z| over the pairs
  // Share of the pairs whose interval held the true z, over `with_interval` of them
  // (NaN when none had an interval).
  double coverage = 0;
  size_t with_interval = 0;
};

enum class PairedVerdict {
  kTooFew,     // fewer than kMinPairs pairs: no interval to judge by
  kUndecided,  // the 95% interval of the difference holds zero
  kCandidateBetter,
  kBaselineBetter,
};

struct PairedComparison {
  PairedSide baseline, candidate;
  // Verifications that both versions were asked (answered or refused), and of those the
  // pairs: both answered.
  size_t verifications = 0;
  size_t pairs = 0;
  // Per pair d = |candidate error| - |baseline error| (negative: the candidate is
  // closer); its mean, standard error, and 95% interval (Student t on pairs - 1 degrees
  // of freedom). NaN where undefined.
  double mean_difference_mm = 0;
  double difference_se_mm = 0;
  double difference_lo_mm = 0, difference_hi_mm = 0;
  // Pairs where the candidate was closer, farther, equally close.
  size_t candidate_closer = 0, baseline_closer = 0, ties = 0;
  PairedVerdict verdict = PairedVerdict::kTooFew;
};

// Fewer pairs than this give no verdict.
inline constexpr size_t kMinPairs = 3;

// `baseline` against `candidate` (version numbers) over the verifications that have an
// answer of both.
PairedComparison ComparePaired(const std::vector<Verification>& verifications,
                               int64_t baseline, int64_t candidate);

// The two-sided 95% quantile of Student's t with `dof` degrees of freedom (dof >= 1).
double StudentT975(size_t dof);

}  // namespace luxpose
