#include "model/candidates.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "model/shrinkage.h"

namespace luxpose {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Calls visit(row, prediction) for every row a config fitted on all rows predicts.
template <typename Visit>
void ForEachInSample(const RangeConfig& c, Target t, size_t min_samples, Visit visit) {
  auto fits = FitsOf(c, t, -1, min_samples);
  const auto& samples = c.set->samples();
  for (size_t i = 0; i < samples.size(); ++i) {
    const auto& fit = fits[c.SegmentOf(samples[i].measured.lux)];
    if (fit) visit(i, fit->Apply(samples[i].measured));
  }
}

// Fits the segments of a config, with `all` the moments of every bin under the same
// rows left out: plain least squares, shrunk toward the fit of `all` (c.shrink), or,
// where a segment cannot be fitted and c.fallback, the fit of `all` itself.
class SegmentFitter {
 public:
  SegmentFitter(const RangeConfig& c, Target t, size_t min_samples, const Moments& all)
      : c_(c), t_(t), min_samples_(min_samples), all_(all) {}

  std::optional<Coefficients> Fit(const Moments& segment) {
    Coefficients coef;
    if (c_.shrink > 0) {
      if (Whole() && SolveShrunk(segment, all_, c_.set->origin(), min_samples_,
                                 c_.features, t_, *Whole(), c_.shrink, &coef))
        return coef;
    } else if (SolveMomentsFast(segment, c_.set->origin(), min_samples_, c_.features, t_,
                                &coef)) {
      return coef;
    }
    if (c_.fallback) return Whole();
    return std::nullopt;
  }

 private:
  const std::optional<Coefficients>& Whole() {
    if (!whole_) {
      Coefficients coef;
      whole_.emplace();
      if (SolveMomentsFast(all_, c_.set->origin(), min_samples_, c_.features, t_, &coef))
        *whole_ = coef;
    }
    return *whole_;
  }

  const RangeConfig& c_;
  const Target t_;
  const size_t min_samples_;
  const Moments& all_;
  std::optional<std::optional<Coefficients>> whole_;
};

// The moments of bins [a, b) of `set` without folds `skip` and `also` (-1: none).
Moments MomentsWithout(const BinnedSet& set, int a, int b, int skip, int also = -1) {
  Moments m = set.Sum(a, b);
  if (skip >= 0) m -= set.SumFold(a, b, skip);
  if (also >= 0) m -= set.SumFold(a, b, also);
  return m;
}

// Calls visit(row, prediction) for every row of every fold that each range's fit
// without that fold predicts: a table of fits, then one pass over the rows in order.
template <typename Visit>
void ForEachHeldOut(const RangeConfig& c, Target t, size_t min_samples,
                    const std::vector<int>& fold, Visit visit) {
  const BinnedSet& set = *c.set;
  const int folds = set.folds();
  std::vector<std::optional<Coefficients>> fits(static_cast<size_t>(c.segments()) *
                                                folds);
  const bool whole = c.fallback || c.shrink > 0;
  const Moments all = whole ? set.Sum(0, set.bins()) : Moments();
  for (int f = 0; f < folds; ++f) {
    Moments all_f = all;
    if (whole) all_f -= set.SumFold(0, set.bins(), f);
    SegmentFitter fitter(c, t, min_samples, all_f);
    for (int k = 0; k < c.segments(); ++k) {
      if (set.Count(c.starts[k], c.end(k), f) == 0) continue;
      fits[static_cast<size_t>(k) * folds + f] =
          fitter.Fit(MomentsWithout(set, c.starts[k], c.end(k), f));
    }
  }
  const auto& samples = set.samples();
  for (size_t i = 0; i < samples.size(); ++i) {
    const auto& fit =
        fits[static_cast<size_t>(c.SegmentOf(samples[i].measured.lux)) * folds + fold[i]];
    if (fit) visit(i, fit->Apply(samples[i].measured));
  }
}

// The figures of the predictions `for_each` visits: ForEachInSample or ForEachHeldOut
// with its arguments bound.
template <typename ForEach>
Figures FiguresOfEach(const RangeConfig& c, Target t, ForEach for_each) {
  const auto& samples = c.set->samples();
  FigureSums sums;
  for_each([&](size_t i, double p) {
    sums.Add(p, TruthOf(samples[i], t), RawOf(samples[i], t));
  });
  return sums.Get();
}

}  // namespace

RangeConfig EveryBin(const BinnedSet& set, FeatureSet features, bool fallback) {
  RangeConfig c{&set, {}, features, fallback};
  for (int b = 0; b < set.bins(); ++b) c.starts.push_back(b);
  return c;
}

double TruthOf(const Sample& s, Target t) {
  return t == Target::kX ? s.true_x_mm : t == Target::kY ? s.true_y_mm : s.true_z_mm;
}

double RawOf(const Sample& s, Target t) {
  return t == Target::kX   ? s.measured.x_mm
         : t == Target::kY ? s.measured.y_mm
                           : s.measured.z_mm;
}

SegmentHeldOut HeldOutOf(const RangeConfig& c, Target t, int skip, size_t min_samples,
                         bool search_only, std::vector<double>* pred) {
  SegmentHeldOut sum;
  for (int k = 0; k < c.segments(); ++k) {
    SegmentHeldOut h = HeldOutOfSegment(*c.set, c.starts[k], c.end(k), c.features, t,
                                        skip, min_samples, search_only, pred);
    sum.abs_sum += h.abs_sum;
    sum.rows += h.rows;
    sum.complete = sum.complete && h.complete;
  }
  return sum;
}

double MaeOf(const SegmentHeldOut& h) {
  return h.rows > 0 ? h.abs_sum / static_cast<double>(h.rows)
                    : std::numeric_limits<double>::infinity();
}

std::vector<std::optional<Coefficients>> FitsOf(const RangeConfig& c, Target t, int skip,
                                                size_t min_samples) {
  std::vector<std::optional<Coefficients>> fits(c.segments());
  const Moments all = MomentsWithout(*c.set, 0, c.set->bins(), skip);
  SegmentFitter fitter(c, t, min_samples, all);
  for (int k = 0; k < c.segments(); ++k)
    fits[k] = fitter.Fit(MomentsWithout(*c.set, c.starts[k], c.end(k), skip));
  return fits;
}

Figures FiguresOf(const std::vector<Sample>& samples, const std::vector<double>& pred,
                  Target t) {
  FigureSums sums;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (!std::isnan(pred[i]))
      sums.Add(pred[i], TruthOf(samples[i], t), RawOf(samples[i], t));
  }
  return sums.Get();
}

std::vector<double> InSample(const RangeConfig& c, Target t, size_t min_samples) {
  std::vector<double> pred(c.set->samples().size(), kNaN);
  ForEachInSample(c, t, min_samples, [&](size_t i, double p) { pred[i] = p; });
  return pred;
}

std::vector<double> HeldOutPredictions(const RangeConfig& c, Target t, size_t min_samples,
                                       const std::vector<int>& fold) {
  std::vector<double> pred(c.set->samples().size(), kNaN);
  ForEachHeldOut(c, t, min_samples, fold, [&](size_t i, double p) { pred[i] = p; });
  return pred;
}

Figures InSampleFigures(const RangeConfig& c, Target t, size_t min_samples) {
  return FiguresOfEach(c, t,
                       [&](auto visit) { ForEachInSample(c, t, min_samples, visit); });
}

Figures HeldOutFigures(const RangeConfig& c, Target t, size_t min_samples,
                       const std::vector<int>& fold) {
  return FiguresOfEach(
      c, t, [&](auto visit) { ForEachHeldOut(c, t, min_samples, fold, visit); });
}

PerStrength ShrunkHeldOutMaes(const RangeConfig& c,
                              const std::vector<std::vector<size_t>>& rows, int skip,
                              size_t min_samples, size_t stride) {
  const BinnedSet& set = *c.set;
  const auto& samples = set.samples();
  constexpr size_t kS = kShrinkStrengthCount;
  PerStrength sum{};
  std::array<size_t, kS> n{};
  std::vector<std::optional<Coefficients>> fits(c.segments() * kS);
  for (int f = 0; f < static_cast<int>(rows.size()); ++f) {
    if (f == skip || rows[f].empty()) continue;
    const Moments all = MomentsWithout(set, 0, set.bins(), skip, f);
    Coefficients whole;
    if (!SolveMomentsFast(all, set.origin(), min_samples, c.features, Target::kZ, &whole))
      continue;
    std::fill(fits.begin(), fits.end(), std::nullopt);
    for (int k = 0; k < c.segments(); ++k) {
      auto sys =
          ShrinkSystem::Make(MomentsWithout(set, c.starts[k], c.end(k), skip, f), all,
                             set.origin(), min_samples, c.features, Target::kZ, whole);
      for (size_t si = 0; si < kS; ++si) {
        Coefficients coef;
        if (sys && sys->Solve(kShrinkStrengths[si], &coef)) {
          fits[k * kS + si] = coef;
        } else if (c.fallback) {
          fits[k * kS + si] = whole;
        }
      }
    }
    for (size_t i = 0; i < rows[f].size(); i += stride) {
      const Sample& s = samples[rows[f][i]];
      const size_t k = static_cast<size_t>(c.SegmentOf(s.measured.lux));
      for (size_t si = 0; si < kS; ++si) {
        const auto& fit = fits[k * kS + si];
        if (!fit) continue;
        sum[si] += std::abs(fit->Apply(s.measured) - s.true_z_mm);
        ++n[si];
      }
    }
  }
  for (size_t si = 0; si < kS; ++si)
    sum[si] = n[si] > 0 ? sum[si] / static_cast<double>(n[si])
                        : std::numeric_limits<double>::infinity();
  return sum;
}

void PredictFold(const RangeConfig& c, const std::vector<size_t>& rows, int o,
                 size_t min_samples, std::vector<double>& pred) {
  auto fits = FitsOf(c, Target::kZ, o, min_samples);
  const auto& samples = c.set->samples();
  for (size_t row : rows) {
    const auto& fit = fits[c.SegmentOf(samples[row].measured.lux)];
    if (fit) pred[row] = fit->Apply(samples[row].measured);
  }
}

}  // namespace luxpose
