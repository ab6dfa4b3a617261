// The candidates TrainModel weighs (model/candidates.h, model/shrinkage.h): served by
// held-out error, searched ranges, fallbacks and shrinkage on the bundled real run.
#include "model/candidates.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "common/status.h"
#include "model/correction.h"
#include "model/shrinkage.h"
#include "model/test_data.h"
#include "model/trainer.h"

namespace luxpose {
namespace {

using testdata::ActeckRun;
using testdata::Boundaries;
using testdata::ExpectPrinted;

// The default training on the bundled run: the per-range model overfits (10-16 stops
// per range), so the served candidate must be the one honest held-out error favours.
TEST(Candidates, ServedIsNoWorseHeldOutThanSimpleOrFixed) {
  TrainOptions o;
  o.light_ranges = *LightRanges::Make({165, 200});
  auto model = TrainModel(ActeckRun(), o);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  // simple, fixed, fixed-shrunk, auto: no fixed range is short here, so no fallback.
  ASSERT_EQ(model->methods.size(), 4u);
  std::printf("%-6s %-20s %-10s %9s %9s %9s\n", "method", "features", "boundaries",
              "in-sample", "held-out", "nested");
  for (const Candidate& c : model->candidates) {
    std::printf("%-6s %-20s %-10s %9.3f %9.3f %9.3f%s\n", MethodName(c.method),
                c.features.ToString().c_str(), FormatBoundaries(c.boundaries).c_str(),
                c.in_sample.mae_mm, c.holdout.mae_mm, c.nested.mae_mm,
                c.served ? " serves" : "");
  }
  double best = 1e9;
  for (const MethodSummary& m : model->methods) {
    std::printf("method %s nested %.3f\n", MethodName(m.method), m.nested.mae_mm);
    if (m.method != Method::kAuto) best = std::min(best, m.nested.mae_mm);
    EXPECT_EQ(m.nested.samples, 41u);
  }
  EXPECT_LE(model->holdout.nested.mae_mm, best);
  // The run never moved x or y: every candidate fits z and lux (with z², lux·z), and
  // the searched ranges have the lowest nested MAE of the methods.
  EXPECT_EQ(model->method, Method::kAuto);
  EXPECT_EQ(model->candidates.size(), 16u);
  for (const Candidate& c : model->candidates)
    EXPECT_FALSE(c.features.Uses(0) || c.features.Uses(1)) << c.features.ToString();
  // Simple and fixed choose nothing: nested is held-out.
  for (const Candidate& c : model->candidates) {
    if (c.method != Method::kAuto && c.method != Method::kFixedShrunk) {
      EXPECT_EQ(c.nested.mae_mm, c.holdout.mae_mm);
    }
  }
  // Forced, the published features give the published figures.
  TrainOptions published = o;
  published.features = FeatureSet();
  published.method = Method::kFixed;
  auto fixed = TrainModel(ActeckRun(), published);
  ASSERT_TRUE(fixed.ok());
  ExpectPrinted(fixed->candidates[0].in_sample.mae_mm, "2.225");
  ExpectPrinted(fixed->candidates[0].holdout.mae_mm, "4.027");
  // The searched boundaries are optimistic held out, and nested says by how much.
  for (const Candidate& c : model->candidates) {
    if (c.method == Method::kAuto && c.features == FeatureSet()) {
      EXPECT_LT(c.holdout.mae_mm, 3.302);
      EXPECT_GT(c.nested.mae_mm, c.holdout.mae_mm);
    }
  }
  // Exactly one candidate serves, and the top-level in-sample figure is its own.
  int served = 0;
  for (const Candidate& c : model->candidates) {
    if (!c.served) continue;
    ++served;
    EXPECT_EQ(c.in_sample.mae_mm, model->ranged.mae_mm);
  }
  EXPECT_EQ(served, 1);
}

TEST(Candidates, SearchIsDeterministic) {
  TrainOptions o;
  o.light_ranges = *LightRanges::Make({165, 200});
  auto a = TrainModel(ActeckRun(), o);
  auto b = TrainModel(ActeckRun(), o);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->candidates.size(), b->candidates.size());
  for (size_t i = 0; i < a->candidates.size(); ++i) {
    EXPECT_EQ(a->candidates[i].boundaries, b->candidates[i].boundaries);
    EXPECT_EQ(a->candidates[i].nested.mae_mm, b->candidates[i].nested.mae_mm);
  }
  EXPECT_EQ(a->interval.abs_residuals, b->interval.abs_residuals);
}

// The search's closed-form held-out errors equal refitting without each stop.
TEST(Candidates, SearchedPartitionHeldOutMatchesTheReportedFigure) {
  auto samples = ActeckRun();
  TrainOptions o;
  o.method = Method::kAuto;
  o.features = FeatureSet();
  o.parsimony_margin = 0;  // the lowest held-out MAE, however many ranges
  auto model = TrainModel(samples, o);
  ASSERT_TRUE(model.ok());
  ASSERT_EQ(model->candidates.size(), 1u);
  const Candidate& c = model->candidates[0];
  // The data's own figure: the best two-split is 97 / 204.5 lux, held-out 2.84 mm.
  EXPECT_EQ(c.boundaries, (std::vector<double>{97, 204.5}));
  EXPECT_NEAR(c.holdout.mae_mm, 2.84, 0.005);
}

// A method that cannot be judged on every stop says so: the stops it was judged on,
// and the range that could not be refitted without a stop, with its samples.
TEST(Candidates, AMethodJudgedOnFewerStopsSaysWhy) {
  TrainOptions o;
  o.light_ranges = *LightRanges::Make({165, 200});
  o.min_samples_per_range = 10;  // the [165, 200) range has exactly 10 stops
  auto model = TrainModel(ActeckRun(), o);
  ASSERT_TRUE(model.ok());
  const MethodSummary* fixed = nullptr;
  for (const MethodSummary& m : model->methods) {
    std::printf("%-6s judged on %zu stops%s%s\n", MethodName(m.method), m.stops,
                m.not_compared.empty() ? "" : ": ", m.not_compared.c_str());
    if (m.method == Method::kFixed) fixed = &m;
    if (m.method == Method::kSimple) {
      EXPECT_EQ(m.stops, 41u);
    }
  }
  ASSERT_NE(fixed, nullptr);
  EXPECT_EQ(fixed->stops, 31u);
  EXPECT_NE(fixed->not_compared.find("judged on 31 of the 41 stops"), std::string::npos)
      << fixed->not_compared;
  EXPECT_NE(fixed->not_compared.find("light range 1 [165, 200) lux keeps 9 samples (at "
                                     "least 10 needed)"),
            std::string::npos)
      << fixed->not_compared;
  EXPECT_NE(model->method, Method::kFixed);
  for (const Candidate& c : model->candidates) EXPECT_LE(c.stops, 41u);
  // Its fallback variant is judged on every stop, so it is compared.
  const MethodSummary* fallback = nullptr;
  for (const MethodSummary& m : model->methods)
    if (m.method == Method::kFixedFallback) fallback = &m;
  ASSERT_NE(fallback, nullptr);
  EXPECT_EQ(fallback->stops, 41u);
  EXPECT_TRUE(fallback->not_compared.empty()) << fallback->not_compared;
  EXPECT_TRUE(std::isfinite(fallback->nested.mae_mm));
  // So is the shrunk one: a range too short to fit is shrunk all the way.
  const MethodSummary* shrunk = nullptr;
  for (const MethodSummary& m : model->methods)
    if (m.method == Method::kFixedShrunk) shrunk = &m;
  ASSERT_NE(shrunk, nullptr);
  EXPECT_EQ(shrunk->stops, 41u);
  EXPECT_TRUE(shrunk->not_compared.empty()) << shrunk->not_compared;
}

// A range with too few samples is served by the one-range fit of the same features,
// and the served model says so; without the fallback it is refused.
TEST(Candidates, AShortRangeFallsBackToTheOneRangeFit) {
  TrainOptions o = Boundaries({165, 200});
  o.min_samples_per_range = 11;  // [165, 200) has 10
  o.method = Method::kFixedFallback;
  const std::vector<Sample> samples = ActeckRun();
  auto model = TrainModel(samples, o);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_EQ(model->method, Method::kFixedFallback);
  ASSERT_EQ(model->ranges.size(), 3u);
  EXPECT_FALSE(model->ranges[0].fallback);
  EXPECT_TRUE(model->ranges[1].fallback);
  EXPECT_NE(model->ranges[1].skipped_reason.find("10"), std::string::npos)
      << model->ranges[1].skipped_reason;
  // The fallback is the published simple regression (one range, the same features).
  EXPECT_NEAR(model->ranges[1].fit->coef.z, model->simple.coef.z, 1e-9);
  EXPECT_NEAR(model->ranges[1].fit->coef.intercept, model->simple.coef.intercept, 1e-9);
  EXPECT_EQ(model->holdout.nested.samples, 41u);
  auto c = Correct(*model, {-13, 38, 560, 180}, false);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->range, 1);

  o.method = Method::kFixed;
  auto fixed = TrainModel(samples, o);
  ASSERT_TRUE(fixed.ok());
  EXPECT_FALSE(fixed->ranges[1].fit.has_value());
  EXPECT_EQ(Correct(*fixed, {-13, 38, 560, 180}, false).status().code(),
            Code::kFailedPrecondition);
  EXPECT_LT(fixed->holdout.nested.samples, 41u);
}

// Shrinkage toward the one-range fit: no strength is plain least squares, a huge one
// the one-range slopes; in between the held-out error of the published ranges falls.
TEST(Candidates, ShrunkRangesBorrowFromTheOneRangeFit) {
  const std::vector<Sample> samples = ActeckRun();
  Moments all, range;
  const Moments::Vector origin = Moments::Origin(samples.front());
  for (const Sample& s : samples) {
    all.Add(Moments::Row(s, origin));
    if (s.measured.lux >= 165 && s.measured.lux < 200) range.Add(Moments::Row(s, origin));
  }
  Coefficients whole, plain, none, huge;
  ASSERT_TRUE(SolveMomentsFast(all, origin, 5, FeatureSet(), Target::kZ, &whole));
  ASSERT_TRUE(SolveMomentsFast(range, origin, 5, FeatureSet(), Target::kZ, &plain));
  ASSERT_TRUE(
      SolveShrunk(range, all, origin, 5, FeatureSet(), Target::kZ, whole, 0, &none));
  ASSERT_TRUE(
      SolveShrunk(range, all, origin, 5, FeatureSet(), Target::kZ, whole, 1e9, &huge));
  for (int f = 0; f < 4; ++f) {
    EXPECT_NEAR(none[f], plain[f], 1e-6 * (1 + std::abs(plain[f]))) << f;
    EXPECT_NEAR(huge[f], whole[f], 1e-5 * (1 + std::abs(whole[f]))) << f;
  }
  EXPECT_NEAR(none.intercept, plain.intercept, 1e-4);

  TrainOptions o = Boundaries({165, 200});
  o.method = Method::kFixedShrunk;
  auto shrunk = TrainModel(samples, o);
  auto fixed = TrainModel(samples, Boundaries({165, 200}));
  ASSERT_TRUE(shrunk.ok() && fixed.ok());
  const Candidate& c = shrunk->candidates.front();
  std::printf(
      "fixed-shrunk strength %g: held-out %.3f mm, nested %.3f mm; fixed %.3f mm; "
      "simple %.3f mm\n",
      c.shrink, c.holdout.mae_mm, c.nested.mae_mm, fixed->holdout.nested.mae_mm,
      fixed->holdout.simple.mae_mm);
  EXPECT_GT(c.shrink, 0);
  EXPECT_LT(c.holdout.mae_mm, fixed->holdout.nested.mae_mm);
  EXPECT_EQ(c.stops, 41u);
  EXPECT_TRUE(std::isfinite(c.nested.mae_mm));
  EXPECT_EQ(shrunk->method, Method::kFixedShrunk);
  auto again = TrainModel(samples, o);
  EXPECT_EQ(again->ranges[1].fit->coef.z, shrunk->ranges[1].fit->coef.z);
}

}  // namespace
}  // namespace luxpose
