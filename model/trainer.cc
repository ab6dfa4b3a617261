#include "model/trainer.h"

#include <map>
#include <utility>

namespace luxpose {
namespace {

// Row indices of the samples, grouped by rail stop, in a deterministic order.
std::vector<std::vector<size_t>> GroupByStop(const std::vector<Sample>& samples) {
  std::map<std::pair<int, int64_t>, std::vector<size_t>> groups;
  for (size_t i = 0; i < samples.size(); ++i) {
    auto key = samples[i].stop ? std::make_pair(0, int64_t{*samples[i].stop})
                               : std::make_pair(1, static_cast<int64_t>(i));
    groups[key].push_back(i);
  }
  std::vector<std::vector<size_t>> out;
  out.reserve(groups.size());
  for (auto& [key, rows] : groups) out.push_back(std::move(rows));
  return out;
}

// Rows of the training set per light range.
std::vector<std::vector<size_t>> SplitByRange(const std::vector<Sample>& samples,
                                              const std::vector<size_t>& rows,
                                              const LightRanges& ranges) {
  std::vector<std::vector<size_t>> out(ranges.count());
  for (size_t r : rows) out[ranges.RangeOf(samples[r].measured.lux)].push_back(r);
  return out;
}

// Collects (row, prediction) pairs and turns them into figures.
struct Predictions {
  std::vector<size_t> rows;
  std::vector<double> z;
  void Add(size_t row, double value) {
    rows.push_back(row);
    z.push_back(value);
  }
  Figures Of(const std::vector<Sample>& samples) const {
    return ComputeFigures(samples, rows, z);
  }
};

Holdout CrossValidate(const std::vector<Sample>& samples, const TrainOptions& options) {
  auto groups = GroupByStop(samples);
  Holdout h;
  bool one_out = groups.size() <= options.max_leave_one_out_stops;
  h.folds = one_out ? static_cast<int>(groups.size()) : options.k_folds;
  h.scheme = one_out ? "leave-one-stop-out" : "k-fold by stop";

  std::vector<int> fold_of(samples.size());
  for (size_t g = 0; g < groups.size(); ++g) {
    for (size_t r : groups[g]) fold_of[r] = one_out ? static_cast<int>(g) : g % h.folds;
  }

  Predictions simple, ranged;
  for (int f = 0; f < h.folds; ++f) {
    std::vector<size_t> train, test;
    for (size_t i = 0; i < samples.size(); ++i)
      (fold_of[i] == f ? test : train).push_back(i);
    if (test.empty()) continue;

    auto simple_fit = FitLinear(samples, train, options.min_samples_per_range);
    auto train_by_range = SplitByRange(samples, train, options.light_ranges);
    auto test_by_range = SplitByRange(samples, test, options.light_ranges);
    for (size_t r : test) {
      if (simple_fit.ok()) simple.Add(r, simple_fit->coef.Apply(samples[r].measured));
    }
    for (size_t k = 0; k < test_by_range.size(); ++k) {
      if (test_by_range[k].empty()) continue;
      auto fit = FitLinear(samples, train_by_range[k], options.min_samples_per_range);
      if (!fit.ok()) continue;
      for (size_t r : test_by_range[k])
        ranged.Add(r, fit->coef.Apply(samples[r].measured));
    }
  }

  h.simple = simple.Of(samples);
  h.ranged = ranged.Of(samples);
  return h;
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

  const std::vector<size_t> all = AllRows(samples.size());
  auto simple = FitLinear(samples, all, options.min_samples_per_range);
  if (!simple.ok()) {
    return FailedPrecondition("cannot fit the simple model on " +
                              std::to_string(samples.size()) +
                              " samples: " + simple.status().message());
  }
  model.simple = std::move(simple).value();

  std::vector<double> raw_z;
  for (const Sample& s : samples) raw_z.push_back(s.measured.z_mm);
  model.raw = ComputeFigures(samples, all, raw_z);

  Predictions ranged;
  std::string reasons;
  auto by_range = SplitByRange(samples, all, options.light_ranges);
  for (size_t k = 0; k < by_range.size(); ++k) {
    RangeModel rm;
    rm.index = static_cast<int>(k);
    rm.lux_lo = options.light_ranges.lo(rm.index);
    rm.lux_hi = options.light_ranges.hi(rm.index);
    rm.samples = by_range[k].size();
    auto fit = FitLinear(samples, by_range[k], options.min_samples_per_range);
    if (fit.ok()) {
      for (size_t r : by_range[k]) ranged.Add(r, fit->coef.Apply(samples[r].measured));
      rm.fit = std::move(fit).value();
    } else {
      rm.skipped_reason = fit.status().message();
      reasons +=
          "; range " + options.light_ranges.Describe(rm.index) + ": " + rm.skipped_reason;
    }
    model.ranges.push_back(std::move(rm));
  }
  if (ranged.rows.empty()) {
    return FailedPrecondition("no light range could be fitted" + reasons);
  }
  model.ranged = ranged.Of(samples);
  model.holdout = CrossValidate(samples, options);
  model.holdout.raw =
      model.raw;  // the raw tracker fits nothing: held out, it is the same
  return model;
}

}  // namespace luxpose
