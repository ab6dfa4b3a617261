#include "model/paired_comparison.h"

#include <cmath>
#include <limits>

namespace luxpose {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const VerifiedAnswer* AnswerOf(const Verification& v, int64_t version) {
  for (const VerifiedAnswer& a : v.answers)
    if (a.version == version) return &a;
  return nullptr;
}

// Running sums of one side.
struct SideSums {
  double abs_error = 0;
  size_t covered = 0;
  size_t with_interval = 0;

  double Add(const Verification& v, const VerifiedAnswer& a) {
    const double e = std::abs(a.z_mm - v.true_z_mm);
    abs_error += e;
    if (a.has_interval) {
      ++with_interval;
      covered += a.z_lo_mm <= v.true_z_mm && v.true_z_mm <= a.z_hi_mm;
    }
    return e;
  }

  PairedSide Finish(int64_t version, size_t pairs) const {
    PairedSide s;
    s.version = version;
    s.mae_mm = pairs > 0 ? abs_error / static_cast<double>(pairs) : kNaN;
    s.with_interval = with_interval;
    s.coverage = with_interval > 0
                     ? static_cast<double>(covered) / static_cast<double>(with_interval)
                     : kNaN;
    return s;
  }
};

PairedVerdict VerdictOf(const PairedComparison& c) {
  if (c.pairs < kMinPairs) return PairedVerdict::kTooFew;
  if (c.difference_hi_mm < 0) return PairedVerdict::kCandidateBetter;
  if (c.difference_lo_mm > 0) return PairedVerdict::kBaselineBetter;
  return PairedVerdict::kUndecided;
}

}  // namespace

double StudentT975(size_t dof) {
  // Tabled up to 4 degrees of freedom; beyond, the Cornish-Fisher expansion about the
  // normal quantile (within 0.02% from 5 on).
  constexpr double kTable[] = {12.706204736174707, 4.302652729749464, 3.182446305284263,
                               2.776445105197799};
  if (dof <= 4) return kTable[dof == 0 ? 0 : dof - 1];
  const double z = 1.959963984540054, n = static_cast<double>(dof);
  const double z2 = z * z, z3 = z2 * z, z5 = z3 * z2, z7 = z5 * z2, z9 = z7 * z2;
  return z + (z3 + z) / (4 * n) + (5 * z5 + 16 * z3 + 3 * z) / (96 * n * n) +
         (3 * z7 + 19 * z5 + 17 * z3 - 15 * z) / (384 * n * n * n) +
         (79 * z9 + 776 * z7 + 1482 * z5 - 1920 * z3 - 945 * z) / (92160 * n * n * n * n);
}

PairedComparison ComparePaired(const std::vector<Verification>& verifications,
                               int64_t baseline, int64_t candidate) {
  PairedComparison c;
  SideSums base, cand;
  double sum = 0, sum_sq = 0;
  for (const Verification& v : verifications) {
    const VerifiedAnswer* b = AnswerOf(v, baseline);
    const VerifiedAnswer* k = AnswerOf(v, candidate);
    if (!b || !k) continue;
    ++c.verifications;
    if (!b->answered || !k->answered) continue;
    ++c.pairs;
    const double d = cand.Add(v, *k) - base.Add(v, *b);
    sum += d, sum_sq += d * d;
    c.candidate_closer += d<0, c.baseline_closer += d> 0, c.ties += d == 0;
  }
  c.baseline = base.Finish(baseline, c.pairs);
  c.candidate = cand.Finish(candidate, c.pairs);
  const double n = static_cast<double>(c.pairs);
  c.mean_difference_mm = c.pairs > 0 ? sum / n : kNaN;
  c.difference_se_mm = c.difference_lo_mm = c.difference_hi_mm = kNaN;
  if (c.pairs >= 2) {
    const double var = std::max(0.0, (sum_sq - sum * sum / n) / (n - 1));
    c.difference_se_mm = std::sqrt(var / n);
    const double half = StudentT975(c.pairs - 1) * c.difference_se_mm;
    c.difference_lo_mm = c.mean_difference_mm - half;
    c.difference_hi_mm = c.mean_difference_mm + half;
  }
  c.verdict = VerdictOf(c);
  return c;
}

}  // namespace luxpose
