// Training on a real SQLite store: the first version serves, activate-if-better keeps
// production where the new one is worse or answers less (also when production was
// imported), and a report retraces the version on its stored runs.
#include "server/domain/training.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "server/domain/test_support.h"

namespace luxpose::server {
namespace {

class TrainingTest : public DomainTest {
 protected:
  // The samples of the bundled run nearer than `z_mm` (true z).
  static std::vector<Sample> NearerThan(double z_mm) {
    std::vector<Sample> near = BundledRun();
    std::erase_if(near, [&](const Sample& s) { return s.true_z_mm >= z_mm; });
    return near;
  }
  int64_t Production(const std::string& id) {
    ModelHandle m = versions_.Aliased(id, kProductionAlias);
    return m ? m->version : 0;
  }
};

TEST_F(TrainingTest, TheFirstVersionServesAndRecordsItsRun) {
  ModelHandle m = Calibrated("cam-1");
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->version, 1);
  EXPECT_EQ(m->server_build, "domain-test");
  EXPECT_EQ(m->run_ids.size(), 1u);
  EXPECT_EQ(Production("cam-1"), 1);
}

TEST_F(TrainingTest, TheSameTrainingAgainIsActivatedIfBetter) {
  ASSERT_NE(Calibrated("cam-1"), nullptr);
  auto again = training_.Train("cam-1", {}, std::nullopt, Activation::kIfBetter);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  ASSERT_TRUE(again->verdict.has_value());
  EXPECT_TRUE(again->verdict->activate) << again->verdict->why;
  EXPECT_EQ(Production("cam-1"), 2);
}

TEST_F(TrainingTest, AVersionOfTheNearHalfKeepsProductionAndSaysWhy) {
  ASSERT_NE(Calibrated("cam-1"), nullptr);
  const int64_t near = Upload("cam-1", NearerThan(650)).run.id;
  auto trained = training_.Train("cam-1", {near}, std::nullopt, Activation::kIfBetter);
  ASSERT_TRUE(trained.ok()) << trained.status().ToString();
  ASSERT_TRUE(trained->verdict.has_value());
  EXPECT_FALSE(trained->verdict->activate);
  EXPECT_NE(trained->verdict->why.find("OUTSIDE_DEPTH_SPAN"), std::string::npos)
      << trained->verdict->why;
  EXPECT_EQ(trained->model->version, 2);
  EXPECT_EQ(Production("cam-1"), 1);
}

TEST_F(TrainingTest, AnImportedProductionIsJudgedByTheSameRule) {
  ModelHandle origin = Calibrated("cam-a");
  ASSERT_NE(origin, nullptr);
  Register("cam-b");
  auto imported = training_.Import("cam-b", *origin, true);
  ASSERT_TRUE(imported.ok()) << imported.status().ToString();
  ASSERT_EQ(Production("cam-b"), 1);
  EXPECT_EQ(training_.Report("cam-b", 1).status().code(), Code::kFailedPrecondition);

  // The camera's own run of the near half answers less than the imported version.
  const int64_t near = Upload("cam-b", NearerThan(650)).run.id;
  auto worse = training_.Train("cam-b", {near}, std::nullopt, Activation::kIfBetter);
  ASSERT_TRUE(worse.ok()) << worse.status().ToString();
  EXPECT_FALSE(worse->verdict->activate) << worse->verdict->why;
  EXPECT_EQ(Production("cam-b"), 1);

  // The same samples the imported version was trained on: no worse, answers as much.
  const int64_t whole = Upload("cam-b", BundledRun()).run.id;
  auto same = training_.Train("cam-b", {whole}, std::nullopt, Activation::kIfBetter);
  ASSERT_TRUE(same.ok()) << same.status().ToString();
  EXPECT_TRUE(same->verdict->activate) << same->verdict->why;
  EXPECT_EQ(Production("cam-b"), same->model->version);
}

TEST_F(TrainingTest, AReportRetracesTheVersionOnItsRuns) {
  ASSERT_NE(Calibrated("cam-1"), nullptr);
  auto report = training_.Report("cam-1", 0);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_EQ(report->model->version, 1);
  EXPECT_EQ(report->samples.size(), kBundledRunStops);
  EXPECT_EQ(training_.Report("cam-1", 7).status().code(), Code::kNotFound);
}

TEST_F(TrainingTest, NoRunsIsAFailedPreconditionAndStoresNothing) {
  Register("cam-1");
  auto trained = training_.Train("cam-1", {}, std::nullopt);
  EXPECT_EQ(trained.status().code(), Code::kFailedPrecondition);
  EXPECT_TRUE(versions_.List("cam-1")->empty());
}

}  // namespace
}  // namespace luxpose::server
