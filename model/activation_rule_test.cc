#include "model/activation_rule.h"

#include <gtest/gtest.h>

#include "model/correction.h"
#include "model/test_data.h"

namespace luxpose {
namespace {

using testdata::ActeckRun;

ModelVersion Trained(const std::vector<Sample>& samples, int64_t version) {
  auto m = TrainModel(samples, TrainOptions());
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  m->version = version;
  return *m;
}

TEST(ActivationRuleTest, TheSameTrainingIsNoWorseAndAnswersAllProductionDoes) {
  const ModelVersion production = Trained(ActeckRun(), 1);
  const ModelVersion again = Trained(ActeckRun(), 2);
  EXPECT_FALSE(FirstUncovered(again, production));
  ActivationVerdict v =
      JudgeActivation(again, production, production.holdout.nested.mae_mm);
  EXPECT_TRUE(v.activate) << v.why;
  EXPECT_NE(v.why.find("answers all that production (version 1) answers"),
            std::string::npos)
      << v.why;
}

TEST(ActivationRuleTest, AWorseNestedMaeKeepsProduction) {
  const ModelVersion production = Trained(ActeckRun(), 1);
  const ModelVersion again = Trained(ActeckRun(), 2);
  const double better = again.holdout.nested.mae_mm - 0.01;
  ActivationVerdict v = JudgeActivation(again, production, better);
  EXPECT_FALSE(v.activate);
  EXPECT_NE(v.why.find("worse, not activated"), std::string::npos) << v.why;
  // Differences in the last bits are the same figure.
  EXPECT_TRUE(
      JudgeActivation(again, production, again.holdout.nested.mae_mm - 1e-12).activate);
}

TEST(ActivationRuleTest, AVersionThatRefusesWhatProductionAnswersKeepsProduction) {
  const ModelVersion production = Trained(ActeckRun(), 1);
  std::vector<Sample> near;
  for (const Sample& s : ActeckRun())
    if (s.true_z_mm < 500) near.push_back(s);
  const ModelVersion half = Trained(near, 2);
  auto uncovered = FirstUncovered(half, production);
  ASSERT_TRUE(uncovered);
  EXPECT_TRUE(Correct(production, uncovered->measurement, false).ok());
  EXPECT_FALSE(Correct(half, uncovered->measurement, false).ok());
  ActivationVerdict v = JudgeActivation(half, production, 1e9);
  EXPECT_FALSE(v.activate);
  EXPECT_NE(v.why.find("it refuses what production (version 1) answers"),
            std::string::npos)
      << v.why;
  EXPECT_NE(v.why.find(uncovered->refusal.reason()), std::string::npos) << v.why;
}

TEST(ActivationRuleTest, AQuarantinedProductionIsReplaced) {
  const ModelVersion candidate = Trained(ActeckRun(), 2);
  const ModelVersion broken = Quarantined(candidate, "unreadable");
  EXPECT_TRUE(JudgeActivation(candidate, broken, 0).activate);
}

}  // namespace
}  // namespace luxpose
