// Correct (model/correction.h): the range model applied, and the measurements refused.
#include "model/correction.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "common/status.h"
#include "common/text.h"
#include "model/refusal.h"
#include "model/test_data.h"
#include "model/trainer.h"

namespace luxpose {
namespace {

Refusal RefusalOf(Reason reason) {
  Refusal r;
  r.reason = reason;
  return r;
}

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
    EXPECT_EQ(c.status().reason(), "INVALID_MEASUREMENT");
    EXPECT_EQ(c.status().info()->Get("axis"), "lux");
  }
  m.lux = 100;
  m.z_mm = -5;
  EXPECT_EQ(Correct(model_, m, true).status().code(), Code::kInvalidArgument);
}

TEST_F(CorrectTest, RefusesExtrapolationUnlessAllowed) {
  Measurement far{-10, 30, 1500, 230};  // z far beyond range #3's trained span
  model_.version = 4;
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
  // The refusal as a value: the reason, the axis, the value and the accepted bounds.
  const ErrorInfo* info = refused.status().info();
  ASSERT_NE(info, nullptr);
  EXPECT_EQ(info->reason, "OUTSIDE_DEPTH_SPAN");
  EXPECT_EQ(info->Get("axis"), "z");
  EXPECT_EQ(info->Get("value"), "1500");
  EXPECT_EQ(std::stod(info->Get("lo")), r.AnswersZFrom());
  EXPECT_EQ(std::stod(info->Get("hi")), r.AnswersZTo());
  EXPECT_EQ(info->Get("range"), "2");
  EXPECT_EQ(info->Get("version"), "4");
  EXPECT_TRUE(IsRefusal(refused.status()));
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
  EXPECT_EQ(c.status().reason(), "SKIPPED_RANGE");
  EXPECT_EQ(c.status().info()->Get("range"), "1");
}

// A version whose answer overflows refuses instead of answering inf.
TEST_F(CorrectTest, AnAnswerThatIsNotFiniteIsRefused) {
  model_.version = 2;
  model_.ranges[2].fit->coef.z2 = 1e300;
  auto c = Correct(model_, {-10, 30, 90'000, 230}, true);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), Code::kOutOfRange);
  EXPECT_EQ(c.status().reason(), "NON_FINITE");
  EXPECT_EQ(c.status().info()->Get("axis"), "x_mm");  // x follows z along the ray
  EXPECT_EQ(c.status().info()->Get("version"), "2");
}

// Each reason's code, metadata label and wording come from the one value.
TEST(RefusalTest, EachReasonHasItsCodeAndLabel) {
  Refusal r;
  r.reason = Reason::kOutsideLuxSpan;
  r.axis = "lux";
  r.value = 320;
  r.lo = 45;
  r.hi = 98.5;
  r.version = 3;
  r.range = 0;
  r.range_name = "0 [0, 99) lux";
  r.accepted = "lux 45..98.5";
  Status s = ToStatus(r);
  EXPECT_EQ(s.code(), Code::kOutOfRange);
  EXPECT_EQ(s.reason(), "OUTSIDE_LUX_SPAN");
  EXPECT_EQ(ReasonLabel(s.reason()), "outside_lux_span");
  EXPECT_EQ(s.info()->Get("lo"), "45");
  EXPECT_EQ(s.info()->Get("hi"), "98.5");
  EXPECT_NE(s.message().find("in lux (320): lux 45..98.5"), std::string::npos)
      << s.message();

  r = Refusal{};
  r.reason = Reason::kNoInterval;
  r.axis = "confidence";
  r.value = 0.9999;
  r.version = 1;
  r.detail = std::to_string(ResidualsNeeded(0.9999));
  s = ToStatus(r);
  EXPECT_EQ(s.code(), Code::kFailedPrecondition);
  EXPECT_NE(s.message().find("cannot give a 99.99% interval"), std::string::npos)
      << s.message();
  EXPECT_EQ(s.info()->Get("residuals_needed"), r.detail);
  EXPECT_EQ(ToStatus(RefusalOf(Reason::kNoModel)).code(), Code::kFailedPrecondition);
  EXPECT_EQ(ToStatus(RefusalOf(Reason::kNonFinite)).code(), Code::kOutOfRange);
  EXPECT_FALSE(IsRefusal(NotFound("camera 'x' is not registered")));
  EXPECT_EQ(NotFound("camera 'x' is not registered").reason(), "NOT_FOUND");
  EXPECT_EQ(MetadataNumber(0.1), "0.1");
}

// Every reason reads back from its status; only the four OUTSIDE_* ones are outside.
TEST(RefusalTest, EveryReasonReadsBackAndOnlyTheSpansAreOutside) {
  int outside = 0;
  for (int k = 0; k <= static_cast<int>(Reason::kNoModel); ++k) {
    const Reason r = static_cast<Reason>(k);
    EXPECT_EQ(ReasonOf(ToStatus(RefusalOf(r))), r) << ReasonName(r);
    if (IsOutside(r)) {
      ++outside;
      EXPECT_EQ(std::string(ReasonName(r)).rfind("OUTSIDE_", 0), 0u) << ReasonName(r);
    }
  }
  EXPECT_EQ(outside, 4);
  EXPECT_EQ(ReasonOf(NotFound("camera 'x' is not registered")), std::nullopt);
  EXPECT_EQ(ReasonOf(Status::Ok()), std::nullopt);
}

// A prefix keeps the reason and adds what the caller knows.
TEST(RefusalTest, APrefixedRefusalKeepsItsReason) {
  Status s =
      ToStatus(RefusalOf(Reason::kNoModel)).Prefixed("measurement 3: ", "index", "3");
  EXPECT_EQ(s.reason(), "NO_MODEL");
  EXPECT_EQ(s.info()->Get("index"), "3");
  EXPECT_EQ(s.message().rfind("measurement 3: ", 0), 0u);
}

// Quoted client input is cut on a character, and counted in characters.
TEST(QuotedTest, CutsOnACharacterBoundary) {
  std::string token = "a";
  for (int i = 0; i < 40; ++i) token += "\xc3\xa9";  // é
  const std::string q = Quoted(token, 32);
  EXPECT_EQ(q, "'a" + token.substr(1, 31 * 2) + "...' (41 characters)");
  EXPECT_EQ(CharacterCount(q), 1 + 32 + 4 + 16u);  // quote, 32 kept, "...'", count
  EXPECT_EQ(Quoted("short"), "'short'");
}

}  // namespace
}  // namespace luxpose
