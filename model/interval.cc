#include "model/interval.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

#include "common/text.h"
#include "model/candidates.h"
#include "model/folds.h"
#include "model/refusal.h"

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

// One held-out residual: its size, what its scale follows, and where it is reported.
struct Held {
  double abs = 0;
  double depth = 0;  // the held-out corrected z
  double lux = 0;
  double true_z = 0;
  int fold = 0;
};

// Every predicted row of `h`, beyond kMaxResiduals every k-th in row order: the
// quantiles and the coverage are then within a fraction of a percent, at a fraction of
// the cost.
std::vector<Held> HeldResiduals(const HeldOutSet& h) {
  auto usable = [&h](size_t i) {
    return !std::isnan(h.pred[i]) && !std::isnan(h.depth[i]);
  };
  size_t residuals = 0;
  for (size_t i = 0; i < h.samples.size(); ++i) residuals += usable(i);
  const size_t every =
      std::max<size_t>(1, (residuals + IntervalCalibration::kMaxResiduals - 1) /
                              IntervalCalibration::kMaxResiduals);
  std::vector<Held> all;
  all.reserve(residuals / every + 1);
  size_t seen = 0;
  for (size_t i = 0; i < h.samples.size(); ++i) {
    if (!usable(i) || seen++ % every != 0) continue;
    const Sample& s = h.samples[i];
    all.push_back({std::abs(h.pred[i] - TruthOf(s, h.target)), h.depth[i], s.measured.lux,
                   s.true_z_mm, h.split.fold[i]});
  }
  return all;
}

// The scales are judged on at most this many residuals (every k-th in row order):
// coverage then within a fraction of a percent, at a fifth of the cost for the
// largest runs; the served scale is fitted on all of them.
constexpr size_t kMaxJudged = 20000;

std::vector<Held> Thinned(const std::vector<Held>& held, size_t most) {
  if (held.size() <= most) return held;
  const size_t every = (held.size() + most - 1) / most;
  std::vector<Held> out;
  out.reserve(held.size() / every + 1);
  for (size_t i = 0; i < held.size(); i += every) out.push_back(held[i]);
  return out;
}

// (|residual| / scale, fold) of every residual, sorted.
std::vector<std::pair<double, int>> SortedScores(const std::vector<Held>& held,
                                                 const IntervalScale& scale) {
  std::vector<std::pair<double, int>> all;
  all.reserve(held.size());
  for (const Held& e : held) all.push_back({e.abs / scale.At(e.depth, e.lux), e.fold});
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

// The constant interval's half-width of every residual: its fold's, calibrated on the
// other folds.
std::vector<double> ConstantWidths(const std::vector<Held>& held, int folds,
                                   double confidence) {
  const std::vector<double> fold_width =
      FoldHalfWidths(SortedScores(held, IntervalScale()), folds, confidence);
  std::vector<double> width;
  width.reserve(held.size());
  for (const Held& e : held) width.push_back(fold_width[e.fold]);
  return width;
}

// The k-th smallest (1-based) of `scores`, reordering them; infinity when k > size.
double KthSmallest(std::vector<double>& scores, size_t k) {
  if (k == 0 || k > scores.size()) return std::numeric_limits<double>::infinity();
  std::nth_element(scores.begin(), scores.begin() + (k - 1), scores.end());
  return scores[k - 1];
}

// The half-width of every residual under a scale of `kind`: the scale fitted and the
// quantile taken on the other folds, times that scale at the residual.
std::vector<double> ScaledWidths(ScaleKind kind, const std::vector<Held>& held, int folds,
                                 double confidence) {
  std::vector<ScaleSums> of_fold(folds);
  ScaleSums total;
  for (const Held& e : held) {
    double x = ScaleRegressor(kind, e.depth, e.lux);
    of_fold[e.fold].Add(x, e.abs);
    total.Add(x, e.abs);
  }
  std::vector<std::vector<size_t>> rows(folds);
  for (size_t i = 0; i < held.size(); ++i) rows[held[i].fold].push_back(i);
  std::vector<double> width(held.size(), std::numeric_limits<double>::infinity());
  std::vector<double> scores;
  for (int f = 0; f < folds; ++f) {
    if (rows[f].empty()) continue;
    const IntervalScale scale = FitScale(kind, total - of_fold[f]);
    scores.clear();
    for (const Held& e : held) {
      if (e.fold != f) scores.push_back(e.abs / scale.At(e.depth, e.lux));
    }
    const double others = static_cast<double>(scores.size());
    const double rank = std::ceil((others + 1) * confidence - 1e-9);
    const double q = rank > others
                         ? std::numeric_limits<double>::infinity()
                         : KthSmallest(scores, static_cast<size_t>(std::max(1.0, rank)));
    for (size_t i : rows[f]) width[i] = q * scale.At(held[i].depth, held[i].lux);
  }
  return width;
}

std::vector<double> WidthsOf(ScaleKind kind, const std::vector<Held>& held, int folds,
                             double confidence) {
  return kind == ScaleKind::kConstant ? ConstantWidths(held, folds, confidence)
                                      : ScaledWidths(kind, held, folds, confidence);
}

// Sums over the residuals of one group.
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
  double Coverage() const { return count ? static_cast<double>(covered) / count : 0; }
  CoverageGroup Group(std::string label, double lo, double hi) const {
    CoverageGroup g{std::move(label), lo, hi, count};
    g.coverage = Coverage();
    g.mean_half_width_mm = finite ? width / finite : 0;
    return g;
  }
};

// Coverage within each third of the true depth span of the residuals.
std::vector<CoverageGroup> ByDepth(const std::vector<Held>& held,
                                   const std::vector<double>& width) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Held& e : held) {
    lo = std::min(lo, e.true_z);
    hi = std::max(hi, e.true_z);
  }
  if (!(hi >= lo)) return {};
  const double step = (hi - lo) / 3;
  GroupSums sums[3];
  for (size_t i = 0; i < held.size(); ++i) {
    int third =
        step > 0 ? std::min(2, static_cast<int>((held[i].true_z - lo) / step)) : 0;
    sums[third].Add(held[i].abs, width[i]);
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
std::vector<CoverageGroup> ByRange(const std::vector<Held>& held,
                                   const std::vector<double>& width,
                                   const LightRanges& ranges) {
  std::vector<GroupSums> sums(ranges.count());
  for (size_t i = 0; i < held.size(); ++i)
    sums[ranges.RangeOf(held[i].lux)].Add(held[i].abs, width[i]);
  std::vector<CoverageGroup> out;
  for (size_t r = 0; r < sums.size(); ++r) {
    int range = static_cast<int>(r);
    out.push_back(
        sums[r].Group(ranges.Describe(range), ranges.lo(range), ranges.hi(range)));
  }
  return out;
}

// The interval score of a residual under half-width `width`.
double IntervalScore(double residual, double width, double confidence) {
  return 2 * width + 2 / (1 - confidence) * std::max(0.0, residual - width);
}

// A scale judged by the widths it gives: valid when its coverage reaches `required`
// overall and `required_third` in every depth third with residuals.
ScaleCandidate JudgeScale(ScaleKind kind, const std::vector<Held>& held,
                          const std::vector<double>& width, double confidence,
                          double required, double required_third) {
  GroupSums all;
  double score = 0;
  for (size_t i = 0; i < held.size(); ++i) {
    all.Add(held[i].abs, width[i]);
    score += IntervalScore(held[i].abs, width[i], confidence);
  }
  ScaleCandidate c;
  c.kind = kind;
  // Some stop had no finite interval (too few residuals without it): the scale is not
  // valid, and its width and score, infinite, are reported 0.
  const bool every_finite = all.finite == all.count;
  c.mean_interval_score_mm = every_finite ? score / static_cast<double>(held.size()) : 0;
  CoverageGroup overall = all.Group("", 0, 0);
  c.coverage = overall.coverage;
  c.mean_half_width_mm = every_finite ? overall.mean_half_width_mm : 0;
  c.by_depth = ByDepth(held, width);
  c.valid = c.coverage >= required && every_finite;
  for (const CoverageGroup& g : c.by_depth)
    c.valid = c.valid && (g.count == 0 || g.coverage >= required_third);
  return c;
}

// Per fold, the sum of the interval scores of its residuals.
std::vector<double> FoldScores(const std::vector<Held>& held,
                               const std::vector<double>& width, double confidence,
                               int folds) {
  std::vector<double> sums(folds, 0);
  for (size_t i = 0; i < held.size(); ++i)
    sums[held[i].fold] += IntervalScore(held[i].abs, width[i], confidence);
  return sums;
}

// The standard error of the mean per-residual score difference of two scales, with the
// folds as clusters (the residuals of one stop are not independent).
double PairedError(const std::vector<double>& a, const std::vector<double>& b, size_t n) {
  const size_t folds = a.size();
  if (folds < 2 || n == 0) return 0;
  double mean = 0;
  for (size_t f = 0; f < folds; ++f) mean += a[f] - b[f];
  mean /= static_cast<double>(folds);
  double ss = 0;
  for (size_t f = 0; f < folds; ++f) ss += (a[f] - b[f] - mean) * (a[f] - b[f] - mean);
  return std::sqrt(ss * folds / (folds - 1)) / static_cast<double>(n);
}

// The valid scale of the lowest mean interval score, or the constant one when it is
// valid and within one standard error of that (the one-standard-error rule: the scaled
// kinds each fit two numbers, the constant none); constant when none is valid.
size_t ChooseScale(const std::vector<ScaleCandidate>& candidates,
                   const std::vector<std::vector<double>>& fold_scores, size_t n) {
  int best = -1;
  for (size_t k = 0; k < candidates.size(); ++k) {
    if (!candidates[k].valid) continue;
    if (best < 0 ||
        candidates[k].mean_interval_score_mm < candidates[best].mean_interval_score_mm)
      best = static_cast<int>(k);
  }
  if (best <= 0) return 0;
  const double gap =
      candidates[0].mean_interval_score_mm - candidates[best].mean_interval_score_mm;
  if (candidates[0].valid && gap <= PairedError(fold_scores[0], fold_scores[best], n))
    return 0;
  return static_cast<size_t>(best);
}

// The normalized residuals' root mean square.
double ScoreRms(const std::vector<std::pair<double, int>>& scores) {
  double sum = 0;
  for (const auto& [score, fold] : scores) sum += score * score;
  return scores.empty() ? 0 : std::sqrt(sum / static_cast<double>(scores.size()));
}

}  // namespace

IntervalCalibration Calibrate(const HeldOutSet& h, double confidence,
                              const LightRanges& ranges,
                              std::optional<ScaleKind> forced) {
  IntervalCalibration cal;
  cal.confidence = confidence;
  const std::vector<Held> held = HeldResiduals(h);
  cal.count = held.size();
  if (held.empty()) return cal;
  cal.stops = StopsPredicted(h.split.positions, h.pred);
  cal.required_coverage = RequiredCoverage(confidence, cal.stops);
  const double required_third = RequiredCoverage(confidence, (cal.stops + 2) / 3);
  const std::vector<Held> judged = Thinned(held, kMaxJudged);
  std::vector<std::vector<double>> widths, fold_scores;
  for (ScaleKind kind : kScaleKinds) {
    widths.push_back(WidthsOf(kind, judged, h.split.folds, confidence));
    fold_scores.push_back(FoldScores(judged, widths.back(), confidence, h.split.folds));
    cal.scale_candidates.push_back(JudgeScale(kind, judged, widths.back(), confidence,
                                              cal.required_coverage, required_third));
  }
  const size_t chosen = forced
                            ? static_cast<size_t>(*forced)
                            : ChooseScale(cal.scale_candidates, fold_scores, held.size());
  ScaleCandidate& serves = cal.scale_candidates[chosen];
  serves.chosen = true;
  cal.coverage = serves.coverage;
  cal.by_depth = serves.by_depth;
  cal.by_range = ByRange(judged, widths[chosen], ranges);

  ScaleSums sums;
  for (const Held& e : held) sums.Add(ScaleRegressor(serves.kind, e.depth, e.lux), e.abs);
  cal.scale = FitScale(serves.kind, sums);
  const std::vector<std::pair<double, int>> all = SortedScores(held, cal.scale);
  cal.score_rms = ScoreRms(all);
  const size_t n = all.size();
  size_t stored = std::min(n, IntervalCalibration::kMaxStored);
  for (size_t k = 0; k < stored; ++k) {
    size_t rank = stored == 1 ? 0 : k * (n - 1) / (stored - 1);
    cal.abs_residuals.push_back(all[rank].first);
  }
  return cal;
}

std::vector<CoverageGroup> CoverageByDepth(const std::vector<JudgedAnswer>& answers) {
  std::vector<Held> held;
  std::vector<double> width;
  for (const JudgedAnswer& a : answers) {
    held.push_back({a.abs_error, 0, a.lux, a.true_z, 0});
    width.push_back(a.half_width);
  }
  return held.empty() ? std::vector<CoverageGroup>() : ByDepth(held, width);
}

double RequiredCoverage(double confidence, size_t stops) {
  if (stops == 0) return confidence;
  return confidence - 2 * std::sqrt(confidence * (1 - confidence) / stops);
}

double StandardDeviationAt(const IntervalCalibration& cal, double z_mm, double lux) {
  double rms = cal.score_rms;
  if (!(rms > 0) && !cal.abs_residuals.empty()) {
    double sum = 0;
    for (double r : cal.abs_residuals) sum += r * r;
    rms = std::sqrt(sum / static_cast<double>(cal.abs_residuals.size()));
  }
  return rms * cal.scale.At(z_mm, lux);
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

namespace luxpose {

Result<double> ConfidenceOf(double requested) {
  if (requested == 0) return kDefaultConfidence;
  if (!(requested > 0 && requested < 1)) {
    return InvalidArgument(
        "confidence " + ShowNumber(requested, 6) +
            " is outside (0, 1); give e.g. 0.95, or 0 for the default",
        ErrorInfo{"INVALID_CONFIDENCE", {{"value", MetadataNumber(requested)}}});
  }
  return requested;
}

}  // namespace luxpose
