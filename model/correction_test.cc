// Correct (model/correction.h): the range model applied, and the measurements refused.
#include "model/correction.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "common/status.h"
#include "common/text.h"
#include "model/test_data.h"
#include "model/trainer.h"

namespace luxpose {
namespace {

using testdata::ActeckRun;
using testdata::Boundaries;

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
  // x and y were passed through: they stay on the measured ray.
  EXPECT_FALSE(c->x_corrected);
  EXPECT_NEAR(c->x_mm / c->z_mm, first.measured.x_mm / first.measured.z_mm, 1e-12);
  EXPECT_NEAR(c->y_mm / c->z_mm, first.measured.y_mm / first.measured.z_mm, 1e-12);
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

}  // namespace
}  // namespace luxpose
