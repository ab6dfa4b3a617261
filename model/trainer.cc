#include "model/trainer.h"

#include <algorithm>
#include <limits>
#include <optional>
#include <unordered_map>
#include <utility>

namespace luxpose {
namespace {

// The fold of every row: rows that share a rail stop share a fold. Stops are taken in
// ascending order, then stop-less rows (each a stop of its own) in row order; with up
// to max_leave_one_out_stops stops every stop is a fold of its own, otherwise stop g
// goes to fold g % k_folds.
std::vector<int> FoldOfRows(const std::vector<Sample>& samples,
                            const TrainOptions& options, Holdout& h) {
  std::vector<int32_t> stops;
  size_t stopless = 0;
  for (const Sample& s : samples) {
    if (s.stop) {
      stops.push_back(*s.stop);
    } else {
      ++stopless;
    }
  }
  std::sort(stops.begin(), stops.end());
  stops.erase(std::unique(stops.begin(), stops.end()), stops.end());
  const size_t groups = stops.size() + stopless;
  const bool one_out = groups <= options.max_leave_one_out_stops;
  h.folds = one_out ? static_cast<int>(groups) : options.k_folds;
  h.scheme = one_out ? "leave-one-stop-out" : "k-fold by stop";

  std::unordered_map<int32_t, size_t> group_of_stop;
  group_of_stop.reserve(stops.size());
  for (size_t g = 0; g < stops.size(); ++g) group_of_stop[stops[g]] = g;
  std::vector<int> fold(samples.size());
  size_t next_stopless = stops.size();
  for (size_t i = 0; i < samples.size(); ++i) {
    size_t g = samples[i].stop ? group_of_stop[*samples[i].stop] : next_stopless++;
    fold[i] = one_out ? static_cast<int>(g) : static_cast<int>(g % h.folds);
  }
  return fold;
}

// Moments of the simple model and of each range, per fold, and their totals.
struct FoldMoments {
  std::vector<Moments> simple;               // [fold]
  std::vector<std::vector<Moments>> ranged;  // [fold][range]
  Moments simple_total;
  std::vector<Moments> ranged_total;  // [range]
};

FoldMoments Accumulate(const std::vector<Sample>& samples, const std::vector<int>& fold,
                       const std::vector<int>& range, int folds, size_t ranges,
                       const Sample& origin) {
  FoldMoments fm;
  fm.simple.resize(folds);
  fm.ranged.assign(folds, std::vector<Moments>(ranges));
  fm.ranged_total.resize(ranges);
  for (size_t i = 0; i < samples.size(); ++i) {
    fm.simple[fold[i]].Add(samples[i], origin);
    fm.ranged[fold[i]][range[i]].Add(samples[i], origin);
  }
  for (int f = 0; f < folds; ++f) {
    fm.simple_total += fm.simple[f];
    for (size_t k = 0; k < ranges; ++k) fm.ranged_total[k] += fm.ranged[f][k];
  }
  return fm;
}

// Each fold's rows predicted by fits on all the other folds: the total moments minus
// the fold's.
void CrossValidate(const std::vector<Sample>& samples, const std::vector<int>& fold,
                   const std::vector<int>& range, const FoldMoments& fm,
                   const Sample& origin, size_t min_samples, Holdout& h) {
  const size_t ranges = fm.ranged_total.size();
  std::vector<std::optional<Coefficients>> simple(h.folds);
  std::vector<std::vector<std::optional<Coefficients>>> ranged(
      h.folds, std::vector<std::optional<Coefficients>>(ranges));
  for (int f = 0; f < h.folds; ++f) {
    if (fm.simple[f].count() == 0) continue;
    Moments train = fm.simple_total;
    train -= fm.simple[f];
    if (auto fit = SolveMoments(train, origin, min_samples); fit.ok())
      simple[f] = fit->coef;
    for (size_t k = 0; k < ranges; ++k) {
      if (fm.ranged[f][k].count() == 0) continue;
      Moments range_train = fm.ranged_total[k];
      range_train -= fm.ranged[f][k];
      if (auto fit = SolveMoments(range_train, origin, min_samples); fit.ok())
        ranged[f][k] = fit->coef;
    }
  }
  FigureSums simple_sums, ranged_sums;
  for (size_t i = 0; i < samples.size(); ++i) {
    const Measurement& m = samples[i].measured;
    if (const auto& c = simple[fold[i]]) simple_sums.Add(samples[i], c->Apply(m));
    if (const auto& c = ranged[fold[i]][range[i]])
      ranged_sums.Add(samples[i], c->Apply(m));
  }
  h.simple = simple_sums.Get();
  h.ranged = ranged_sums.Get();
}

}  // namespace

Result<ModelVersion> TrainModel(const std::vector<Sample>& samples,
                                const TrainOptions& options) {
  if (options.min_samples_per_range < kMinSamplesFloor) {
    return InvalidArgument("minimum samples per range " +
                           std::to_string(options.min_samples_per_range) +
                           " is below the floor of " + std::to_string(kMinSamplesFloor) +
                           " (coefficients + 1)");
  }
  for (size_t i = 0; i < samples.size(); ++i) {
    if (auto e = CheckSample(samples[i])) {
      return InvalidArgument("sample " + std::to_string(i + 1) + " " + e->field + ": " +
                             e->reason);
    }
  }

  ModelVersion model;
  model.light_ranges = options.light_ranges;
  model.sample_count = samples.size();
  if (samples.empty()) return FailedPrecondition("cannot train on no samples");

  const LightRanges& lr = options.light_ranges;
  std::vector<int> range(samples.size());
  for (size_t i = 0; i < samples.size(); ++i)
    range[i] = lr.RangeOf(samples[i].measured.lux);
  std::vector<int> fold = FoldOfRows(samples, options, model.holdout);
  const Sample& origin = samples.front();
  FoldMoments fm =
      Accumulate(samples, fold, range, model.holdout.folds, lr.count(), origin);

  auto simple = SolveMoments(fm.simple_total, origin, options.min_samples_per_range);
  if (!simple.ok()) {
    return FailedPrecondition("cannot fit the simple model on " +
                              std::to_string(samples.size()) +
                              " samples: " + simple.status().message());
  }
  model.simple.coef = simple->coef;
  model.simple.dropped_features = std::move(simple->dropped_features);

  std::string reasons;
  bool any_range = false;
  for (size_t k = 0; k < lr.count(); ++k) {
    RangeModel rm;
    rm.index = static_cast<int>(k);
    rm.lux_lo = lr.lo(rm.index);
    rm.lux_hi = lr.hi(rm.index);
    rm.samples = fm.ranged_total[k].count();
    auto fit = SolveMoments(fm.ranged_total[k], origin, options.min_samples_per_range);
    if (fit.ok()) {
      LinearFit lf;
      lf.coef = fit->coef;
      lf.dropped_features = std::move(fit->dropped_features);
      rm.fit = std::move(lf);
      any_range = true;
    } else {
      rm.skipped_reason = fit.status().message();
      reasons += "; range " + lr.Describe(rm.index) + ": " + rm.skipped_reason;
    }
    model.ranges.push_back(std::move(rm));
  }
  if (!any_range) return FailedPrecondition("no light range could be fitted" + reasons);

  // One pass for the spans and the in-sample figures of every fit.
  const double inf = std::numeric_limits<double>::infinity();
  const Span empty{inf, -inf, inf, -inf};
  Span simple_span = empty;
  std::vector<Span> spans(lr.count(), empty);
  std::vector<FigureSums> range_sums(lr.count());
  FigureSums raw_sums, simple_sums, ranged_sums;
  auto widen = [](Span& sp, const Measurement& m) {
    sp.lux_min = std::min(sp.lux_min, m.lux);
    sp.lux_max = std::max(sp.lux_max, m.lux);
    sp.z_min_mm = std::min(sp.z_min_mm, m.z_mm);
    sp.z_max_mm = std::max(sp.z_max_mm, m.z_mm);
  };
  for (size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    widen(simple_span, s.measured);
    raw_sums.Add(s, s.measured.z_mm);
    simple_sums.Add(s, model.simple.coef.Apply(s.measured));
    const auto& fit = model.ranges[range[i]].fit;
    if (!fit) continue;
    widen(spans[range[i]], s.measured);
    double z = fit->coef.Apply(s.measured);
    range_sums[range[i]].Add(s, z);
    ranged_sums.Add(s, z);
  }
  model.simple.span = simple_span;
  model.simple.figures = simple_sums.Get();
  for (size_t k = 0; k < lr.count(); ++k) {
    if (!model.ranges[k].fit) continue;
    model.ranges[k].fit->span = spans[k];
    model.ranges[k].fit->figures = range_sums[k].Get();
  }
  model.raw = raw_sums.Get();
  model.ranged = ranged_sums.Get();

  CrossValidate(samples, fold, range, fm, origin, options.min_samples_per_range,
                model.holdout);
  model.holdout.raw =
      model.raw;  // the raw tracker fits nothing: held out, it is the same
  return model;
}

}  // namespace luxpose
