// ComparePaired (model/paired_comparison.h): paired verifications, Student's t quantiles.
#include "model/paired_comparison.h"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

namespace luxpose {
namespace {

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
                         497 + base_err[i], 503 + base_err[i], false, ""});
    v.answers.push_back(
        {"shadow", 2, true, "", 0, 0, 500 + cand_err[i], false, 0, 0, false, ""});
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

}  // namespace
}  // namespace luxpose
