#include "model/trainer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <utility>

#include "common/text.h"
#include "model/candidates.h"
#include "model/folds.h"
#include "model/identifiability.h"
#include "model/interval.h"
#include "model/range_search.h"
#include "model/shrinkage.h"
#include "model/version_checks.h"

namespace luxpose {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// INVALID_ARGUMENT for bad options or samples, FAILED_PRECONDITION for no samples.
Status CheckInputs(const std::vector<Sample>& samples, const TrainOptions& options) {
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
    return InvalidArgument("confidence " + ShowNumber(options.confidence, 6) +
                           " is outside (0, 1)");
  }
  for (size_t i = 0; i < samples.size(); ++i) {
    if (auto e = CheckSample(samples[i])) {
      return InvalidArgument("sample " + std::to_string(i + 1) + " " + e->field + ": " +
                             e->reason);
    }
  }
  if (samples.empty()) return FailedPrecondition("cannot train on no samples");
  // Held-out error holds out one true position at a time (model/folds.h).
  if (!HoldsSeveralPositions(samples)) {
    return FailedPrecondition(
        "the samples hold one true position; held-out error needs at least two: add "
        "stops at other positions");
  }
  return Status::Ok();
}

// Whether some fixed range has rows in a fold and too few samples without it (or in
// all), so that fixed cannot be judged on every stop.
bool FixedIsShort(const std::vector<Sample>& samples, const TrainOptions& options,
                  const FoldAssignment& split) {
  const LightRanges& ranges = options.light_ranges;
  std::vector<size_t> total(ranges.count());
  std::vector<std::vector<size_t>> in_fold(ranges.count(),
                                           std::vector<size_t>(split.folds));
  for (size_t i = 0; i < samples.size(); ++i) {
    const int r = ranges.RangeOf(samples[i].measured.lux);
    ++total[r];
    ++in_fold[r][split.fold[i]];
  }
  for (size_t r = 0; r < total.size(); ++r) {
    for (size_t n : in_fold[r]) {
      if (n > 0 && total[r] - n < options.min_samples_per_range) return true;
    }
  }
  return false;
}

// Shrinkage is tried when some fixed range has fewer than this many samples: beyond,
// a range's own fit is as good as shrunk and the search would only cost time.
constexpr size_t kShrinkBelowSamples = 1000;

// Whether some fixed range has fewer than kShrinkBelowSamples samples.
bool FixedIsSmall(const std::vector<Sample>& samples, const TrainOptions& options) {
  std::vector<size_t> total(options.light_ranges.count());
  for (const Sample& s : samples) ++total[options.light_ranges.RangeOf(s.measured.lux)];
  return std::any_of(total.begin(), total.end(),
                     [](size_t n) { return n < kShrinkBelowSamples; });
}

// The methods a training tries, simplest first; fixed with a fallback only where
// fixed alone would leave stops unjudged, fixed-shrunk only where a range is small.
std::vector<Method> MethodsOf(const std::vector<Sample>& samples,
                              const TrainOptions& options, const FoldAssignment& split) {
  if (options.method) return {*options.method};
  std::vector<Method> methods = {Method::kSimple};
  if (!options.light_ranges.boundaries().empty()) {
    methods.push_back(Method::kFixed);
    if (FixedIsShort(samples, options, split)) methods.push_back(Method::kFixedFallback);
    if (FixedIsSmall(samples, options)) methods.push_back(Method::kFixedShrunk);
  }
  methods.push_back(Method::kAuto);
  return methods;
}

// Whether a method chooses something inside every fold besides the features: auto its
// boundaries, fixed-shrunk its strength.
bool Chooses(Method m) { return m == Method::kAuto || m == Method::kFixedShrunk; }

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

// What the stages of one training share: the folds, the methods and feature sets to
// try, and the binned sets every fit sums over. Built once; the stages only read it,
// except SearchOnAllData, which fills in base_errors.
struct TrainingState {
  TrainingState(const std::vector<Sample>& samples, const TrainOptions& options)
      : samples(samples),
        options(options),
        min_samples(options.min_samples_per_range),
        split(AssignFolds(samples, options.max_leave_one_out_stops,
                          options.max_leave_one_out_samples, options.k_folds)),
        methods(MethodsOf(samples, options, split)),
        support(JudgeFeatures(samples)),
        feature_sets(options.features ? std::vector<FeatureSet>{*options.features}
                                      : IdentifiableSets(support)),
        searching(std::find(methods.begin(), methods.end(), Method::kAuto) !=
                  methods.end()),
        // With one feature set, no search and no strength there is nothing to choose
        // inside a fold.
        choosing(std::any_of(methods.begin(), methods.end(), Chooses) ||
                 feature_sets.size() > 1),
        stride(std::max<size_t>(1, samples.size() / options.max_search_rows)),
        fixed_set(samples, split.fold, split.folds, options.light_ranges.boundaries(),
                  stride),
        base_errors(feature_sets.size()) {
    if (choosing) {
      rows_of_fold.resize(split.folds);
      for (size_t i = 0; i < samples.size(); ++i)
        rows_of_fold[split.fold[i]].push_back(i);
    }
    // The search's bins; without a search, one range over the fixed bins is all a fit
    // needs.
    if (searching)
      search_set.emplace(samples, split.fold, split.folds,
                         CandidateCuts(samples, options.max_cuts), stride);
    searched = searching ? &*search_set : &fixed_set;
  }
  TrainingState(const TrainingState&) = delete;
  TrainingState& operator=(const TrainingState&) = delete;

  size_t feature_count() const { return feature_sets.size(); }

  const std::vector<Sample>& samples;
  const TrainOptions& options;
  const size_t min_samples;
  const FoldAssignment split;
  const std::vector<Method> methods;
  // What the runs moved beyond noise; unless forced, the feature sets leave out the rest.
  const std::vector<FeatureSupport> support;
  const std::vector<FeatureSet> feature_sets;
  const bool searching;
  const bool choosing;
  std::vector<std::vector<size_t>> rows_of_fold;  // when choosing
  const size_t stride;
  const BinnedSet fixed_set;
  std::optional<BinnedSet> search_set;
  const BinnedSet* searched = nullptr;  // search_set when searching, else fixed_set
  // The segment errors of the search on all the data, per feature set.
  std::vector<std::vector<double>> base_errors;
};

// The published simple regression, on the search's bins.
RangeConfig Baseline(const TrainingState& t) { return {t.searched, {0}, FeatureSet()}; }

// Stage: the baseline, the published simple regression, in-sample and held out.
Status FitBaseline(const TrainingState& t, ModelVersion& model) {
  Moments all = t.searched->Sum(0, t.searched->bins());
  auto simple = SolveMoments(all, t.samples.front(), t.min_samples);
  if (!simple.ok()) {
    return FailedPrecondition("cannot fit the simple model on " +
                              std::to_string(t.samples.size()) +
                              " samples: " + simple.status().message());
  }
  model.simple.coef = simple->coef;
  model.simple.dropped_features = std::move(simple->dropped_features);
  model.simple.span = SpanOf(t.samples);
  model.simple.figures = InSampleFigures(Baseline(t), Target::kZ, t.min_samples);
  model.holdout.simple =
      HeldOutFigures(Baseline(t), Target::kZ, t.min_samples, t.split.fold);
  return Status::Ok();
}

// Stage: the segment errors of the search on all the data, per feature set: a fold's
// search refits only the segments the fold has rows in.
void SearchOnAllData(TrainingState& t) {
  if (!t.searching) return;
  for (size_t fs = 0; fs < t.feature_count(); ++fs)
    t.base_errors[fs] =
        SegmentErrors(*t.searched, t.feature_sets[fs], -1, t.min_samples, nullptr);
}

// `c` with the shrink strength of lowest held-out MAE without fold `skip` (-1: none),
// over every stride-th row, a tie to the weaker; that MAE into `found` when not null.
RangeConfig Shrunk(const TrainingState& t, RangeConfig c, int skip, Partition* found) {
  const PerStrength mae =
      ShrunkHeldOutMaes(c, t.rows_of_fold, skip, t.min_samples, t.stride);
  const size_t best =
      static_cast<size_t>(std::min_element(mae.begin(), mae.end()) - mae.begin());
  c.shrink = kShrinkStrengths[best];
  if (found) {
    found->holdout_mae = mae[best];
    found->found = std::isfinite(mae[best]);
  }
  return c;
}

// The config of method m with feature set fs, with fold `skip` left out of the search
// (-1: none); the partition the search found (fixed-shrunk: the held-out MAE of the
// strength it chose) into `found` when not null.
RangeConfig ConfigOf(const TrainingState& t, Method m, size_t fs, int skip,
                     Partition* found) {
  FeatureSet f = t.feature_sets[fs];
  if (m == Method::kSimple) return RangeConfig{t.searched, {0}, f};
  if (m == Method::kFixed) return EveryBin(t.fixed_set, f);
  if (m == Method::kFixedFallback) return EveryBin(t.fixed_set, f, true);
  // A range too short to fit is shrunk all the way: the one-range fit serves it.
  if (m == Method::kFixedShrunk)
    return Shrunk(t, EveryBin(t.fixed_set, f, true), skip, found);
  Partition p = BestPartition(
      *t.searched,
      skip < 0 ? t.base_errors[fs]
               : SegmentErrors(*t.searched, f, skip, t.min_samples, &t.base_errors[fs]),
      skip, t.options.max_ranges, t.options.parsimony_margin);
  if (found) *found = p;
  if (!p.found) return RangeConfig{t.searched, {}, f};
  return RangeConfig{t.searched, p.starts, f};
}

// The held-out MAE that chooses between feature sets without fold `skip`.
double InnerMae(const TrainingState& t, Method m, const RangeConfig& c,
                const Partition& p, int skip) {
  if (Chooses(m)) return p.found ? p.holdout_mae : kInf;
  return MaeOf(HeldOutOf(c, Target::kZ, skip, t.min_samples, true, nullptr));
}

// The nested predictions of every row: each fold predicted with the choices redone
// without it.
struct NestedPredictions {
  // Per method, of its whole procedure. Empty where nothing is chosen (one feature set,
  // no search) until JudgeCandidates fills in the held-out predictions.
  std::vector<std::vector<double>> of_method;
  // Per method that Chooses, per feature set: of that candidate with its choice (auto's
  // boundaries, fixed-shrunk's strength) redone in every fold.
  std::vector<std::vector<std::vector<double>>> of_candidate;
};

// Fold o under method mi: every feature set's config without the fold, the one chosen
// without it predicting the fold.
void NestedFold(const TrainingState& t, size_t mi, int o, NestedPredictions& nested) {
  const Method m = t.methods[mi];
  std::vector<RangeConfig> configs;
  std::vector<double> mae;
  for (size_t fs = 0; fs < t.feature_count(); ++fs) {
    Partition p;
    configs.push_back(ConfigOf(t, m, fs, o, &p));
    mae.push_back(configs.back().starts.empty() ? kInf
                                                : InnerMae(t, m, configs.back(), p, o));
    if (Chooses(m) && !configs.back().starts.empty())
      PredictFold(configs.back(), t.rows_of_fold[o], o, t.min_samples,
                  nested.of_candidate[mi][fs]);
  }
  // Nothing could be judged without this fold: the fewest features.
  int pick = std::max(0, ChooseParsimonious(mae, t.options.parsimony_margin));
  if (!configs[pick].starts.empty())
    PredictFold(configs[pick], t.rows_of_fold[o], o, t.min_samples, nested.of_method[mi]);
}

// Stage: nested cross-validation. In every outer fold the search and the feature choice
// are redone without it, then the fold is predicted.
NestedPredictions NestedSearch(const TrainingState& t) {
  const size_t n = t.samples.size();
  NestedPredictions nested;
  nested.of_method.assign(t.methods.size(),
                          std::vector<double>(t.choosing ? n : 0, kNaN));
  nested.of_candidate.resize(t.methods.size());
  for (size_t mi = 0; mi < t.methods.size(); ++mi) {
    if (Chooses(t.methods[mi]))
      nested.of_candidate[mi].assign(t.feature_count(), std::vector<double>(n, kNaN));
  }
  for (int o = 0; o < t.split.folds && t.choosing; ++o) {
    if (t.rows_of_fold[o].empty()) continue;
    for (size_t mi = 0; mi < t.methods.size(); ++mi) {
      // Nothing to choose: nested is held-out (filled in by JudgeCandidates).
      if (t.feature_count() == 1 && !Chooses(t.methods[mi])) continue;
      NestedFold(t, mi, o, nested);
    }
  }
  return nested;
}

// The candidate of method mi with feature set fs and config c on all the data: judged
// in-sample, held out and nested. Where the method chooses nothing its held-out
// predictions are its nested ones, into nested.of_method[mi].
Candidate JudgeCandidate(const TrainingState& t, size_t mi, size_t fs,
                         const RangeConfig& c, NestedPredictions& nested) {
  const Method m = t.methods[mi];
  Candidate cand;
  cand.method = m;
  cand.features = t.feature_sets[fs];
  if (c.starts.empty()) return cand;
  cand.boundaries = c.Boundaries();
  cand.shrink = c.shrink;
  cand.in_sample = InSampleFigures(c, Target::kZ, t.min_samples);
  std::vector<double> held;  // of a method that chooses only features: for its stops
  if (t.feature_count() == 1 && !Chooses(m)) {
    nested.of_method[mi] = HeldOutPredictions(c, Target::kZ, t.min_samples, t.split.fold);
    cand.holdout = FiguresOf(t.samples, nested.of_method[mi], Target::kZ);
  } else if (!Chooses(m)) {
    held = HeldOutPredictions(c, Target::kZ, t.min_samples, t.split.fold);
    cand.holdout = FiguresOf(t.samples, held, Target::kZ);
  } else {
    cand.holdout = HeldOutFigures(c, Target::kZ, t.min_samples, t.split.fold);
  }
  cand.nested = Chooses(m) ? FiguresOf(t.samples, nested.of_candidate[mi][fs], Target::kZ)
                           : cand.holdout;
  cand.stops =
      StopsPredicted(t.split.positions, Chooses(m) ? nested.of_candidate[mi][fs]
                                        : t.feature_count() == 1 ? nested.of_method[mi]
                                                                 : held);
  return cand;
}

// What a method picks on all the data.
struct MethodPick {
  RangeConfig config;    // starts empty when none of its candidates could be fitted
  size_t candidate = 0;  // in ModelVersion::candidates, when config is set
};

// Method mi's candidates (one per feature set) into model.candidates, the one it
// picks by held-out MAE, and its summary into model.methods.
MethodPick JudgeMethod(const TrainingState& t, size_t mi, NestedPredictions& nested,
                       ModelVersion& model) {
  std::vector<double> holdout_mae;
  const size_t first = model.candidates.size();
  std::vector<RangeConfig> configs;
  for (size_t fs = 0; fs < t.feature_count(); ++fs) {
    Partition p;
    RangeConfig c = ConfigOf(t, t.methods[mi], fs, -1, &p);
    Candidate cand = JudgeCandidate(t, mi, fs, c, nested);
    holdout_mae.push_back(cand.holdout.samples > 0 ? cand.holdout.mae_mm : kInf);
    model.candidates.push_back(std::move(cand));
    configs.push_back(std::move(c));
  }
  std::vector<double>& pred = nested.of_method[mi];
  if (pred.empty()) pred.assign(t.samples.size(), kNaN);
  int pick = std::max(0, ChooseParsimonious(holdout_mae, t.options.parsimony_margin));
  MethodSummary summary;
  summary.method = t.methods[mi];
  summary.nested = FiguresOf(t.samples, pred, Target::kZ);
  summary.stops = StopsPredicted(t.split.positions, pred);
  MethodPick out;
  if (!configs[pick].starts.empty()) {
    model.candidates[first + pick].chosen = true;
    out.candidate = first + pick;
    summary.features = t.feature_sets[pick];
    summary.boundaries = configs[pick].Boundaries();
    out.config = configs[pick];
  }
  model.methods.push_back(std::move(summary));
  return out;
}

// Stage: every candidate on all the data, and what each method picks.
std::vector<MethodPick> JudgeCandidates(const TrainingState& t, NestedPredictions& nested,
                                        ModelVersion& model) {
  std::vector<MethodPick> picks;
  for (size_t mi = 0; mi < t.methods.size(); ++mi)
    picks.push_back(JudgeMethod(t, mi, nested, model));
  return picks;
}

// "stop 7", or "row 12" for a sample without one.
std::string StopName(const Sample& s, size_t row) {
  return s.stop ? "stop " + std::to_string(*s.stop) : "row " + std::to_string(row + 1);
}

// Why method mi, judged on fewer stops than the most any method was judged on, is not
// compared: the first stop it could not predict, and the light range of its config on
// all the data that stop falls into, with the samples that range keeps without it.
std::string NotComparedReason(const TrainingState& t, const MethodPick& pick,
                              const std::vector<double>& pred, size_t stops,
                              size_t most) {
  std::string out = "judged on " + std::to_string(stops) + " of the " +
                    std::to_string(most) + " stops the others were";
  size_t row = 0;
  while (row < pred.size() && !std::isnan(pred[row])) ++row;
  if (row == pred.size() || pick.config.starts.empty()) return out;
  const RangeConfig& c = pick.config;
  const int k = c.SegmentOf(t.samples[row].measured.lux);
  const size_t total = c.set->Sum(c.starts[k], c.end(k)).count();
  size_t kept = total;
  for (size_t i = 0; i < t.samples.size(); ++i)
    kept -= t.split.fold[i] == t.split.fold[row] &&
            c.SegmentOf(t.samples[i].measured.lux) == k;
  auto ranges = LightRanges::Make(c.Boundaries());
  const std::string range =
      "light range " + (ranges.ok() ? ranges->Describe(k) : std::to_string(k));
  if (total < t.min_samples) {
    return out + ": " + range + " has " + std::to_string(total) + " samples in all (at " +
           "least " + std::to_string(t.min_samples) + " needed), first at " +
           StopName(t.samples[row], row);
  }
  out += ": without " + StopName(t.samples[row], row) + ", " + range + " keeps " +
         std::to_string(kept) + " samples";
  if (kept < t.min_samples)
    return out + " (at least " + std::to_string(t.min_samples) + " needed)";
  return out + ", too few distinct to fit " + c.features.ToString();
}

// Stage: the served method, recorded in the model: the lowest nested MAE, a tie to the
// simpler, among the methods judged on every stop any method was judged on (a method
// whose ranges cannot be refitted without some stops is not compared on the easier
// rest); when none could be judged (too few stops), the simplest that can be fitted.
Result<size_t> ChooseServed(const TrainingState& t, const std::vector<MethodPick>& picks,
                            const std::vector<std::vector<double>>& nested_of,
                            ModelVersion& model) {
  size_t judged = 0;
  for (const MethodSummary& m : model.methods)
    judged = std::max(judged, m.nested.samples);
  int served = -1;
  for (size_t mi = 0; mi < picks.size(); ++mi) {
    const Figures& nested = model.methods[mi].nested;
    if (picks[mi].config.starts.empty() || nested.samples == 0 || nested.samples < judged)
      continue;
    if (served < 0 || nested.mae_mm < model.methods[served].nested.mae_mm)
      served = static_cast<int>(mi);
  }
  for (size_t mi = 0; mi < picks.size() && served < 0; ++mi) {
    if (!picks[mi].config.starts.empty()) served = static_cast<int>(mi);
  }
  size_t most = 0;
  for (const MethodSummary& m : model.methods) most = std::max(most, m.stops);
  for (size_t mi = 0; mi < picks.size(); ++mi) {
    MethodSummary& m = model.methods[mi];
    if (m.nested.samples < judged)
      m.not_compared = NotComparedReason(t, picks[mi], nested_of[mi], m.stops, most);
  }
  if (served < 0) {
    return FailedPrecondition(
        std::string("no candidate could be fitted and judged") +
        (t.options.method ? std::string(" for method ") + MethodName(*t.options.method)
                          : std::string()) +
        " on " + std::to_string(t.samples.size()) + " samples");
  }
  const RangeConfig& cfg = picks[served].config;
  model.method = t.methods[served];
  model.features = cfg.features;
  auto ranges = LightRanges::Make(cfg.Boundaries());
  if (!ranges.ok()) return Internal("served boundaries: " + ranges.status().message());
  model.light_ranges = *ranges;
  for (Candidate& c : model.candidates) c.served = c.chosen && c.method == model.method;
  return static_cast<size_t>(served);
}

// Stage: the served fits on all the data, with the reason of every range that could
// not be fitted.
Status FitServedRanges(const TrainingState& t, const RangeConfig& cfg,
                       ModelVersion& model) {
  std::string reasons;
  bool any_range = false;
  // A shrunk config's fits: SolveMoments below decides which ranges can be fitted.
  const auto shrunk = cfg.shrink > 0 ? FitsOf(cfg, Target::kZ, -1, t.min_samples)
                                     : std::vector<std::optional<Coefficients>>();
  for (int k = 0; k < cfg.segments(); ++k) {
    RangeModel rm;
    rm.index = k;
    rm.lux_lo = model.light_ranges.lo(k);
    rm.lux_hi = model.light_ranges.hi(k);
    Moments m = cfg.set->Sum(cfg.starts[k], cfg.end(k));
    rm.samples = m.count();
    auto fit = SolveMoments(m, t.samples.front(), t.min_samples, cfg.features);
    if (!fit.ok() && cfg.fallback) {
      rm.skipped_reason = fit.status().message();
      rm.fallback = true;
      fit = SolveMoments(cfg.set->Sum(0, cfg.set->bins()), t.samples.front(),
                         t.min_samples, cfg.features);
    }
    if (fit.ok()) {
      LinearFit lf;
      lf.coef = cfg.shrink > 0 && shrunk[k] ? *shrunk[k] : fit->coef;
      lf.dropped_features = std::move(fit->dropped_features);
      rm.fit = std::move(lf);
      any_range = true;
    } else {
      rm.fallback = false;
      rm.skipped_reason = fit.status().message();
      reasons += "; range " + model.light_ranges.Describe(k) + ": " + rm.skipped_reason;
    }
    model.ranges.push_back(std::move(rm));
  }
  if (!any_range) return FailedPrecondition("no light range could be fitted" + reasons);
  return Status::Ok();
}

// Stage: the spans and in-sample figures of every served range, and the in-sample
// figures of the raw tracker and of the served correction.
void FigureServedRanges(const TrainingState& t, const RangeConfig& cfg,
                        ModelVersion& model) {
  std::vector<Span> spans(model.ranges.size(), Span::Empty());
  std::vector<FigureSums> range_sums(model.ranges.size());
  FigureSums raw_sums, served_sums;
  for (const Sample& s : t.samples) {
    raw_sums.Add(s, s.measured.z_mm);
    int k = cfg.SegmentOf(s.measured.lux);
    const auto& fit = model.ranges[k].fit;
    if (!fit) continue;
    spans[k].Add(s.measured);
    double z = fit->coef.Apply(s.measured);
    range_sums[k].Add(s, z);
    served_sums.Add(s, z);
  }
  for (size_t k = 0; k < model.ranges.size(); ++k) {
    RangeModel& r = model.ranges[k];
    if (!r.fit) continue;
    if (range_sums[k].Get().samples == 0) {
      // A fit borrowed for a range no sample fell in (a fallback, a shrunk range) was
      // tested on no light of its own: it serves nothing rather than an empty span.
      r.fit.reset();
      r.fallback = false;
      r.skipped_reason = "no training sample falls in this light range";
      continue;
    }
    r.fit->span = spans[k];
    r.fit->figures = range_sums[k].Get();
  }
  model.raw = raw_sums.Get();
  model.ranged = served_sums.Get();
}

// Stage: the held-out figures of the served method, and the intervals calibrated on
// its nested residuals.
void JudgeServed(const TrainingState& t, const MethodPick& pick, size_t served,
                 const std::vector<double>& nested_pred, ModelVersion& model) {
  model.holdout.raw = model.raw;  // the raw tracker fits nothing: held out, the same
  model.holdout.ranged = model.candidates[pick.candidate].holdout;
  model.holdout.nested = model.methods[served].nested;
  // Coverage by light range: the served model's ranges, or the camera's when one range
  // serves.
  const LightRanges& ranges =
      model.light_ranges.count() > 1 ? model.light_ranges : t.options.light_ranges;
  model.interval = Calibrate({t.samples, nested_pred, nested_pred, t.split, Target::kZ},
                             t.options.confidence, ranges, t.options.interval_scale);
}

// Stage: how far beyond its trained light and depth each served range answers, by
// holding out its lowest and highest stops in each (see model/edge_checks.h). A
// fallback range borrows the one-range fit and answers its own trained span only.
void CheckServedEdges(const TrainingState& t, const RangeConfig& cfg,
                      ModelVersion& model) {
  std::vector<std::vector<size_t>> rows(model.ranges.size());
  for (size_t i = 0; i < t.samples.size(); ++i)
    rows[cfg.SegmentOf(t.samples[i].measured.lux)].push_back(i);
  const double conf = t.options.confidence;
  for (RangeModel& r : model.ranges) {
    if (!r.fit || r.fallback) continue;
    EdgeCheckInput in{t.samples,      std::move(rows[r.index]),
                      model.features, r.lux_lo,
                      r.lux_hi,       t.min_samples};
    r.lux_edges = CheckEdges(in, EdgeInput::kLux, model.interval, conf);
    in.lo = 0, in.hi = kInf;
    r.z_edges = CheckEdges(in, EdgeInput::kZ, model.interval, conf);
  }
}

// Stage: the predictions of every sample for the calibration report.
void FillTrace(const TrainingState& t, const RangeConfig& cfg,
               const std::vector<double>& served_holdout, TrainingTrace& trace) {
  const RangeConfig baseline = Baseline(t);
  const RangeConfig ranged = EveryBin(t.fixed_set, FeatureSet());
  trace.simple_z = InSample(baseline, Target::kZ, t.min_samples);
  trace.simple_holdout_z =
      HeldOutPredictions(baseline, Target::kZ, t.min_samples, t.split.fold);
  trace.ranged_z = InSample(ranged, Target::kZ, t.min_samples);
  trace.ranged_holdout_z =
      HeldOutPredictions(ranged, Target::kZ, t.min_samples, t.split.fold);
  trace.served_holdout_z = served_holdout;
  trace.ranged_range.clear();
  trace.served_range.clear();
  for (const Sample& s : t.samples) {
    trace.ranged_range.push_back(ranged.SegmentOf(s.measured.lux));
    trace.served_range.push_back(cfg.SegmentOf(s.measured.lux));
  }
}

std::string Mm(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v << " mm";
  return s.str();
}

// x or y (target `t`) corrected with the served ranges and features, when the runs
// moved the marker along it by more than options.lateral_min_span_mm; its interval
// calibrated on its held-out residuals, its scale following the nested z `depth`.
void FitLateralAxis(const TrainingState& t, const RangeConfig& cfg, Target target,
                    const std::vector<double>& depth, ModelVersion& model) {
  Lateral& lat = target == Target::kX ? model.lateral_x : model.lateral_y;
  const char* axis = target == Target::kX ? "x" : "y";
  double lo = kInf, hi = -kInf;
  for (const Sample& s : t.samples) {
    lo = std::min(lo, TruthOf(s, target));
    hi = std::max(hi, TruthOf(s, target));
  }
  if (hi - lo <= t.options.lateral_min_span_mm) {
    lat.note = std::string("true ") + axis + " spans " + Mm(hi - lo) +
               " in the runs (at most " + Mm(t.options.lateral_min_span_mm) +
               "): " + axis + " passes through as measured";
    return;
  }
  auto fits = FitsOf(cfg, target, -1, t.min_samples);
  int fitted = 0;
  for (size_t k = 0; k < fits.size(); ++k) {
    if (!fits[k] || !model.ranges[k].fit) continue;
    LinearFit lf;
    lf.coef = *fits[k];
    lf.span = model.ranges[k].fit->span;
    (target == Target::kX ? model.ranges[k].x_fit : model.ranges[k].y_fit) = lf;
    ++fitted;
  }
  lat.corrected = fitted > 0;
  lat.in_sample = InSampleFigures(cfg, target, t.min_samples);
  const std::vector<double> held =
      HeldOutPredictions(cfg, target, t.min_samples, t.split.fold);
  lat.holdout = FiguresOf(t.samples, held, target);
  if (lat.corrected) {
    lat.interval =
        Calibrate({t.samples, held, depth, t.split, target}, t.options.confidence,
                  model.light_ranges, t.options.interval_scale);
  }
  lat.note = std::string("true ") + axis + " spans " + Mm(hi - lo) + ": " + axis +
             " corrected in " + std::to_string(fitted) + " of " +
             std::to_string(fits.size()) + " light ranges";
}

// Stage: x and y, corrected with the same ranges and features where the runs moved
// them, with intervals whose scale follows the nested z `depth`.
void FitLateral(const TrainingState& t, const RangeConfig& cfg,
                const std::vector<double>& depth, ModelVersion& model) {
  for (Target target : {Target::kX, Target::kY})
    FitLateralAxis(t, cfg, target, depth, model);
}

}  // namespace

Result<ModelVersion> TrainModel(const std::vector<Sample>& samples,
                                const TrainOptions& options, TrainingTrace* trace) {
  LUXPOSE_RETURN_IF_ERROR(CheckInputs(samples, options));
  TrainingState t(samples, options);
  ModelVersion model;
  model.sample_count = samples.size();
  model.holdout.folds = t.split.folds;
  model.holdout.scheme = t.split.scheme;
  model.feature_support = t.support;

  LUXPOSE_RETURN_IF_ERROR(FitBaseline(t, model));
  SearchOnAllData(t);
  NestedPredictions nested = NestedSearch(t);
  const std::vector<MethodPick> picks = JudgeCandidates(t, nested, model);
  LUXPOSE_ASSIGN_OR_RETURN(auto served, ChooseServed(t, picks, nested.of_method, model));
  const MethodPick& pick = picks[served];
  LUXPOSE_RETURN_IF_ERROR(FitServedRanges(t, pick.config, model));
  FigureServedRanges(t, pick.config, model);
  JudgeServed(t, pick, served, nested.of_method[served], model);
  CheckServedEdges(t, pick.config, model);
  if (trace) FillTrace(t, pick.config, nested.of_method[served], *trace);
  FitLateral(t, pick.config, nested.of_method[served], model);
  // What serves must be sound where it is stored, exported or read back.
  if (Status checked = CheckVersion(model); !checked.ok()) {
    return FailedPrecondition("the trained model fails its checks: " + checked.message() +
                              "; the runs may hold too few distinct stops or truths");
  }
  return model;
}

}  // namespace luxpose
