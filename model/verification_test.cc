// Verifications (model/verification.h): drift per version, and what a verification must
// be.
#include "model/verification.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "common/status.h"

namespace luxpose {
namespace {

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
    v.answers.push_back(
        {"production", 1, true, "", 0, 0, 503, true, 501, 505, false, ""});
    v.answers.push_back({"shadow", 2, i < 3, i < 3 ? "" : "outside", 0, 0, 501, true, 499,
                         503, false, ""});
    v.answers.push_back({"staging", 2, i < 3, "", 0, 0, 501, true, 499, 503, false, ""});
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

}  // namespace
}  // namespace luxpose
