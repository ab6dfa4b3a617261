#include "model/identifiability.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "common/text.h"

namespace luxpose {
namespace {

using Position = std::tuple<double, double, double>;

// The pooled standard deviation of `value` among samples that share a true position.
double PooledScatter(const std::vector<Sample>& samples, double (*value)(const Sample&)) {
  struct Sums {
    double n = 0, sum = 0, sq = 0;
  };
  std::map<Position, Sums> by_position;
  for (const Sample& s : samples) {
    Sums& g = by_position[{s.true_x_mm, s.true_y_mm, s.true_z_mm}];
    const double v = value(s);
    g.n += 1, g.sum += v, g.sq += v * v;
  }
  double ss = 0, dof = 0;
  for (const auto& [position, g] : by_position) {
    if (g.n < 2) continue;
    ss += std::max(0.0, g.sq - g.sum * g.sum / g.n);
    dof += g.n - 1;
  }
  return dof > 0 ? std::sqrt(ss / dof) : 0;
}

double Span(const std::vector<Sample>& samples, double (*value)(const Sample&)) {
  double lo = value(samples.front()), hi = lo;
  for (const Sample& s : samples)
    lo = std::min(lo, value(s)), hi = std::max(hi, value(s));
  return hi - lo;
}

std::string Mm(double v) { return ShowNumber(std::round(v * 100) / 100, 6) + " mm"; }

FeatureSupport Lateral(const std::vector<Sample>& samples, const char* name,
                       double (*truth)(const Sample&), double (*measured)(const Sample&),
                       const IdentifiabilityRule& rule) {
  FeatureSupport f{name, false, Span(samples, truth), PooledScatter(samples, measured),
                   ""};
  const double needed =
      std::max(rule.min_lateral_span_mm, rule.scatter_factor * f.scatter);
  f.identifiable = f.span >= needed;
  f.note = std::string(name) + (f.identifiable ? " used: " : " left out: ") +
           "the runs moved it " + Mm(f.span) +
           " (needed: " + Mm(rule.min_lateral_span_mm) + " and " +
           ShowNumber(rule.scatter_factor, 3) + "x its scatter of " + Mm(f.scatter) +
           " at one position)";
  return f;
}

}  // namespace

std::vector<FeatureSupport> JudgeFeatures(const std::vector<Sample>& samples,
                                          const IdentifiabilityRule& rule) {
  if (samples.empty()) return {};
  auto tx = [](const Sample& s) { return s.true_x_mm; };
  auto ty = [](const Sample& s) { return s.true_y_mm; };
  auto mx = [](const Sample& s) { return s.measured.x_mm; };
  auto my = [](const Sample& s) { return s.measured.y_mm; };
  auto tz = [](const Sample& s) { return s.true_z_mm; };
  auto mz = [](const Sample& s) { return s.measured.z_mm; };
  auto lux = [](const Sample& s) { return s.measured.lux; };
  FeatureSupport z{"z", true, Span(samples, tz), PooledScatter(samples, mz), ""};
  z.note = "z used: the runs moved it " + Mm(z.span);
  FeatureSupport l{"lux", false, Span(samples, lux), PooledScatter(samples, lux), ""};
  l.identifiable = l.span >= rule.min_lux_span;
  l.note = std::string(l.identifiable ? "lux used" : "lux left out") +
           ": the runs' light spans " + ShowNumber(std::round(l.span * 10) / 10, 6) +
           " lux (needed: " + ShowNumber(rule.min_lux_span, 6) + ")";
  return {Lateral(samples, "x", tx, mx, rule), Lateral(samples, "y", ty, my, rule), z, l};
}

FeatureSet Restrict(FeatureSet f, const std::vector<FeatureSupport>& support) {
  for (size_t j = 0; j < support.size() && j < kLinearFeatureCount; ++j) {
    if (support[j].identifiable) continue;
    f = f.Without(static_cast<int>(j));
    if (static_cast<int>(j) == FeatureSet::kLuxFeature) f = f.Without(5);  // lux·z
  }
  return f;
}

std::vector<FeatureSet> IdentifiableSets(const std::vector<FeatureSupport>& support) {
  std::vector<FeatureSet> out;
  for (const FeatureSet& f : FeatureSet::All()) {
    FeatureSet r = Restrict(f, support);
    if (std::find(out.begin(), out.end(), r) == out.end()) out.push_back(r);
  }
  return out;
}

}  // namespace luxpose
