#include "model/range_search.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

namespace luxpose {

BinnedSet::BinnedSet(const std::vector<Sample>& samples, const std::vector<int>& fold,
                     int folds, std::vector<double> cuts, size_t search_stride)
    : samples_(samples),
      folds_(folds),
      search_stride_(search_stride),
      cuts_(std::move(cuts)) {
  origin_ = samples.empty() ? Moments::Vector::Zero() : Moments::Origin(samples[0]);
  const int nb = bins();
  const size_t blocks = static_cast<size_t>(nb) * folds_;
  std::vector<Moments> cell(blocks);
  std::vector<int> bin_of(samples.size());
  std::vector<size_t> count(blocks, 0), search_count(blocks, 0);
  for (size_t i = 0; i < samples.size(); ++i) {
    double lux = samples[i].measured.lux;
    int bin = static_cast<int>(std::upper_bound(cuts_.begin(), cuts_.end(), lux) -
                               cuts_.begin());
    bin_of[i] = bin;
    size_t block = static_cast<size_t>(bin) * folds_ + fold[i];
    cell[block].Add(Moments::Row(samples[i], origin_));
    ++count[block];
    search_count[block] += i % search_stride == 0;
  }

  count_prefix_.assign(static_cast<size_t>(nb + 1) * folds_, 0);
  for (int b = 0; b < nb; ++b) {
    for (int f = 0; f < folds_; ++f) {
      count_prefix_[static_cast<size_t>(b + 1) * folds_ + f] =
          count_prefix_[static_cast<size_t>(b) * folds_ + f] +
          count[static_cast<size_t>(b) * folds_ + f];
    }
  }
  prefix_.assign(static_cast<size_t>(nb + 1) * folds_, Moments());
  total_.assign(nb + 1, Moments());
  for (int b = 0; b < nb; ++b) {
    total_[b + 1] = total_[b];
    for (int f = 0; f < folds_; ++f) {
      Moments& next = prefix_[static_cast<size_t>(b + 1) * folds_ + f];
      next = prefix_[static_cast<size_t>(b) * folds_ + f];
      next += cell[static_cast<size_t>(b) * folds_ + f];
      total_[b + 1] += cell[static_cast<size_t>(b) * folds_ + f];
    }
  }

  start_.assign(blocks + 1, 0);
  search_end_.assign(blocks, 0);
  for (size_t k = 0; k < blocks; ++k) start_[k + 1] = start_[k] + count[k];
  std::vector<size_t> next_search(start_.begin(), start_.end() - 1);
  std::vector<size_t> next_other(blocks);
  for (size_t k = 0; k < blocks; ++k) {
    search_end_[k] = start_[k] + search_count[k];
    next_other[k] = search_end_[k];
  }
  rows_.resize(samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    size_t block = static_cast<size_t>(bin_of[i]) * folds_ + fold[i];
    rows_[i % search_stride == 0 ? next_search[block]++ : next_other[block]++] = i;
  }
}

Moments BinnedSet::Sum(int a, int b) const {
  Moments m = total_[b];
  m -= total_[a];
  return m;
}

Moments BinnedSet::SumFold(int a, int b, int f) const {
  Moments m = prefix_[static_cast<size_t>(b) * folds_ + f];
  m -= prefix_[static_cast<size_t>(a) * folds_ + f];
  return m;
}

namespace {

double TruthOf(const Sample& s, Target target) {
  switch (target) {
    case Target::kX:
      return s.true_x_mm;
    case Target::kY:
      return s.true_y_mm;
    default:
      return s.true_z_mm;
  }
}

// The closed form applies to folds of at most this many rows.
constexpr size_t kMaxClosedForm = 8;

// Leave-one-fold-out residuals in closed form: r_G = (I - H_GG)^-1 e_G for the g rows
// G of fold f in bins [a, b), e their residuals under `full` (the fit on all folds), H
// their leverages. Adds them to `out` (predictions into `predictions` when not null);
// false when the fold carries the fit: without it, no fit.
bool ClosedFormFold(const BinnedSet& set, int a, int b, int f, size_t g,
                    const StandardFit& full, Target target, SegmentHeldOut& out,
                    std::vector<double>* predictions) {
  using Group = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxClosedForm,
                              kMaxClosedForm>;
  using GroupVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxClosedForm, 1>;
  size_t rows_of_group[kMaxClosedForm];
  StandardFit::SmallVector z[kMaxClosedForm], q[kMaxClosedForm];
  GroupVector e(g);
  size_t i = 0;
  set.ForEachRow(a, b, f, false, [&](size_t row) {
    const Sample& s = set.samples()[row];
    rows_of_group[i] = row;
    z[i] = full.Standardize(s.measured);
    q[i] = full.p > 0 ? StandardFit::SmallVector(full.ldlt.solve(z[i]))
                      : StandardFit::SmallVector();
    e(i) = TruthOf(s, target) - full.coef.Apply(s.measured);
    ++i;
  });
  Group h(g, g);
  const double inv_n = 1.0 / static_cast<double>(full.n);
  for (size_t r = 0; r < g; ++r) {
    for (size_t c = 0; c < g; ++c) {
      double lev = (1.0 + (full.p > 0 ? z[r].dot(q[c]) : 0.0)) * inv_n;
      h(r, c) = (r == c ? 1.0 : 0.0) - lev;
    }
  }
  Eigen::LDLT<Group> solve(h);
  if (solve.info() != Eigen::Success || solve.vectorD().minCoeff() <= 1e-9) return false;
  GroupVector r = solve.solve(e);
  for (size_t k = 0; k < g; ++k) {
    out.abs_sum += std::abs(r(k));
    ++out.rows;
    if (predictions) {
      const Sample& s = set.samples()[rows_of_group[k]];
      (*predictions)[rows_of_group[k]] = TruthOf(s, target) - r(k);
    }
  }
  return true;
}

// Fold f's rows of bins [a, b) (only the search's when `search_only`) predicted by the
// fit on `total` without the fold, added to `out` (and into `predictions` when not
// null); false when that fit cannot be made.
bool RefitFold(const BinnedSet& set, int a, int b, int f, const Moments& total,
               FeatureSet features, Target target, size_t min_samples, bool search_only,
               SegmentHeldOut& out, std::vector<double>* predictions) {
  Moments train = total;
  train -= set.SumFold(a, b, f);
  Coefficients c;
  if (!SolveMomentsFast(train, set.origin(), min_samples, features, target, &c))
    return false;
  set.ForEachRow(a, b, f, search_only, [&](size_t row) {
    const Sample& s = set.samples()[row];
    double p = c.Apply(s.measured);
    out.abs_sum += std::abs(p - TruthOf(s, target));
    ++out.rows;
    if (predictions) (*predictions)[row] = p;
  });
  return true;
}

}  // namespace

SegmentHeldOut HeldOutOfSegment(const BinnedSet& set, int a, int b, FeatureSet features,
                                Target target, int skip, size_t min_samples,
                                bool search_only, std::vector<double>* predictions) {
  SegmentHeldOut out;
  const size_t needed_stops = static_cast<size_t>(features.size()) + 2;
  size_t stops = 0, rows = 0;
  for (int f = 0; f < set.folds(); ++f) {
    size_t n = f == skip ? 0 : set.Count(a, b, f);
    stops += n > 0;
    rows += n;
  }
  // A search only needs to know the segment cannot be a range.
  if (stops < needed_stops || rows <= min_samples) {
    out.complete = false;
    if (search_only) return out;
  }
  Moments total = set.Sum(a, b);
  if (skip >= 0) total -= set.SumFold(a, b, skip);

  // A search over every row can leave out the folds of few rows in closed form.
  StandardFit full;
  const bool closed =
      search_only && set.search_stride() == 1 &&
      SolveStandard(total, set.origin(), min_samples, features, target, &full);
  for (int f = 0; f < set.folds(); ++f) {
    if (f == skip) continue;
    const size_t g = set.Count(a, b, f);
    if (g == 0) continue;
    if (closed && g <= kMaxClosedForm) {
      if (total.count() - g < std::max(min_samples, needed_stops) ||
          !ClosedFormFold(set, a, b, f, g, full, target, out, predictions)) {
        out.complete = false;
        return out;
      }
      continue;
    }
    if (!RefitFold(set, a, b, f, total, features, target, min_samples, search_only, out,
                   predictions)) {
      out.complete = false;
      if (search_only) return out;
    }
  }
  return out;
}

int ChooseParsimonious(const std::vector<double>& mae, double margin) {
  int chosen = -1;
  for (size_t i = 0; i < mae.size(); ++i) {
    if (!std::isfinite(mae[i])) continue;
    if (chosen < 0 || mae[i] < mae[chosen] * (1.0 - margin)) chosen = static_cast<int>(i);
  }
  return chosen;
}

std::vector<double> SegmentErrors(const BinnedSet& set, FeatureSet features, int skip,
                                  size_t min_samples, const std::vector<double>* base) {
  const int nb = set.bins();
  std::vector<double> err(static_cast<size_t>(nb + 1) * (nb + 1),
                          std::numeric_limits<double>::infinity());
  for (int a = 0; a < nb; ++a) {
    for (int b = a + 1; b <= nb; ++b) {
      size_t k = static_cast<size_t>(a) * (nb + 1) + b;
      if (base && skip >= 0 && set.Count(a, b, skip) == 0) {
        err[k] = (*base)[k];
        continue;
      }
      SegmentHeldOut h = HeldOutOfSegment(set, a, b, features, Target::kZ, skip,
                                          min_samples, true, nullptr);
      if (h.complete) err[k] = h.abs_sum;
    }
  }
  return err;
}

Partition BestPartition(const BinnedSet& set, const std::vector<double>& err, int skip,
                        int max_ranges, double margin) {
  const int nb = set.bins();
  const double inf = std::numeric_limits<double>::infinity();
  // best[k][b]: the lowest sum over bins [0, b) in k + 1 segments; from[k][b] where its
  // last segment starts.
  std::vector<std::vector<double>> best(max_ranges, std::vector<double>(nb + 1, inf));
  std::vector<std::vector<int>> from(max_ranges, std::vector<int>(nb + 1, -1));
  for (int b = 1; b <= nb; ++b) best[0][b] = err[b];
  for (int k = 1; k < max_ranges; ++k) {
    for (int b = 1; b <= nb; ++b) {
      for (int a = 1; a < b; ++a) {
        double e = best[k - 1][a] + err[static_cast<size_t>(a) * (nb + 1) + b];
        if (e < best[k][b]) {
          best[k][b] = e;
          from[k][b] = a;
        }
      }
    }
  }
  size_t total_rows = 0;
  for (int f = 0; f < set.folds(); ++f) {
    if (f != skip) set.ForEachRow(0, nb, f, true, [&](size_t) { ++total_rows; });
  }
  std::vector<double> mae(max_ranges, inf);
  for (int k = 0; k < max_ranges; ++k) {
    if (std::isfinite(best[k][nb]) && total_rows > 0)
      mae[k] = best[k][nb] / static_cast<double>(total_rows);
  }
  Partition p;
  int k = ChooseParsimonious(mae, margin);
  if (k < 0) return p;
  p.found = true;
  p.holdout_mae = mae[k];
  std::vector<int> starts;
  for (int b = nb; k >= 0; --k) {
    int a = k == 0 ? 0 : from[k][b];
    starts.push_back(a);
    b = a;
  }
  std::reverse(starts.begin(), starts.end());
  p.starts = std::move(starts);
  return p;
}

}  // namespace luxpose
