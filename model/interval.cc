#include "model/interval.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

#include "common/text.h"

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

// The half-width calibrated without fold f (its residuals at positions `mine` of the
// sorted `all`): the k-th smallest of the others, at the first position i with
// (i + 1) - |mine <= i| >= k. Infinite when the others are too few.
double HalfWidthWithoutFold(const std::vector<std::pair<double, int>>& all,
                            const std::vector<size_t>& mine, double confidence) {
  const size_t n = all.size();
  const size_t others = n - mine.size();
  const double rank = std::ceil((static_cast<double>(others) + 1) * confidence - 1e-9);
  if (others == 0 || rank > static_cast<double>(others))
    return std::numeric_limits<double>::infinity();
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
  return all[lo].first;
}

// Per fold, the half-width of the interval calibrated on the other folds.
std::vector<double> FoldHalfWidths(const std::vector<std::pair<double, int>>& all,
                                   int folds, double confidence) {
  std::vector<std::vector<size_t>> at(folds);  // positions of each fold's residuals
  for (size_t i = 0; i < all.size(); ++i) at[all[i].second].push_back(i);
  std::vector<double> width(folds, std::numeric_limits<double>::infinity());
  for (int f = 0; f < folds; ++f) {
    if (!at[f].empty()) width[f] = HalfWidthWithoutFold(all, at[f], confidence);
  }
  return width;
}

// The held-out coverage over the non-empty sorted `all`: each fold judged by the
// interval calibrated on the other folds.
double HeldOutCoverage(const std::vector<std::pair<double, int>>& all,
                       const std::vector<double>& width) {
  size_t covered = 0;
  for (const auto& [residual, f] : all) covered += residual <= width[f];
  return static_cast<double>(covered) / static_cast<double>(all.size());
}

// Sums over the predicted samples of one group.
struct GroupSums {
  size_t count = 0, covered = 0, finite = 0;
  double width = 0;
  void Add(double residual, double half_width) {
    ++count;
    covered += residual <= half_width;
    if (std::isfinite(half_width)) {
      ++finite;
      width += half_width;
    }
  }
  CoverageGroup Group(std::string label, double lo, double hi) const {
    CoverageGroup g{std::move(label), lo, hi, count};
    g.coverage = count ? static_cast<double>(covered) / count : 0;
    g.mean_half_width_mm = finite ? width / finite : 0;
    return g;
  }
};

// Coverage within each third of the true depth span of the predicted samples.
std::vector<CoverageGroup> ByDepth(const std::vector<Sample>& samples,
                                   const std::vector<double>& pred,
                                   const std::vector<int>& fold,
                                   const std::vector<double>& width) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (std::isnan(pred[i])) continue;
    lo = std::min(lo, samples[i].true_z_mm);
    hi = std::max(hi, samples[i].true_z_mm);
  }
  if (!(hi >= lo)) return {};
  const double step = (hi - lo) / 3;
  GroupSums sums[3];
  for (size_t i = 0; i < samples.size(); ++i) {
    if (std::isnan(pred[i])) continue;
    int third =
        step > 0 ? std::min(2, static_cast<int>((samples[i].true_z_mm - lo) / step)) : 0;
    sums[third].Add(std::abs(pred[i] - samples[i].true_z_mm), width[fold[i]]);
  }
  const char* names[] = {"near", "middle", "far"};
  std::vector<CoverageGroup> out;
  for (int k = 0; k < 3; ++k) {
    double a = lo + k * step, b = k == 2 ? hi : lo + (k + 1) * step;
    out.push_back(sums[k].Group(std::string(names[k]) + " [" + ShowNumber(a, 4) + ", " +
                                    ShowNumber(b, 4) + (k == 2 ? "] mm" : ") mm"),
                                a, b));
  }
  return out;
}

// Coverage within each light range.
std::vector<CoverageGroup> ByRange(const std::vector<Sample>& samples,
                                   const std::vector<double>& pred,
                                   const std::vector<int>& fold,
                                   const std::vector<double>& width,
                                   const LightRanges& ranges) {
  std::vector<GroupSums> sums(ranges.count());
  for (size_t i = 0; i < samples.size(); ++i) {
    if (std::isnan(pred[i])) continue;
    sums[ranges.RangeOf(samples[i].measured.lux)].Add(
        std::abs(pred[i] - samples[i].true_z_mm), width[fold[i]]);
  }
  std::vector<CoverageGroup> out;
  for (size_t r = 0; r < sums.size(); ++r) {
    int range = static_cast<int>(r);
    out.push_back(
        sums[r].Group(ranges.Describe(range), ranges.lo(range), ranges.hi(range)));
  }
  return out;
}

}  // namespace

IntervalCalibration Calibrate(const std::vector<Sample>& samples,
                              const std::vector<double>& pred,
                              const std::vector<int>& fold, int folds, double confidence,
                              const LightRanges& ranges) {
  IntervalCalibration cal;
  cal.confidence = confidence;
  const std::vector<std::pair<double, int>> all = SortedResiduals(samples, pred, fold);
  cal.count = all.size();
  if (all.empty()) return cal;
  const std::vector<double> width = FoldHalfWidths(all, folds, confidence);
  cal.coverage = HeldOutCoverage(all, width);
  cal.by_depth = ByDepth(samples, pred, fold, width);
  cal.by_range = ByRange(samples, pred, fold, width, ranges);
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
