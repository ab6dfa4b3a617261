#include "model/trainer.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <sstream>
#include <unordered_map>
#include <utility>

#include "model/range_search.h"

namespace luxpose {
namespace {

// The fold of every row: rows that share a rail stop share a fold. Stops are taken in
// ascending order, then stop-less rows (each a stop of its own) in row order; with up
// to max_leave_one_out_stops stops (and max_leave_one_out_samples samples) every stop
// is a fold of its own, otherwise stop g
// goes to fold g % k_folds.
std::vector<int> FoldOfRows(const std::vector<Sample>& samples,
                            const TrainOptions& options, Holdout& h) {
  std::vector<int32_t> stops;
  size_t stopless = 0;
  for (const Sample& s : samples) {
    if (s.stop) {
      // A run's frames of one stop come together: the repeats need no sorting.
      if (stops.empty() || stops.back() != *s.stop) stops.push_back(*s.stop);
    } else {
      ++stopless;
    }
  }
  std::sort(stops.begin(), stops.end());
  stops.erase(std::unique(stops.begin(), stops.end()), stops.end());
  const size_t groups = stops.size() + stopless;
  const bool one_out = groups <= options.max_leave_one_out_stops &&
                       samples.size() <= options.max_leave_one_out_samples;
  h.folds = one_out ? static_cast<int>(groups) : options.k_folds;
  h.scheme = one_out ? "leave-one-stop-out" : "k-fold by stop";

  std::unordered_map<int32_t, size_t> group_of_stop;
  group_of_stop.reserve(stops.size());
  for (size_t g = 0; g < stops.size(); ++g) group_of_stop[stops[g]] = g;
  std::vector<int> fold(samples.size());
  size_t next_stopless = stops.size();
  std::optional<int32_t> last_stop;
  size_t last_group = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const auto& stop = samples[i].stop;
    if (stop && stop != last_stop) {
      last_stop = stop;
      last_group = group_of_stop[*stop];
    }
    size_t g = stop ? last_group : next_stopless++;
    fold[i] = one_out ? static_cast<int>(g) : static_cast<int>(g % h.folds);
  }
  return fold;
}

// Midpoints between consecutive distinct lux values, thinned to at most `max_cuts` by
// sample quantile.
std::vector<double> CandidateCuts(const std::vector<Sample>& samples, size_t max_cuts) {
  std::vector<double> lux;
  lux.reserve(samples.size());
  for (const Sample& s : samples) lux.push_back(s.measured.lux);
  std::sort(lux.begin(), lux.end());
  std::vector<double> distinct = lux;
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  std::vector<double> mids;
  for (size_t i = 1; i < distinct.size(); ++i)
    mids.push_back(0.5 * (distinct[i - 1] + distinct[i]));
  if (mids.size() <= max_cuts) return mids;
  std::vector<double> cuts;
  for (size_t q = 1; q <= max_cuts; ++q) {
    double v = lux[q * lux.size() / (max_cuts + 1)];
    auto it = std::lower_bound(mids.begin(), mids.end(), v);
    if (it == mids.end()) --it;
    if (cuts.empty() || *it > cuts.back()) cuts.push_back(*it);
  }
  return cuts;
}

// One way to correct: which bins of `set` form each light range, and the features.
struct Config {
  const BinnedSet* set = nullptr;
  std::vector<int> starts;  // segment k is bins [starts[k], starts[k + 1] or bins())
  FeatureSet features;

  int segments() const { return static_cast<int>(starts.size()); }
  int end(int k) const { return k + 1 < segments() ? starts[k + 1] : set->bins(); }
  std::vector<double> Boundaries() const {
    std::vector<double> b;
    for (int k = 1; k < segments(); ++k) b.push_back(set->cuts()[starts[k] - 1]);
    return b;
  }
  int SegmentOf(double lux) const {
    const auto& cuts = set->cuts();
    int bin =
        static_cast<int>(std::upper_bound(cuts.begin(), cuts.end(), lux) - cuts.begin());
    return static_cast<int>(std::upper_bound(starts.begin(), starts.end(), bin) -
                            starts.begin()) -
           1;
  }
};

Config EveryBin(const BinnedSet& set, FeatureSet features) {
  Config c{&set, {}, features};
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

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Every fold predicted by each range's fit without it, fold `skip` left out; the
// predictions (NaN where none) go to `pred` when it is not null.
SegmentHeldOut HeldOutOf(const Config& c, Target t, int skip, size_t min_samples,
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

std::vector<std::optional<Coefficients>> FitsOf(const Config& c, Target t, int skip,
                                                size_t min_samples) {
  std::vector<std::optional<Coefficients>> fits(c.segments());
  for (int k = 0; k < c.segments(); ++k) {
    Coefficients coef;
    if (FitSegment(*c.set, c.starts[k], c.end(k), c.features, t, skip, min_samples,
                   &coef))
      fits[k] = coef;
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

// Calls visit(row, prediction) for every row a config fitted on all rows predicts.
template <typename Visit>
void ForEachInSample(const Config& c, Target t, size_t min_samples, Visit visit) {
  auto fits = FitsOf(c, t, -1, min_samples);
  const auto& samples = c.set->samples();
  for (size_t i = 0; i < samples.size(); ++i) {
    const auto& fit = fits[c.SegmentOf(samples[i].measured.lux)];
    if (fit) visit(i, fit->Apply(samples[i].measured));
  }
}

// Calls visit(row, prediction) for every row of every fold that each range's fit
// without that fold predicts: a table of fits, then one pass over the rows in order.
template <typename Visit>
void ForEachHeldOut(const Config& c, Target t, size_t min_samples,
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
  const auto& samples = set.samples();
  for (size_t i = 0; i < samples.size(); ++i) {
    const auto& fit =
        fits[static_cast<size_t>(c.SegmentOf(samples[i].measured.lux)) * folds + fold[i]];
    if (fit) visit(i, fit->Apply(samples[i].measured));
  }
}

// The predictions of a config fitted on all rows (NaN where none).
std::vector<double> InSample(const Config& c, Target t, size_t min_samples) {
  std::vector<double> pred(c.set->samples().size(), kNaN);
  ForEachInSample(c, t, min_samples, [&](size_t i, double p) { pred[i] = p; });
  return pred;
}

// Each fold's rows predicted without that fold (NaN where none).
std::vector<double> HeldOutPredictions(const Config& c, Target t, size_t min_samples,
                                       const std::vector<int>& fold) {
  std::vector<double> pred(c.set->samples().size(), kNaN);
  ForEachHeldOut(c, t, min_samples, fold, [&](size_t i, double p) { pred[i] = p; });
  return pred;
}

// The figures of InSample and HeldOutPredictions, without keeping the predictions:
// `for_each` is ForEachInSample or ForEachHeldOut with its arguments bound.
template <typename ForEach>
Figures FiguresOfEach(const Config& c, Target t, ForEach for_each) {
  const auto& samples = c.set->samples();
  FigureSums sums;
  for_each([&](size_t i, double p) {
    sums.Add(p, TruthOf(samples[i], t), RawOf(samples[i], t));
  });
  return sums.Get();
}
Figures InSampleFigures(const Config& c, Target t, size_t min_samples) {
  return FiguresOfEach(c, t,
                       [&](auto visit) { ForEachInSample(c, t, min_samples, visit); });
}
Figures HeldOutFigures(const Config& c, Target t, size_t min_samples,
                       const std::vector<int>& fold) {
  return FiguresOfEach(
      c, t, [&](auto visit) { ForEachHeldOut(c, t, min_samples, fold, visit); });
}

// The rows of fold o predicted by `c` fitted without fold o.
void PredictFold(const Config& c, const std::vector<size_t>& rows, int o,
                 size_t min_samples, std::vector<double>& pred) {
  auto fits = FitsOf(c, Target::kZ, o, min_samples);
  const auto& samples = c.set->samples();
  for (size_t row : rows) {
    const auto& fit = fits[c.SegmentOf(samples[row].measured.lux)];
    if (fit) pred[row] = fit->Apply(samples[row].measured);
  }
}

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

IntervalCalibration Calibrate(const std::vector<Sample>& samples,
                              const std::vector<double>& pred,
                              const std::vector<int>& fold, int folds,
                              double confidence) {
  IntervalCalibration cal;
  cal.confidence = confidence;
  // Beyond kMaxResiduals, every k-th residual in row order: the quantiles
  // and the coverage are then within a fraction of a percent, at a fraction of the cost.
  const size_t residuals = static_cast<size_t>(
      std::count_if(pred.begin(), pred.end(), [](double p) { return !std::isnan(p); }));
  const size_t every =
      std::max<size_t>(1, (residuals + IntervalCalibration::kMaxResiduals - 1) /
                              IntervalCalibration::kMaxResiduals);
  std::vector<std::pair<double, int>> all;  // |residual|, fold
  all.reserve(residuals / every + 1);
  size_t seen = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (std::isnan(pred[i])) continue;
    if (seen++ % every == 0)
      all.push_back({std::abs(pred[i] - samples[i].true_z_mm), fold[i]});
  }
  SortByResidual(all);
  cal.count = all.size();
  if (all.empty()) return cal;
  // Coverage: each fold judged by the interval calibrated on the other folds. With
  // at[f] the positions of fold f's residuals in the sorted list, the k-th smallest of
  // the others is at the first position i with (i + 1) - |at[f] <= i| >= k.
  const size_t n = all.size();
  std::vector<std::vector<size_t>> at(folds);
  for (size_t i = 0; i < n; ++i) at[all[i].second].push_back(i);
  size_t covered = 0;
  for (int f = 0; f < folds; ++f) {
    const std::vector<size_t>& mine = at[f];
    if (mine.empty()) continue;
    const size_t others = n - mine.size();
    const double rank = std::ceil((static_cast<double>(others) + 1) * confidence - 1e-9);
    if (others == 0 || rank > static_cast<double>(others)) {
      covered += mine.size();  // no interval without this fold: infinite, it covers
      continue;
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
    for (size_t i : mine) covered += all[i].first <= q;
  }
  cal.coverage = static_cast<double>(covered) / static_cast<double>(n);
  size_t stored = std::min(n, IntervalCalibration::kMaxStored);
  for (size_t k = 0; k < stored; ++k) {
    size_t rank = stored == 1 ? 0 : k * (n - 1) / (stored - 1);
    cal.abs_residuals.push_back(all[rank].first);
  }
  return cal;
}

std::string Mm(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v << " mm";
  return s.str();
}

}  // namespace

Result<ModelVersion> TrainModel(const std::vector<Sample>& samples,
                                const TrainOptions& options, TrainingTrace* trace) {
  if (options.min_samples_per_range < kMinSamplesFloor) {
    return InvalidArgument("minimum samples per range " +
                           std::to_string(options.min_samples_per_range) +
                           " is below the floor of " + std::to_string(kMinSamplesFloor) +
                           " (coefficients + 1)");
  }
  if (options.max_ranges < 1 || options.max_ranges > 8) {
    return InvalidArgument("max_ranges " + std::to_string(options.max_ranges) +
                           " is outside 1..8");
  }
  if (!(options.confidence > 0 && options.confidence < 1)) {
    return InvalidArgument("confidence " + std::to_string(options.confidence) +
                           " is outside (0, 1)");
  }
  for (size_t i = 0; i < samples.size(); ++i) {
    if (auto e = CheckSample(samples[i])) {
      return InvalidArgument("sample " + std::to_string(i + 1) + " " + e->field + ": " +
                             e->reason);
    }
  }
  if (samples.empty()) return FailedPrecondition("cannot train on no samples");

  ModelVersion model;
  model.sample_count = samples.size();
  const size_t min_samples = options.min_samples_per_range;
  std::vector<int> fold = FoldOfRows(samples, options, model.holdout);
  const int folds = model.holdout.folds;
  std::vector<Method> methods = {Method::kSimple, Method::kAuto};
  if (!options.light_ranges.boundaries().empty() || options.method == Method::kFixed)
    methods.insert(methods.begin() + 1, Method::kFixed);
  if (options.method) methods = {*options.method};
  const std::vector<FeatureSet> feature_sets =
      options.features ? std::vector<FeatureSet>{*options.features} : FeatureSet::All();
  const size_t nf = feature_sets.size();
  const bool searching =
      std::find(methods.begin(), methods.end(), Method::kAuto) != methods.end();
  // With one feature set and no search there is nothing to choose inside a fold.
  const bool choosing = searching || nf > 1;
  std::vector<std::vector<size_t>> rows_of_fold(choosing ? folds : 0);
  if (choosing) {
    for (size_t i = 0; i < samples.size(); ++i) rows_of_fold[fold[i]].push_back(i);
  }

  const size_t stride = std::max<size_t>(1, samples.size() / options.max_search_rows);
  BinnedSet fixed_set(samples, fold, folds, options.light_ranges.boundaries(), stride);
  // The search's bins; without a search, one range over the fixed bins is all a fit
  // needs.
  std::optional<BinnedSet> search_set;
  if (searching)
    search_set.emplace(samples, fold, folds, CandidateCuts(samples, options.max_cuts),
                       stride);
  const BinnedSet& searched = searching ? *search_set : fixed_set;

  // The baseline: the published simple regression.
  Config baseline{&searched, {0}, FeatureSet()};
  {
    Moments all = searched.Sum(0, searched.bins());
    auto simple = SolveMoments(all, samples.front(), min_samples);
    if (!simple.ok()) {
      return FailedPrecondition("cannot fit the simple model on " +
                                std::to_string(samples.size()) +
                                " samples: " + simple.status().message());
    }
    model.simple.coef = simple->coef;
    model.simple.dropped_features = std::move(simple->dropped_features);
    model.simple.span = SpanOf(samples);
    model.simple.figures = InSampleFigures(baseline, Target::kZ, min_samples);
    model.holdout.simple = HeldOutFigures(baseline, Target::kZ, min_samples, fold);
  }

  // The segment errors of the search on all the data, per feature set: a fold's search
  // refits only the segments the fold has rows in.
  std::vector<std::vector<double>> base_errors(nf);
  if (searching) {
    for (size_t fs = 0; fs < nf; ++fs)
      base_errors[fs] =
          SegmentErrors(searched, feature_sets[fs], -1, min_samples, nullptr);
  }

  // The config of a method and feature set with fold `skip` left out of the search.
  auto config_of = [&](Method m, size_t fs, int skip, Partition* found) -> Config {
    FeatureSet f = feature_sets[fs];
    if (m == Method::kSimple) return Config{&searched, {0}, f};
    if (m == Method::kFixed) return EveryBin(fixed_set, f);
    Partition p = BestPartition(
        searched,
        skip < 0 ? base_errors[fs]
                 : SegmentErrors(searched, f, skip, min_samples, &base_errors[fs]),
        skip, options.max_ranges, options.parsimony_margin);
    if (found) *found = p;
    if (!p.found) return Config{&searched, {}, f};
    return Config{&searched, p.starts, f};
  };
  auto inner_mae = [&](Method m, const Config& c, const Partition& p, int skip) {
    if (m == Method::kAuto) {
      return p.found ? p.holdout_mae : std::numeric_limits<double>::infinity();
    }
    return MaeOf(HeldOutOf(c, Target::kZ, skip, min_samples, true, nullptr));
  };

  // Nested cross-validation: in every outer fold the search and the feature choice are
  // redone without it, then the fold is predicted.
  const size_t nm = methods.size();
  // Without a choice the held-out predictions fill it in below.
  std::vector<std::vector<double>> nested_pred(
      nm, std::vector<double>(choosing ? samples.size() : 0, kNaN));
  std::vector<std::vector<double>> auto_nested(searching ? nf : 0,
                                               std::vector<double>(samples.size(), kNaN));
  for (int o = 0; o < folds && choosing; ++o) {
    if (rows_of_fold[o].empty()) continue;
    for (size_t mi = 0; mi < nm; ++mi) {
      // Nothing to choose: nested is held-out (filled in below).
      if (nf == 1 && methods[mi] != Method::kAuto) continue;
      std::vector<Config> configs;
      std::vector<double> mae;
      for (size_t fs = 0; fs < nf; ++fs) {
        Partition p;
        configs.push_back(config_of(methods[mi], fs, o, &p));
        mae.push_back(configs.back().starts.empty()
                          ? std::numeric_limits<double>::infinity()
                          : inner_mae(methods[mi], configs.back(), p, o));
        if (methods[mi] == Method::kAuto && p.found)
          PredictFold(configs.back(), rows_of_fold[o], o, min_samples, auto_nested[fs]);
      }
      // Nothing could be judged without this fold: the fewest features.
      int pick = std::max(0, ChooseParsimonious(mae, options.parsimony_margin));
      if (!configs[pick].starts.empty())
        PredictFold(configs[pick], rows_of_fold[o], o, min_samples, nested_pred[mi]);
    }
  }

  // Every candidate on all the data.
  std::vector<Config> chosen_config(nm);
  std::vector<size_t> chosen_candidate(nm);
  for (size_t mi = 0; mi < nm; ++mi) {
    std::vector<double> holdout_mae;
    size_t first = model.candidates.size();
    std::vector<Config> configs;
    for (size_t fs = 0; fs < nf; ++fs) {
      Partition p;
      Config c = config_of(methods[mi], fs, -1, &p);
      Candidate cand;
      cand.method = methods[mi];
      cand.features = feature_sets[fs];
      if (!c.starts.empty()) {
        cand.boundaries = c.Boundaries();
        cand.in_sample = InSampleFigures(c, Target::kZ, min_samples);
        if (nf == 1 && methods[mi] != Method::kAuto) {
          // Nothing chosen: the held-out predictions are the nested ones.
          nested_pred[mi] = HeldOutPredictions(c, Target::kZ, min_samples, fold);
          cand.holdout = FiguresOf(samples, nested_pred[mi], Target::kZ);
        } else {
          cand.holdout = HeldOutFigures(c, Target::kZ, min_samples, fold);
        }
        cand.nested = methods[mi] == Method::kAuto
                          ? FiguresOf(samples, auto_nested[fs], Target::kZ)
                          : cand.holdout;
      }
      holdout_mae.push_back(cand.holdout.samples > 0
                                ? cand.holdout.mae_mm
                                : std::numeric_limits<double>::infinity());
      model.candidates.push_back(std::move(cand));
      configs.push_back(std::move(c));
    }
    if (nested_pred[mi].empty()) nested_pred[mi].assign(samples.size(), kNaN);
    int pick = std::max(0, ChooseParsimonious(holdout_mae, options.parsimony_margin));
    MethodSummary summary;
    summary.method = methods[mi];
    summary.nested = FiguresOf(samples, nested_pred[mi], Target::kZ);
    if (!configs[pick].starts.empty()) {
      model.candidates[first + pick].chosen = true;
      chosen_candidate[mi] = first + pick;
      summary.features = feature_sets[pick];
      summary.boundaries = configs[pick].Boundaries();
      chosen_config[mi] = configs[pick];
    }
    model.methods.push_back(std::move(summary));
  }

  // The served method: the lowest nested MAE, a tie to the simpler, among the methods
  // judged on every stop any method was judged on (a method whose ranges cannot be
  // refitted without some stops is not compared on the easier rest); when none could be
  // judged (too few stops), the simplest that can be fitted.
  size_t judged = 0;
  for (const MethodSummary& m : model.methods)
    judged = std::max(judged, m.nested.samples);
  int served = -1;
  for (size_t mi = 0; mi < nm; ++mi) {
    if (chosen_config[mi].starts.empty() || model.methods[mi].nested.samples == 0 ||
        model.methods[mi].nested.samples < judged)
      continue;
    if (served < 0 ||
        model.methods[mi].nested.mae_mm < model.methods[served].nested.mae_mm)
      served = static_cast<int>(mi);
  }
  for (size_t mi = 0; mi < nm && served < 0; ++mi) {
    if (!chosen_config[mi].starts.empty()) served = static_cast<int>(mi);
  }
  if (served < 0) {
    return FailedPrecondition(
        std::string("no candidate could be fitted and judged") +
        (options.method ? std::string(" for method ") + MethodName(*options.method)
                        : std::string()) +
        " on " + std::to_string(samples.size()) + " samples");
  }
  const Config& cfg = chosen_config[served];
  model.method = methods[served];
  model.features = cfg.features;
  auto ranges = LightRanges::Make(cfg.Boundaries());
  if (!ranges.ok()) return Internal("served boundaries: " + ranges.status().message());
  model.light_ranges = *ranges;
  for (Candidate& c : model.candidates) c.served = c.chosen && c.method == model.method;

  // The served fits, with the reason of every range that could not be fitted.
  std::string reasons;
  bool any_range = false;
  for (int k = 0; k < cfg.segments(); ++k) {
    RangeModel rm;
    rm.index = k;
    rm.lux_lo = model.light_ranges.lo(k);
    rm.lux_hi = model.light_ranges.hi(k);
    Moments m = cfg.set->Sum(cfg.starts[k], cfg.end(k));
    rm.samples = m.count();
    auto fit = SolveMoments(m, samples.front(), min_samples, cfg.features);
    if (fit.ok()) {
      LinearFit lf;
      lf.coef = fit->coef;
      lf.dropped_features = std::move(fit->dropped_features);
      rm.fit = std::move(lf);
      any_range = true;
    } else {
      rm.skipped_reason = fit.status().message();
      reasons += "; range " + model.light_ranges.Describe(k) + ": " + rm.skipped_reason;
    }
    model.ranges.push_back(std::move(rm));
  }
  if (!any_range) return FailedPrecondition("no light range could be fitted" + reasons);

  // Spans and in-sample figures per range.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<Span> spans(model.ranges.size(), Span{inf, -inf, inf, -inf});
  std::vector<FigureSums> range_sums(model.ranges.size());
  FigureSums raw_sums, served_sums;
  for (const Sample& s : samples) {
    raw_sums.Add(s, s.measured.z_mm);
    int k = cfg.SegmentOf(s.measured.lux);
    const auto& fit = model.ranges[k].fit;
    if (!fit) continue;
    Span& sp = spans[k];
    sp.lux_min = std::min(sp.lux_min, s.measured.lux);
    sp.lux_max = std::max(sp.lux_max, s.measured.lux);
    sp.z_min_mm = std::min(sp.z_min_mm, s.measured.z_mm);
    sp.z_max_mm = std::max(sp.z_max_mm, s.measured.z_mm);
    double z = fit->coef.Apply(s.measured);
    range_sums[k].Add(s, z);
    served_sums.Add(s, z);
  }
  for (size_t k = 0; k < model.ranges.size(); ++k) {
    if (!model.ranges[k].fit) continue;
    model.ranges[k].fit->span = spans[k];
    model.ranges[k].fit->figures = range_sums[k].Get();
  }
  model.raw = raw_sums.Get();
  model.ranged = served_sums.Get();
  model.holdout.raw = model.raw;  // the raw tracker fits nothing: held out, the same
  model.holdout.ranged = model.candidates[chosen_candidate[served]].holdout;
  model.holdout.nested = model.methods[served].nested;
  model.interval =
      Calibrate(samples, nested_pred[served], fold, folds, options.confidence);
  if (trace) {
    Config ranged = EveryBin(fixed_set, FeatureSet());
    trace->simple_z = InSample(baseline, Target::kZ, min_samples);
    trace->simple_holdout_z = HeldOutPredictions(baseline, Target::kZ, min_samples, fold);
    trace->ranged_z = InSample(ranged, Target::kZ, min_samples);
    trace->ranged_holdout_z = HeldOutPredictions(ranged, Target::kZ, min_samples, fold);
    trace->served_holdout_z = nested_pred[served];
    trace->ranged_range.clear();
    trace->served_range.clear();
    for (const Sample& s : samples) {
      trace->ranged_range.push_back(ranged.SegmentOf(s.measured.lux));
      trace->served_range.push_back(cfg.SegmentOf(s.measured.lux));
    }
  }

  // x and y: corrected with the same ranges and features where the runs moved them.
  for (Target t : {Target::kX, Target::kY}) {
    Lateral& lat = t == Target::kX ? model.lateral_x : model.lateral_y;
    const char* axis = t == Target::kX ? "x" : "y";
    double lo = inf, hi = -inf;
    for (const Sample& s : samples) {
      lo = std::min(lo, TruthOf(s, t));
      hi = std::max(hi, TruthOf(s, t));
    }
    if (hi - lo <= options.lateral_min_span_mm) {
      lat.note = std::string("true ") + axis + " spans " + Mm(hi - lo) +
                 " in the runs (at most " + Mm(options.lateral_min_span_mm) +
                 "): " + axis + " passes through as measured";
      continue;
    }
    auto fits = FitsOf(cfg, t, -1, min_samples);
    int fitted = 0;
    for (size_t k = 0; k < fits.size(); ++k) {
      if (!fits[k] || !model.ranges[k].fit) continue;
      LinearFit lf;
      lf.coef = *fits[k];
      lf.span = model.ranges[k].fit->span;
      (t == Target::kX ? model.ranges[k].x_fit : model.ranges[k].y_fit) = lf;
      ++fitted;
    }
    lat.corrected = fitted > 0;
    lat.in_sample = InSampleFigures(cfg, t, min_samples);
    lat.holdout = HeldOutFigures(cfg, t, min_samples, fold);
    lat.note = std::string("true ") + axis + " spans " + Mm(hi - lo) + ": " + axis +
               " corrected in " + std::to_string(fitted) + " of " +
               std::to_string(fits.size()) + " light ranges";
  }
  return model;
}

}  // namespace luxpose
