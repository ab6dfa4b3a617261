#include "model/candidates.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

// The (segment, fold) fits of `fits` that are missing, from the fit over all bins
// without that fold.
void FillFromWhole(const RangeConfig& c, Target t, size_t min_samples,
                   std::vector<std::optional<Coefficients>>& fits) {
  const BinnedSet& set = *c.set;
  const int folds = set.folds();
  Moments total = set.Sum(0, set.bins());
  std::vector<std::optional<std::optional<Coefficients>>> whole(folds);
  for (int k = 0; k < c.segments(); ++k) {
    for (int f = 0; f < folds; ++f) {
      auto& fit = fits[static_cast<size_t>(k) * folds + f];
      if (fit || set.Count(c.starts[k], c.end(k), f) == 0) continue;
      if (!whole[f]) {
        Moments train = total;
        train -= set.SumFold(0, set.bins(), f);
        Coefficients coef;
        whole[f] = SolveMomentsFast(train, set.origin(), min_samples, c.features, t, &coef)
                       ? std::optional<Coefficients>(coef)
                       : std::nullopt;
      }
      fit = *whole[f];
    }
  }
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
  for (int k = 0; k < c.segments(); ++k) {
    Moments total = set.Sum(c.starts[k], c.end(k));
    for (int f = 0; f < folds; ++f) {
      if (set.Count(c.starts[k], c.end(k), f) == 0) continue;
      Moments train = total;
      train -= set.SumFold(c.starts[k], c.end(k), f);
      Coefficients coef;
      if (SolveMomentsFast(train, set.origin(), min_samples, c.features, t, &coef))
        fits[static_cast<size_t>(k) * folds + f] = coef;
    }
  }
  if (c.fallback) FillFromWhole(c, t, min_samples, fits);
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
  std::optional<Coefficients> whole;
  for (int k = 0; k < c.segments(); ++k) {
    Coefficients coef;
    if (FitSegment(*c.set, c.starts[k], c.end(k), c.features, t, skip, min_samples,
                   &coef)) {
      fits[k] = coef;
    } else if (c.fallback) {
      if (!whole && FitSegment(*c.set, 0, c.set->bins(), c.features, t, skip,
                               min_samples, &coef))
        whole = coef;
      fits[k] = whole;
    }
  }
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
