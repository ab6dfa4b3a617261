// Model math against the published figures of the bundled real run, and the edge cases
// of fitting and correction.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "formats/run_csv.h"
#include "common/text.h"
#include "model/correction.h"
#include "model/extrinsics.h"
#include "model/paired_comparison.h"
#include "model/retrain.h"
#include "model/shrinkage.h"
#include "model/test_data.h"
#include "model/trainer.h"
#include "model/verification.h"

namespace luxpose {
namespace {

using testdata::ActeckRun;
using testdata::Boundaries;

// Asserts `actual` rounds to `printed`, to the number of decimals printed; with
// `last_digit_units`, within that many units of the last printed digit instead.
void ExpectPrinted(double actual, const std::string& printed,
                   double last_digit_units = 0.5) {
  size_t dot = printed.find('.');
  int decimals =
      dot == std::string::npos ? 0 : static_cast<int>(printed.size() - dot - 1);
  EXPECT_NEAR(actual, std::stod(printed),
              last_digit_units * std::pow(10.0, -decimals) + 1e-12)
      << "printed " << printed;
}

// Two published coefficients are off in their last digit: the exact least-squares
// solution (checked independently with normal equations in long double) is
// b0 = -3.55498 for range #2 (published -3.56) and b1 = 1.30116 for the half-data
// range #1 (published 1.303). Every other figure matches to the printed precision.
constexpr double kPublishedRoundingSlack = 2.0;

void ExpectCoefficients(const Coefficients& c, const std::string& b0,
                        const std::string& bx, const std::string& by,
                        const std::string& bz, const std::string& blux) {
  ExpectPrinted(c.intercept, b0);
  ExpectPrinted(c.x, bx);
  ExpectPrinted(c.y, by);
  ExpectPrinted(c.z, bz);
  ExpectPrinted(c.lux, blux);
}

// The published method: these boundaries, the linear features.
TEST(TrainModel, ReproducesPublishedSimpleRegression) {
  auto model = TrainModel(ActeckRun(), Boundaries({165, 200}));
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  ExpectCoefficients(model->simple.coef, "22.010", "0.1169", "-0.3371", "0.76148",
                     "-0.02785");
  ExpectPrinted(model->simple.figures.r2, "0.9989");
  ExpectPrinted(model->simple.figures.mae_mm, "2.728");
}

TEST(TrainModel, ReproducesPublishedPerRangeModels) {
  auto model = TrainModel(ActeckRun(), Boundaries({165, 200}));
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  ASSERT_EQ(model->ranges.size(), 3u);
  EXPECT_EQ(model->ranges[0].samples, 15u);
  EXPECT_EQ(model->ranges[1].samples, 10u);
  EXPECT_EQ(model->ranges[2].samples, 16u);
  for (const auto& r : model->ranges) ASSERT_TRUE(r.fit) << r.skipped_reason;
  ExpectCoefficients(model->ranges[0].fit->coef, "28.77", "-0.2211", "-0.4591", "0.74884",
                     "0.03541");
  ExpectPrinted(model->ranges[1].fit->coef.intercept, "-3.56", kPublishedRoundingSlack);
  ExpectPrinted(model->ranges[1].fit->coef.intercept, "-3.555");
  ExpectPrinted(model->ranges[1].fit->coef.x, "-1.556");
  ExpectPrinted(model->ranges[1].fit->coef.y, "-2.016");
  ExpectPrinted(model->ranges[1].fit->coef.z, "0.8325");
  ExpectPrinted(model->ranges[1].fit->coef.lux, "0.1002");
  ExpectCoefficients(model->ranges[2].fit->coef, "189.02", "8.460", "-2.511", "0.75508",
                     "-0.04121");
  ExpectPrinted(model->raw.mae_mm, "133.385");
  ExpectPrinted(model->ranged.mae_mm, "2.225");
  ExpectPrinted(model->ranged.reduction_pct, "98.33");
  EXPECT_EQ(model->ranged.samples, 41u);
}

TEST(TrainModel, HeldOutFiguresByLeavingOneStopOut) {
  auto model = TrainModel(ActeckRun(), Boundaries({165, 200}));
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_EQ(model->holdout.scheme, "leave-one-stop-out");
  EXPECT_EQ(model->holdout.folds, 41);
  ExpectPrinted(model->holdout.simple.mae_mm, "3.302");
  ExpectPrinted(model->holdout.ranged.mae_mm, "4.027");
  ExpectPrinted(model->holdout.raw.mae_mm, "133.385");
}

TEST(TrainModel, HalfDataRefusesUnderdeterminedRange) {
  auto all = ActeckRun();
  std::vector<Sample> half;
  for (size_t i = 0; i < all.size(); i += 2) half.push_back(all[i]);
  ASSERT_EQ(half.size(), 21u);
  auto model = TrainModel(half, Boundaries({165, 200}));
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  ExpectCoefficients(model->simple.coef, "37.07", "1.0691", "0.0262", "0.73752",
                     "-0.04349");
  ASSERT_TRUE(model->ranges[0].fit);
  EXPECT_EQ(model->ranges[0].samples, 8u);
  ExpectPrinted(model->ranges[0].fit->coef.intercept, "61.47");
  ExpectPrinted(model->ranges[0].fit->coef.x, "1.303", kPublishedRoundingSlack);
  ExpectPrinted(model->ranges[0].fit->coef.x, "1.3012");
  ExpectPrinted(model->ranges[0].fit->coef.y, "0.078");
  ExpectPrinted(model->ranges[0].fit->coef.z, "0.6983");
  ExpectPrinted(model->ranges[0].fit->coef.lux, "0.04107");
  EXPECT_FALSE(model->ranges[1].fit);
  EXPECT_EQ(model->ranges[1].samples, 4u);
  EXPECT_NE(model->ranges[1].skipped_reason.find("too few samples: 4"), std::string::npos)
      << model->ranges[1].skipped_reason;
  ASSERT_TRUE(model->ranges[2].fit);
  EXPECT_EQ(model->ranges[2].samples, 9u);
  ExpectCoefficients(model->ranges[2].fit->coef, "228.8", "8.639", "-4.888", "0.84677",
                     "-0.08781");
  EXPECT_EQ(model->ranged.samples, 17u);
}

// A rail that moves only in z: measured x = y = 0 everywhere.
std::vector<Sample> ZOnlyRail(size_t n, double lux_base) {
  std::vector<Sample> out;
  for (size_t i = 0; i < n; ++i) {
    Sample s;
    s.true_z_mm = 250 + 10.0 * i;
    double lux = lux_base + 7.0 * ((i * 5) % 11);
    s.measured = {0, 0, 1.3 * s.true_z_mm + 0.05 * lux + 0.5 * std::sin(i), lux};
    out.push_back(s);
  }
  return out;
}

TEST(FitLinear, DropsConstantFeatures) {
  auto samples = ZOnlyRail(20, 50);
  std::vector<size_t> rows(samples.size());
  for (size_t i = 0; i < rows.size(); ++i) rows[i] = i;
  auto fit = FitLinear(samples, rows, 8);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  EXPECT_EQ(fit->dropped_features, (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(fit->coef.x, 0.0);
  EXPECT_EQ(fit->coef.y, 0.0);
  EXPECT_NEAR(fit->coef.z, 1 / 1.3, 0.01);
  EXPECT_LT(fit->figures.mae_mm, 1.0);
}

TEST(FitLinear, TooFewSamplesIsRefusedWithReason) {
  auto samples = ZOnlyRail(5, 50);
  std::vector<size_t> rows = {0, 1, 2, 3, 4};
  auto fit = FitLinear(samples, rows, 8);
  ASSERT_FALSE(fit.ok());
  EXPECT_EQ(fit.status().code(), Code::kFailedPrecondition);
  EXPECT_EQ(fit.status().message(), "too few samples: 5, needs at least 8");
}

TEST(FitLinear, CollinearFeaturesAreRankDeficient) {
  auto samples = ZOnlyRail(20, 50);
  // lux moves exactly with z: the two columns carry one direction.
  for (auto& s : samples) s.measured.lux = 0.2 * s.measured.z_mm + 3;
  std::vector<size_t> rows(samples.size());
  for (size_t i = 0; i < rows.size(); ++i) rows[i] = i;
  auto fit = FitLinear(samples, rows, 8);
  ASSERT_FALSE(fit.ok());
  EXPECT_EQ(fit.status().code(), Code::kFailedPrecondition);
  EXPECT_NE(fit.status().message().find("rank-deficient"), std::string::npos);
}

TEST(TrainModel, SkipsRangesAndFailsOnlyWhenNoneFits) {
  auto samples = ZOnlyRail(20, 50);  // lux 50..120
  auto model = TrainModel(samples, Boundaries({300}));
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_TRUE(model->ranges[0].fit);
  EXPECT_FALSE(model->ranges[1].fit);
  EXPECT_EQ(model->ranges[1].samples, 0u);

  TrainOptions tiny = Boundaries({60, 80, 100});
  auto none = TrainModel(ZOnlyRail(9, 50), tiny);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.status().code(), Code::kFailedPrecondition);
  EXPECT_NE(none.status().message().find("no light range could be fitted"),
            std::string::npos);
}

TEST(TrainModel, RejectsMinimumBelowFloor) {
  TrainOptions o;
  o.min_samples_per_range = 5;
  auto model = TrainModel(ActeckRun(), o);
  ASSERT_FALSE(model.ok());
  EXPECT_EQ(model.status().code(), Code::kInvalidArgument);
}

class CorrectTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto m = TrainModel(ActeckRun(), Boundaries({165, 200}));
    ASSERT_TRUE(m.ok());
    model_ = *m;
  }
  ModelVersion model_;
};

TEST_F(CorrectTest, AppliesTheRangeModel) {
  Sample first = ActeckRun()[0];  // lux 250, range #3
  auto c = Correct(model_, first.measured, false);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->range, 2);
  EXPECT_DOUBLE_EQ(c->z_mm, model_.ranges[2].fit->coef.Apply(first.measured));
  EXPECT_NEAR(c->z_mm, first.true_z_mm, 10);
  EXPECT_EQ(c->x_mm, first.measured.x_mm);
  EXPECT_FALSE(c->extrapolated);
}

TEST_F(CorrectTest, RejectsNonFiniteAndNegativeLux) {
  Measurement m{-10, 30, 500, 0};
  for (double lux : {std::nan(""), std::numeric_limits<double>::infinity(), -1.0}) {
    m.lux = lux;
    auto c = Correct(model_, m, true);
    ASSERT_FALSE(c.ok());
    EXPECT_EQ(c.status().code(), Code::kInvalidArgument);
    EXPECT_NE(c.status().message().find("lux"), std::string::npos);
  }
  m.lux = 100;
  m.z_mm = -5;
  EXPECT_EQ(Correct(model_, m, true).status().code(), Code::kInvalidArgument);
}

TEST_F(CorrectTest, RefusesExtrapolationUnlessAllowed) {
  Measurement far{-10, 30, 1500, 230};  // z far beyond range #3's trained span
  auto refused = Correct(model_, far, false);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), Code::kOutOfRange);
  // The span it answers: trained, widened where its edges held.
  const RangeModel& r = model_.ranges[2];
  EXPECT_LE(r.AnswersZFrom(), r.fit->span.z_min_mm);
  EXPECT_GE(r.AnswersZTo(), r.fit->span.z_max_mm);
  EXPECT_NE(
      refused.status().message().find("measured z " + ShowNumber(r.AnswersZFrom(), 5) +
                                      ".." + ShowNumber(r.AnswersZTo(), 5) + " mm"),
      std::string::npos)
      << refused.status().message();
  auto allowed = Correct(model_, far, true);
  ASSERT_TRUE(allowed.ok());
  EXPECT_TRUE(allowed->extrapolated);
  EXPECT_DOUBLE_EQ(allowed->z_mm, model_.ranges[2].fit->coef.Apply(far));
}

TEST_F(CorrectTest, SkippedRangeIsAFailedPrecondition) {
  auto all = ActeckRun();
  std::vector<Sample> half;
  for (size_t i = 0; i < all.size(); i += 2) half.push_back(all[i]);
  auto m = TrainModel(half, Boundaries({165, 200}));
  ASSERT_TRUE(m.ok());
  auto c = Correct(*m, {-13, 38, 600, 180}, true);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), Code::kFailedPrecondition);
  EXPECT_NE(c.status().message().find("range 1 [165, 200) lux"), std::string::npos)
      << c.status().message();
}

TEST(LightRanges, ValidatesBoundaries) {
  EXPECT_FALSE(LightRanges::Make({200, 100}).ok());
  EXPECT_FALSE(LightRanges::Make({0}).ok());
  EXPECT_FALSE(LightRanges::Make({std::nan("")}).ok());
  auto r = LightRanges::Make({165, 200});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->RangeOf(164.9), 0);
  EXPECT_EQ(r->RangeOf(165), 1);
  EXPECT_EQ(r->RangeOf(200), 2);
  EXPECT_EQ(FormatBoundaries(r->boundaries()), "165,200");
  EXPECT_EQ(*ParseBoundaries("165,200"), (std::vector<double>{165, 200}));
  EXPECT_FALSE(ParseBoundaries("165,abc").ok());
}

TEST(RunCsv, ReportsLineAndColumnOfAMalformedCell) {
  auto r = ParseRunCsv(
      "lux,true_z_mm,true_x_mm,true_y_mm,measured_x_mm,measured_y_mm,measured_z_mm\n"
      "100,250,0,0,1,2,300\n"
      "100,260,0,0,1,x2,310\n");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), "line 3, column 'measured_y_mm': 'x2' is not a number");
  auto missing = ParseRunCsv("lux,true_z_mm\n1,2\n");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("'true_x_mm' is missing"), std::string::npos);
}

TEST(RunCsv, AcceptsWindowsLineEndingsAndByteOrderMark) {
  auto r = ParseRunCsv(
      "\xEF\xBB\xBFtrue_x_mm,true_y_mm,true_z_mm,measured_x_mm,measured_y_mm,measured_z_"
      "mm,"
      "lux\r\n"
      "0,0,250,-13.2,23.5,322.7,250\r\n"
      "\r\n"
      "0,0,260,-13.1,24.1,334.8,232\r\n");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ((*r)[1].measured.lux, 232);
}

TEST(RunCsv, ColumnsInAnyOrderWithOptionalStop) {
  auto r = ParseRunCsv(
      "stop,lux,true_z_mm,true_x_mm,true_y_mm,measured_x_mm,measured_y_mm,measured_z_mm\n"
      "7,100,250,0,0,1,2,300\n");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), 1u);
  EXPECT_EQ((*r)[0].stop, 7);
  EXPECT_EQ((*r)[0].measured.lux, 100);
  EXPECT_EQ((*r)[0].measured.z_mm, 300);
  EXPECT_EQ((*r)[0].true_z_mm, 250);
}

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

// Too few residuals, or a scale that cannot cover: the constant scale serves.
TEST(Intervals, ConstantScaleServesWhenNoOtherIsValid) {
  std::vector<Sample> samples = ActeckRun();
  std::vector<double> pred, fold;
  std::vector<int> folds;
  for (size_t i = 0; i < samples.size(); ++i) {
    // Errors that do not follow depth or light: alternating 1 and 9 mm.
    pred.push_back(samples[i].true_z_mm + (i % 2 ? 9 : 1));
    folds.push_back(static_cast<int>(i));
  }
  IntervalCalibration ic =
      Calibrate({samples, pred, pred, folds, static_cast<int>(samples.size())}, 0.95);
  EXPECT_EQ(ic.scale.kind, ScaleKind::kConstant);
  EXPECT_TRUE(ic.scale_candidates[0].chosen);
  EXPECT_DOUBLE_EQ(IntervalHalfWidth(ic, 0.95), 9);
  EXPECT_DOUBLE_EQ(StandardDeviationAt(ic, 500, 100), std::sqrt((81.0 * 20 + 21) / 41));
}

// A run that moves the marker along x gets x corrected; one that does not passes x
// through and says so.
TEST(Lateral, XIsCorrectedOnlyWhenTheRunsMoveIt) {
  std::vector<Sample> samples;
  for (int i = 0; i < 40; ++i) {
    Sample s;
    s.true_x_mm = -100 + 5.0 * i;
    s.true_z_mm = 300 + 10.0 * ((i * 7) % 40);
    double lux = 60 + 4.0 * ((i * 3) % 40);
    // The tracker overreads x by 8% plus an offset growing with distance.
    s.measured = {1.08 * s.true_x_mm + 0.01 * s.true_z_mm + 0.2 * std::sin(i), 0,
                  1.2 * s.true_z_mm + 0.1 * lux + 0.5 * std::cos(i), lux};
    samples.push_back(s);
  }
  TrainOptions o;
  o.light_ranges = LightRanges();
  auto model = TrainModel(samples, o);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_TRUE(model->lateral_x.corrected) << model->lateral_x.note;
  EXPECT_FALSE(model->lateral_y.corrected);
  EXPECT_NE(model->lateral_y.note.find("passes through"), std::string::npos);
  EXPECT_LT(model->lateral_x.holdout.mae_mm, 0.5);
  EXPECT_GT(model->lateral_x.holdout.reduction_pct, 90);
  auto c = Correct(*model, samples[10].measured, false);
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE(c->x_corrected);
  EXPECT_FALSE(c->y_corrected);
  EXPECT_NEAR(c->x_mm, samples[10].true_x_mm, 1.0);
  EXPECT_EQ(c->y_mm, samples[10].measured.y_mm);
  // x gets its own interval, calibrated on its held-out residuals; y none.
  EXPECT_EQ(model->lateral_x.interval.count, 40u);
  EXPECT_GE(model->lateral_x.interval.coverage,
            model->lateral_x.interval.required_coverage);
  EXPECT_TRUE(c->has_x_interval);
  EXPECT_FALSE(c->has_y_interval);
  EXPECT_LT(c->x_lo_mm, c->x_mm);
  EXPECT_GT(c->x_hi_mm, c->x_mm);
  EXPECT_GT(c->x_sd_mm, 0);
  EXPECT_LT(c->x_hi_mm - c->x_lo_mm, 4.0);  // x held out to well under 0.5 mm MAE
  EXPECT_LE(samples[10].true_x_mm, c->x_hi_mm + 1.0);
}

// z² earns its place where the tracker's error grows with the square of the distance.
TEST(Features, SquareOfDistanceIsChosenWhenTheErrorIsQuadratic) {
  std::vector<Sample> samples;
  for (int i = 0; i < 60; ++i) {
    Sample s;
    s.true_z_mm = 250 + 10.0 * i;
    double lux = 50 + 3.0 * ((i * 7) % 60);
    s.measured = {0.3 * std::sin(i), 0.3 * std::cos(i),
                  s.true_z_mm + 4e-4 * s.true_z_mm * s.true_z_mm + 0.3 * std::sin(3 * i),
                  lux};
    samples.push_back(s);
  }
  TrainOptions o;
  o.light_ranges = LightRanges();
  o.method = Method::kSimple;
  auto model = TrainModel(samples, o);
  ASSERT_TRUE(model.ok());
  EXPECT_TRUE(model->features.Uses(4)) << model->features.ToString();
  EXPECT_LT(model->holdout.ranged.mae_mm, 0.5 * model->holdout.simple.mae_mm);
  EXPECT_EQ(FeatureSet::Parse("x,y,z")->ToString(), "x,y,z");  // lux left out
  EXPECT_FALSE(FeatureSet::Parse("x,y,lux").ok());             // never without z
  EXPECT_FALSE(FeatureSet::Parse("z,z").ok());
  EXPECT_FALSE(FeatureSet::Parse("x,y,z,lux,w").ok());
  EXPECT_EQ(FeatureSet::Parse("x,y,z,lux,lux_z")->ToString(), "x,y,z,lux,lux_z");
}

void ExpectSameFits(const ModelVersion& a, const ModelVersion& b) {
  EXPECT_EQ(a.method, b.method);
  EXPECT_EQ(a.features, b.features);
  EXPECT_EQ(a.light_ranges.boundaries(), b.light_ranges.boundaries());
  ASSERT_EQ(a.ranges.size(), b.ranges.size());
  for (size_t k = 0; k < a.ranges.size(); ++k) {
    ASSERT_EQ(a.ranges[k].fit.has_value(), b.ranges[k].fit.has_value());
    if (!a.ranges[k].fit) continue;
    const Coefficients& x = a.ranges[k].fit->coef;
    const Coefficients& y = b.ranges[k].fit->coef;
    for (auto [u, v] : {std::pair{x.intercept, y.intercept},
                        {x.x, y.x},
                        {x.y, y.y},
                        {x.z, y.z},
                        {x.lux, y.lux},
                        {x.z2, y.z2},
                        {x.lux_z, y.lux_z}})
      EXPECT_EQ(u, v) << "range " << k;
  }
  EXPECT_EQ(a.interval.abs_residuals, b.interval.abs_residuals);
}

// A version trained with every choice left open retrains to the same choices and
// coefficients; so does one whose method and features were forced.
TEST(RetrainOptionsOf, RetrainsToTheSameCoefficients) {
  auto samples = ActeckRun();
  TrainOptions open;
  open.light_ranges = *LightRanges::Make({165, 200});
  open.confidence = 0.9;
  for (const TrainOptions& o : {open, Boundaries({165, 200})}) {
    auto trained = TrainModel(samples, o);
    ASSERT_TRUE(trained.ok()) << trained.status().ToString();
    auto options = RetrainOptionsOf(*trained, o.min_samples_per_range);
    ASSERT_TRUE(options.ok()) << options.status().ToString();
    EXPECT_EQ(options->light_ranges.boundaries(), std::vector<double>({165, 200}));
    EXPECT_EQ(options->confidence, o.confidence);
    EXPECT_EQ(options->method.has_value(), o.method.has_value());
    EXPECT_EQ(options->features.has_value(), o.features.has_value());
    auto again = TrainModel(samples, *options);
    ASSERT_TRUE(again.ok()) << again.status().ToString();
    ExpectSameFits(*trained, *again);
  }
}

// A version without candidates (an older one) forces its own ranges, method and
// features; one without an interval gets the default confidence.
TEST(RetrainOptionsOf, OlderVersionForcesWhatItServes) {
  auto trained = TrainModel(ActeckRun(), Boundaries({165, 200}));
  ASSERT_TRUE(trained.ok());
  ModelVersion old = *trained;
  old.candidates.clear();
  old.interval = IntervalCalibration();
  auto options = RetrainOptionsOf(old, 9);
  ASSERT_TRUE(options.ok()) << options.status().ToString();
  EXPECT_EQ(options->min_samples_per_range, 9u);
  EXPECT_EQ(options->confidence, kDefaultConfidence);
  EXPECT_EQ(options->light_ranges.boundaries(), std::vector<double>({165, 200}));
  EXPECT_EQ(options->method, Method::kFixed);
  EXPECT_EQ(options->features, FeatureSet());

  ModelVersion bad = *trained;
  for (Candidate& c : bad.candidates) c.boundaries = {200, 165};
  auto refused = RetrainOptionsOf(bad, 8);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), Code::kInvalidArgument);
}

// Drift: each version judged on its own answers; a refusal counts as a verification
// but not in the error; a version on two aliases answers once; the ratio is against
// what its training promised.
TEST(Drift, EachVersionIsJudgedOnItsOwnAnswers) {
  ModelVersion v1, v2;
  v1.version = 1;
  v1.holdout.nested.mae_mm = 2;
  v1.simple.span.lux_min = 100, v1.simple.span.lux_max = 300;
  v2.version = 2;
  v2.holdout.nested.mae_mm = 4;
  std::vector<Verification> all;
  for (int i = 0; i < 4; ++i) {
    Verification v;
    v.measured = {0, 0, 500.0 + i, i < 3 ? 200.0 : 50.0};
    v.true_z_mm = 500;
    v.measured_at_us = 10 + i;
    // v1 is off by 3 mm (interval ±2: misses), v2 by 1 mm (holds it) as production
    // and shadow; the last one v2 refuses.
    v.answers.push_back({"production", 1, true, "", 0, 0, 503, true, 501, 505});
    v.answers.push_back(
        {"shadow", 2, i < 3, i < 3 ? "" : "outside", 0, 0, 501, true, 499, 503});
    v.answers.push_back({"staging", 2, i < 3, "", 0, 0, 501, true, 499, 503});
    all.push_back(v);
  }
  auto drift = DriftOf(all, {{1, &v1}, {2, &v2}});
  ASSERT_EQ(drift.size(), 2u);
  EXPECT_EQ(drift[0].version, 1);
  EXPECT_EQ(drift[0].verifications, 4u);
  EXPECT_EQ(drift[0].answered, 4u);
  EXPECT_DOUBLE_EQ(drift[0].live_mae_mm, 3);
  EXPECT_DOUBLE_EQ(drift[0].live_to_nested, 1.5);
  EXPECT_DOUBLE_EQ(drift[0].live_coverage, 0);
  EXPECT_EQ(drift[0].outside_lux, 1u);
  EXPECT_EQ(drift[0].verified.lux_min, 50);
  EXPECT_EQ(drift[0].trained.lux_max, 300);
  EXPECT_EQ(drift[0].first_at_us, 10);
  EXPECT_EQ(drift[0].last_at_us, 13);
  EXPECT_EQ(drift[1].alias, "shadow");
  EXPECT_EQ(drift[1].verifications, 4u);  // once, though on two aliases
  EXPECT_EQ(drift[1].answered, 3u);
  EXPECT_DOUBLE_EQ(drift[1].live_mae_mm, 1);
  EXPECT_DOUBLE_EQ(drift[1].live_to_nested, 0.25);
  EXPECT_DOUBLE_EQ(drift[1].live_coverage, 1);
  EXPECT_EQ(drift[1].with_interval, 3u);
  // A version that is gone has no promise to judge against.
  auto gone = DriftOf(all, {{2, &v2}});
  EXPECT_TRUE(std::isnan(gone[0].nested_mae_mm));
  EXPECT_TRUE(std::isnan(gone[0].live_to_nested));
}

TEST(Drift, AVerificationMustBeFinite) {
  Verification v;
  v.measured = {0, 0, 500, 200};
  v.true_z_mm = 480;
  EXPECT_TRUE(CheckVerification(v).ok());
  v.true_y_mm = std::numeric_limits<double>::infinity();
  EXPECT_EQ(CheckVerification(v).code(), Code::kInvalidArgument);
  v.true_y_mm.reset();
  v.measured.lux = std::nan("");
  EXPECT_EQ(CheckVerification(v).code(), Code::kInvalidArgument);
}

// A paired comparison: only verifications both versions answered are paired; the
// interval of the mean difference follows Student's t.
TEST(PairedComparison, JudgesTheSameVerifications) {
  std::vector<Verification> all;
  const double base_err[] = {3, -4, 2, 5, -3, 4};
  const double cand_err[] = {1, -1, 2, 2, 0.5, -1};
  for (int i = 0; i < 6; ++i) {
    Verification v;
    v.measured = {0, 0, 500, 200};
    v.true_z_mm = 500;
    v.answers.push_back({"production", 1, true, "", 0, 0, 500 + base_err[i], true,
                         497 + base_err[i], 503 + base_err[i]});
    v.answers.push_back({"shadow", 2, true, "", 0, 0, 500 + cand_err[i], false});
    all.push_back(v);
  }
  all[5].answers[1].answered = false;  // refused: asked, not paired
  Verification only_production = all[0];
  only_production.answers.pop_back();
  all.push_back(only_production);  // not asked of the shadow: not counted

  auto c = ComparePaired(all, 1, 2);
  EXPECT_EQ(c.verifications, 6u);
  ASSERT_EQ(c.pairs, 5u);
  // d = |cand| - |base| = -2, -3, 0, -3, -2.5
  EXPECT_DOUBLE_EQ(c.baseline.mae_mm, 17.0 / 5);
  EXPECT_DOUBLE_EQ(c.candidate.mae_mm, 6.5 / 5);
  EXPECT_DOUBLE_EQ(c.mean_difference_mm, -2.1);
  const double sd = std::sqrt((0.01 + 0.81 + 4.41 + 0.81 + 0.16) / 4);
  EXPECT_NEAR(c.difference_se_mm, sd / std::sqrt(5.0), 1e-12);
  EXPECT_NEAR(c.difference_hi_mm, -2.1 + 2.776445 * sd / std::sqrt(5.0), 1e-5);
  EXPECT_EQ(c.candidate_closer, 4u);
  EXPECT_EQ(c.ties, 1u);
  EXPECT_EQ(c.verdict, PairedVerdict::kCandidateBetter);
  EXPECT_EQ(c.baseline.with_interval, 5u);
  EXPECT_DOUBLE_EQ(c.baseline.coverage, 0.6);  // |error| <= 3 in 3 of 5
  EXPECT_TRUE(std::isnan(c.candidate.coverage));

  // Swapped, the baseline is the better one; two pairs are too few to judge.
  EXPECT_EQ(ComparePaired(all, 2, 1).verdict, PairedVerdict::kBaselineBetter);
  all.resize(2);
  EXPECT_EQ(ComparePaired(all, 1, 2).verdict, PairedVerdict::kTooFew);
  EXPECT_EQ(ComparePaired({}, 1, 2).pairs, 0u);
}

TEST(PairedComparison, StudentQuantileMatchesTables) {
  const std::pair<size_t, double> table[] = {{1, 12.7062047}, {4, 2.7764451},
                                             {5, 2.5705818},  {10, 2.2281389},
                                             {30, 2.0422725}, {1000, 1.9623391}};
  for (const auto& [dof, t] : table) EXPECT_NEAR(StudentT975(dof), t, 2e-4 * t) << dof;
}

// A known transform (a rotation about a skewed axis, a translation) recovered from noisy
// pairs: within 0.1 mm and 0.01 degrees.
RigidTransform SkewedTransform() {
  RigidTransform t;
  t.rotation =
      Eigen::AngleAxisd(37.0 * M_PI / 180, Eigen::Vector3d(1, -2, 3).normalized())
          .toRotationMatrix();
  t.translation_mm = {412.5, -233.1, 87.9};
  return t;
}

std::vector<PointPair> NoisyPairs(const RigidTransform& t, int n, double noise_mm) {
  std::vector<PointPair> pairs;
  uint64_t state = 12345;
  auto uniform = [&] {  // deterministic, in [-1, 1)
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) / 4503599627370496.0 - 1;
  };
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d camera(150 * uniform(), 100 * uniform(), 450 + 150 * uniform());
    const Eigen::Vector3d noise(uniform(), uniform(), uniform());
    pairs.push_back({camera, t.Apply(camera) + noise_mm * noise});
  }
  return pairs;
}

TEST(Extrinsics, RecoversASkewedTransformFromNoisyPairs) {
  const RigidTransform truth = SkewedTransform();
  auto fit = FitExtrinsics(NoisyPairs(truth, 40, 0.05), false);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  const double angle_error =
      Eigen::AngleAxisd(fit->transform.rotation * truth.rotation.transpose()).angle() *
      180 / M_PI;
  const double translation_error =
      (fit->transform.translation_mm - truth.translation_mm).norm();
  std::printf(
      "recovered: rotation within %.5f deg, translation within %.4f mm, RMS %.4f mm\n",
      angle_error, translation_error, fit->rms_mm);
  EXPECT_LT(angle_error, 0.01);
  EXPECT_LT(translation_error, 0.1);
  EXPECT_DOUBLE_EQ(fit->transform.scale, 1);
  EXPECT_LT(fit->rms_mm, 0.1);
  EXPECT_EQ(fit->residuals_mm.size(), 40u);
  EXPECT_TRUE(ValidateTransform(fit->transform).ok());
  const AxisAngle aa = AxisAngleOf(fit->transform.rotation);
  EXPECT_NEAR(aa.degrees, 37, 0.01);
  EXPECT_NEAR(aa.axis.dot(Eigen::Vector3d(1, -2, 3).normalized()), 1, 1e-6);
  // Any point maps within 0.1 mm of where the true transform puts it.
  const Eigen::Vector3d p(40, -25, 520);
  EXPECT_LT((fit->transform.Apply(p) - truth.Apply(p)).norm(), 0.1);
}

TEST(Extrinsics, FitsAScaleOnlyWhenAsked) {
  RigidTransform truth = SkewedTransform();
  truth.scale = 1.02;
  auto rigid = FitExtrinsics(NoisyPairs(truth, 20, 0), false);
  auto scaled = FitExtrinsics(NoisyPairs(truth, 20, 0), true);
  ASSERT_TRUE(rigid.ok() && scaled.ok());
  EXPECT_NEAR(scaled->transform.scale, 1.02, 1e-9);
  EXPECT_LT(scaled->rms_mm, 1e-6);
  EXPECT_GT(rigid->rms_mm, 1);  // 2% of ~500 mm that a rigid fit cannot take up
}

TEST(Extrinsics, DegenerateAndBadPairsAreRefusedSayingWhy) {
  const RigidTransform t = SkewedTransform();
  auto refused = [](const std::vector<PointPair>& pairs) {
    auto fit = FitExtrinsics(pairs, false);
    EXPECT_EQ(fit.status().code(), Code::kInvalidArgument);
    return fit.status().message();
  };
  auto pairs = NoisyPairs(t, 2, 0);
  EXPECT_NE(refused(pairs).find("at least 3 point pairs; got 2"), std::string::npos);
  std::vector<PointPair> line;
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector3d c(10.0 * i, 20.0 * i, 400 + 5.0 * i);
    line.push_back({c, t.Apply(c)});
  }
  EXPECT_NE(refused(line).find("camera points are collinear"), std::string::npos);
  std::vector<PointPair> same(4, {Eigen::Vector3d(1, 2, 300), t.Apply({1, 2, 300})});
  EXPECT_NE(refused(same).find("camera points are coincident"), std::string::npos);
  pairs = NoisyPairs(t, 6, 0);
  for (auto& p : pairs) p.robot_mm = {5, 5, 5};
  EXPECT_NE(refused(pairs).find("robot points are coincident"), std::string::npos);
  pairs = NoisyPairs(t, 6, 0);
  pairs[3].robot_mm.y() = std::nan("");
  EXPECT_NE(refused(pairs).find("point pair 4"), std::string::npos);
}

TEST(Extrinsics, OnlyProperRotationsAreAccepted) {
  RigidTransform t = SkewedTransform();
  EXPECT_TRUE(ValidateTransform(t).ok());
  t.rotation(0, 0) += 2e-6;
  EXPECT_NE(ValidateTransform(t).message().find("not orthonormal"), std::string::npos);
  t = SkewedTransform();
  t.rotation.col(0) *= -1;  // a reflection
  EXPECT_NE(ValidateTransform(t).message().find("reflection"), std::string::npos);
  t = SkewedTransform();
  t.translation_mm.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ValidateTransform(t).code(), Code::kInvalidArgument);
  // Σ maps as R Σ Rᵀ: a depth-only variance stays one of the same size along R's z.
  t = SkewedTransform();
  const Eigen::Matrix3d cov = t.MapCovariance(Eigen::Vector3d(0, 0, 4).asDiagonal());
  const Eigen::Vector3d along = t.rotation.col(2);
  EXPECT_NEAR(along.dot(cov * along), 4, 1e-12);
  EXPECT_NEAR(cov.trace(), 4, 1e-12);
}

}  // namespace
}  // namespace luxpose
