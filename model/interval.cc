#include "model/interval.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

namespace luxpose {
namespace {

// Sorts (|residual|, fold) pairs by residual: an LSD radix sort on the residuals' bits
// (a non-negative double orders as its bit pattern), 16 bits a pass, stable.
void SortByResidual(std::vector<std::pair<double, int>>& v) {
  if (v.size() < 4096) {
    std::sort(v.begin(), v.end());
    return;
  }
  std::vector<std::pair<double, int>> tmp(v.size());
  std::vector<size_t> count(1 << 16);
  for (int shift = 0; shift < 64; shift += 16) {
    std::fill(count.begin(), count.end(), 0);
    auto digit = [shift](double d) {
      uint64_t bits;
      std::memcpy(&bits, &d, sizeof bits);
      return static_cast<size_t>((bits >> shift) & 0xffff);
    };
    for (const auto& e : v) ++count[digit(e.first)];
    size_t sum = 0;
    for (size_t& c : count) {
      size_t here = c;
      c = sum;
      sum += here;
    }
    for (const auto& e : v) tmp[count[digit(e.first)]++] = e;
    v.swap(tmp);
  }
}

// The (|residual|, fold) of every predicted row, sorted by residual. Beyond
// kMaxResiduals, every k-th residual in row order: the quantiles and the coverage are
// then within a fraction of a percent, at a fraction of the cost.
std::vector<std::pair<double, int>> SortedResiduals(const std::vector<Sample>& samples,
                                                    const std::vector<double>& pred,
                                                    const std::vector<int>& fold) {
  const size_t residuals = static_cast<size_t>(
      std::count_if(pred.begin(), pred.end(), [](double p) { return !std::isnan(p); }));
  const size_t every =
      std::max<size_t>(1, (residuals + IntervalCalibration::kMaxResiduals - 1) /
                              IntervalCalibration::kMaxResiduals);
  std::vector<std::pair<double, int>> all;
  all.reserve(residuals / every + 1);
  size_t seen = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (std::isnan(pred[i])) continue;
    if (seen++ % every == 0)
      all.push_back({std::abs(pred[i] - samples[i].true_z_mm), fold[i]});
  }
  SortByResidual(all);
  return all;
}

// How many of fold f's residuals (at positions `mine` of the sorted `all`) the interval
// calibrated on the other folds covers. The k-th smallest of the others is at the first
// position i with (i + 1) - |mine <= i| >= k.
size_t CoveredInFold(const std::vector<std::pair<double, int>>& all,
                     const std::vector<size_t>& mine, double confidence) {
  const size_t n = all.size();
  const size_t others = n - mine.size();
  const double rank = std::ceil((static_cast<double>(others) + 1) * confidence - 1e-9);
  if (others == 0 || rank > static_cast<double>(others)) {
    return mine.size();  // no interval without this fold: infinite, it covers
  }
  const size_t k = static_cast<size_t>(std::max(1.0, rank));
  size_t lo = 0, hi = n - 1;
  while (lo < hi) {
    size_t mid = (lo + hi) / 2;
    size_t in_fold = std::upper_bound(mine.begin(), mine.end(), mid) - mine.begin();
    if (mid + 1 - in_fold >= k) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
  }
  const double q = all[lo].first;
  size_t covered = 0;
  for (size_t i : mine) covered += all[i].first <= q;
  return covered;
}

// The held-out coverage over the non-empty sorted `all`: each fold judged by the
// interval calibrated on the other folds.
double HeldOutCoverage(const std::vector<std::pair<double, int>>& all, int folds,
                       double confidence) {
  const size_t n = all.size();
  std::vector<std::vector<size_t>> at(folds);  // positions of each fold's residuals
  for (size_t i = 0; i < n; ++i) at[all[i].second].push_back(i);
  size_t covered = 0;
  for (int f = 0; f < folds; ++f) {
    if (at[f].empty()) continue;
    covered += CoveredInFold(all, at[f], confidence);
  }
  return static_cast<double>(covered) / static_cast<double>(n);
}

}  // namespace

IntervalCalibration Calibrate(const std::vector<Sample>& samples,
                              const std::vector<double>& pred,
                              const std::vector<int>& fold, int folds,
                              double confidence) {
  IntervalCalibration cal;
  cal.confidence = confidence;
  const std::vector<std::pair<double, int>> all = SortedResiduals(samples, pred, fold);
  cal.count = all.size();
  if (all.empty()) return cal;
  cal.coverage = HeldOutCoverage(all, folds, confidence);
  const size_t n = all.size();
  size_t stored = std::min(n, IntervalCalibration::kMaxStored);
  for (size_t k = 0; k < stored; ++k) {
    size_t rank = stored == 1 ? 0 : k * (n - 1) / (stored - 1);
    cal.abs_residuals.push_back(all[rank].first);
  }
  return cal;
}

size_t ResidualsNeeded(double confidence) {
  // The smallest n with ceil((n + 1) * confidence) <= n.
  size_t n = 1;
  while (std::ceil((static_cast<double>(n) + 1) * confidence - 1e-9) >
         static_cast<double>(n))
    ++n;
  return n;
}

}  // namespace luxpose
