// Model math against the published figures of the bundled real run, and the edge cases
// of fitting and correction.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "client/run_csv.h"
#include "model/correction.h"
#include "model/trainer.h"

namespace luxpose {
namespace {

std::vector<Sample> ActeckRun() {
  auto samples = ReadRunCsv(std::string(LUXPOSE_DATA_DIR) + "/acteck_cw760.csv");
  EXPECT_TRUE(samples.ok()) << samples.status().ToString();
  EXPECT_EQ(samples->size(), 41u);
  return *samples;
}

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
TrainOptions Boundaries(std::vector<double> b) {
  TrainOptions o;
  o.light_ranges = *LightRanges::Make(std::move(b));
  o.method = Method::kFixed;
  o.features = FeatureSet();
  return o;
}

TEST(Candidates, Explore) {
  TrainOptions o;
  o.light_ranges = *LightRanges::Make({165, 200});
  auto t0 = std::chrono::steady_clock::now();
  auto model = TrainModel(ActeckRun(), o);
  auto t1 = std::chrono::steady_clock::now();
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  printf("train %.1f ms\n", std::chrono::duration<double, std::milli>(t1 - t0).count());
  for (const auto& c : model->candidates) {
    printf("%-6s %-22s %-24s in %.3f held %.3f nested %.3f %s%s\n", MethodName(c.method),
           c.features.ToString().c_str(), FormatBoundaries(c.boundaries).c_str(),
           c.in_sample.mae_mm, c.holdout.mae_mm, c.nested.mae_mm,
           c.chosen ? "chosen " : "", c.served ? "SERVED" : "");
  }
  for (const auto& m : model->methods)
    printf("method %s features %s bounds %s nested %.3f (%zu)\n", MethodName(m.method),
           m.features.ToString().c_str(), FormatBoundaries(m.boundaries).c_str(),
           m.nested.mae_mm, m.nested.samples);
  printf("served %s coverage %.3f n %zu q95 %.3f\n", MethodName(model->method),
         model->interval.coverage, model->interval.count,
         IntervalHalfWidth(model->interval, 0.95));
  printf("%s\n%s\n", model->lateral_x.note.c_str(), model->lateral_y.note.c_str());
}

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
  EXPECT_NE(refused.status().message().find("measured z 322.788"), std::string::npos)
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
  EXPECT_NE(c.status().message().find("#2 [165, 200) lux"), std::string::npos)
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

}  // namespace
}  // namespace luxpose
