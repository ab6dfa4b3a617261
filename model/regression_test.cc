// FitLinear (model/regression.h) on synthetic rails, and TrainModel reproducing the
// published regressions of the bundled real run.
#include "model/regression.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/status.h"
#include "model/test_data.h"
#include "model/trainer.h"

namespace luxpose {
namespace {

using testdata::ActeckRun;
using testdata::Boundaries;
using testdata::ExpectPrinted;
using testdata::ZOnlyRail;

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

}  // namespace
}  // namespace luxpose
