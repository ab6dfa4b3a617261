// Prediction intervals (model/interval.h): coverage by group, against the confidence,
// widths that follow the error, and the constant scale as the fallback.
#include "model/interval.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <vector>

#include "model/correction.h"
#include "model/test_data.h"
#include "model/trainer.h"

namespace luxpose {
namespace {

using testdata::ActeckRun;
using testdata::Boundaries;

// Coverage within each depth third and light range: the groups partition the held-out
// samples, and their coverages average to the overall one.
TEST(Intervals, CoverageIsReportedByDepthThirdAndByLightRange) {
  TrainOptions o;
  o.light_ranges = *LightRanges::Make({165, 200});
  auto model = TrainModel(ActeckRun(), o);
  ASSERT_TRUE(model.ok());
  const IntervalCalibration& ic = model->interval;
  for (const auto* groups : {&ic.by_depth, &ic.by_range}) {
    size_t count = 0;
    double covered = 0;
    for (const CoverageGroup& g : *groups) {
      count += g.count;
      covered += g.coverage * g.count;
      std::printf("%-24s %2zu samples, coverage %5.1f%%, mean half-width %.2f mm\n",
                  g.label.c_str(), g.count, 100 * g.coverage, g.mean_half_width_mm);
    }
    EXPECT_EQ(count, ic.count);
    EXPECT_NEAR(covered / count, ic.coverage, 1e-9);
  }
  ASSERT_EQ(ic.by_depth.size(), 3u);
  EXPECT_EQ(ic.by_depth[0].label.rfind("near [", 0), 0u);
  EXPECT_LT(ic.by_depth[0].lo, ic.by_depth[2].hi);
  EXPECT_EQ(ic.by_depth[0].hi, ic.by_depth[1].lo);
  // Searched ranges serve on this run: coverage by those.
  ASSERT_EQ(ic.by_range.size(), model->light_ranges.count());
  EXPECT_EQ(ic.by_range[1].lo, model->light_ranges.lo(1));
  EXPECT_TRUE(std::isinf(ic.by_range.back().hi));
}

// Split-conformal intervals from the held-out residuals cover what they claim, where
// the classical OLS t-interval of the per-range fits does not.
TEST(Intervals, HeldOutCoverageIsNearTheConfidence) {
  TrainOptions o;
  o.light_ranges = *LightRanges::Make({165, 200});
  auto model = TrainModel(ActeckRun(), o);
  ASSERT_TRUE(model.ok());
  const double sd = std::sqrt(0.95 * 0.05 / 41);
  EXPECT_NEAR(model->interval.coverage, 0.95, 2 * sd);
  EXPECT_EQ(model->interval.count, 41u);
  EXPECT_EQ(model->interval.confidence, 0.95);
  double q95 = IntervalHalfWidth(model->interval, 0.95);
  double q80 = IntervalHalfWidth(model->interval, 0.80);
  EXPECT_GT(q95, q80);
  EXPECT_TRUE(std::isinf(IntervalHalfWidth(model->interval, 0.99)));
  EXPECT_EQ(ResidualsNeeded(0.99), 99u);
  EXPECT_EQ(ResidualsNeeded(0.95), 19u);
  auto c = Correct(*model, {-13, 38, 600, 180}, false);
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE(c->has_interval);
  EXPECT_NEAR(c->z_hi_mm - c->z_mm, HalfWidthAt(model->interval, 0.95, c->z_mm, 180),
              1e-9);
  EXPECT_FALSE(Correct(*model, {-13, 38, 600, 180}, false, 0.99)->has_interval);

  // The classical t-interval of the fixed per-range model, judged on held-out stops.
  auto samples = ActeckRun();
  auto fixed = TrainModel(samples, Boundaries({165, 200}));
  ASSERT_TRUE(fixed.ok());
  size_t covered = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    std::vector<Sample> rest = samples;
    rest.erase(rest.begin() + static_cast<long>(i));
    auto m = TrainModel(rest, Boundaries({165, 200}));
    ASSERT_TRUE(m.ok());
    int r = m->light_ranges.RangeOf(samples[i].measured.lux);
    const LinearFit& fit = *m->ranges[r].fit;
    double dof = static_cast<double>(fit.figures.samples) - 5;
    double s = fit.figures.rmse_mm * std::sqrt(fit.figures.samples / dof);
    // t(0.975) for 5..11 degrees of freedom, from the table.
    const double t_table[] = {2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201};
    double t = t_table[std::min<size_t>(6, static_cast<size_t>(dof) - 5)];
    // Without the leverage term: the interval a naive service would serve.
    covered +=
        std::abs(fit.coef.Apply(samples[i].measured) - samples[i].true_z_mm) <= t * s;
  }
  double t_coverage = static_cast<double>(covered) / samples.size();
  std::printf("held-out coverage at 95%%: conformal %.3f, OLS t-interval %.3f\n",
              model->interval.coverage, t_coverage);
  EXPECT_LT(t_coverage, model->interval.coverage);
}

// The interval follows the error: on the bundled run the held-out errors grow with
// depth, so a scaled interval serves, half as wide or less on the nearer half than the
// constant one, still covering within binomial noise overall and in every third.
TEST(Intervals, AdaptiveWidthFollowsTheErrorWithDepth) {
  TrainOptions o;
  o.light_ranges = *LightRanges::Make({165, 200});
  o.features = FeatureSet();  // the published four, whose error grows with depth here
  const std::vector<Sample> samples = ActeckRun();
  auto model = TrainModel(samples, o);
  ASSERT_TRUE(model.ok());
  const IntervalCalibration& ic = model->interval;
  ASSERT_EQ(ic.scale_candidates.size(), std::size(kScaleKinds));
  const ScaleCandidate& constant = ic.scale_candidates[0];
  EXPECT_EQ(constant.kind, ScaleKind::kConstant);
  for (const ScaleCandidate& c : ic.scale_candidates) {
    std::printf(
        "scale %-8s coverage %5.1f%% mean half-width %6.2f mm, near %6.2f far "
        "%6.2f, interval score %6.2f mm%s%s\n",
        ScaleKindName(c.kind), 100 * c.coverage, c.mean_half_width_mm,
        c.by_depth[0].mean_half_width_mm, c.by_depth[2].mean_half_width_mm,
        c.mean_interval_score_mm, c.valid ? " valid" : "", c.chosen ? " chosen" : "");
  }
  EXPECT_NE(ic.scale.kind, ScaleKind::kConstant);
  EXPECT_GE(ic.coverage, ic.required_coverage);
  EXPECT_EQ(ic.stops, 41u);
  for (const CoverageGroup& g : ic.by_depth) EXPECT_GE(g.coverage, 0.8) << g.label;

  // At predict time, the nearer half of the rail against the constant width.
  std::vector<double> z;
  for (const Sample& s : samples) z.push_back(s.true_z_mm);
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  const double median = z[z.size() / 2];
  const double constant_half = constant.mean_half_width_mm;
  double near = 0, far = 0;
  size_t n_near = 0, n_far = 0;
  for (const Sample& s : samples) {
    auto c = Correct(*model, s.measured, true);
    ASSERT_TRUE(c.ok());
    ASSERT_TRUE(c->has_interval);
    EXPECT_GT(c->z_sd_mm, 0);
    EXPECT_LT(c->z_sd_mm, c->z_hi_mm - c->z_mm);
    (s.true_z_mm < median ? near : far) += c->z_hi_mm - c->z_mm;
    ++(s.true_z_mm < median ? n_near : n_far);
  }
  std::printf("half-width nearer half %.2f mm, farther half %.2f mm; constant %.2f mm\n",
              near / n_near, far / n_far, constant_half);
  EXPECT_LE(near / n_near, 0.5 * constant_half);
  EXPECT_GT(far / n_far, near / n_near);
}

// Too few residuals, or a scale that cannot cover: the constant scale serves.
TEST(Intervals, ConstantScaleServesWhenNoOtherIsValid) {
  std::vector<Sample> samples = ActeckRun();
  std::vector<double> pred;
  for (size_t i = 0; i < samples.size(); ++i) {
    // Errors that do not follow depth or light: alternating 1 and 9 mm.
    pred.push_back(samples[i].true_z_mm + (i % 2 ? 9 : 1));
  }
  const FoldAssignment split = AssignFolds(samples, 200, 20000, 10);  // one a stop
  ASSERT_EQ(split.folds, static_cast<int>(samples.size()));
  IntervalCalibration ic = Calibrate({samples, pred, pred, split}, 0.95);
  EXPECT_EQ(ic.scale.kind, ScaleKind::kConstant);
  EXPECT_TRUE(ic.scale_candidates[0].chosen);
  EXPECT_DOUBLE_EQ(IntervalHalfWidth(ic, 0.95), 9);
  EXPECT_DOUBLE_EQ(StandardDeviationAt(ic, 500, 100), std::sqrt((81.0 * 20 + 21) / 41));
}

}  // namespace
}  // namespace luxpose
