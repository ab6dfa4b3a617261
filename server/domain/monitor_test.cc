// Monitor on a real SQLite store: verifications answered by every live version and
// stored, drift over them, and a run made from them.
#include "server/domain/monitor.h"

#include <gtest/gtest.h>

#include "server/domain/test_support.h"

namespace luxpose::server {
namespace {

class MonitorTest : public DomainTest {
 protected:
  void SetUp() override { ASSERT_NE(Calibrated("cam-1"), nullptr); }

  // Each stop of the bundled run as a verification of the camera.
  void VerifyTheRun() {
    for (const Sample& s : BundledRun()) {
      Verification v;
      v.camera_id = "cam-1";
      v.measured = s.measured;
      v.true_z_mm = s.true_z_mm;
      auto out = monitor_.Verify(v, false);
      ASSERT_TRUE(out.ok()) << out.status().ToString();
    }
  }
};

TEST_F(MonitorTest, AVerificationIsAnsweredByProductionAndStored) {
  Verification v;
  v.camera_id = "cam-1";
  v.measured = InsideTheRun();
  v.true_z_mm = 420;
  auto out = monitor_.Verify(v, false);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_GT(out->stored.id, 0);
  ASSERT_EQ(out->stored.answers.size(), 1u);
  ASSERT_EQ(out->corrections.size(), 1u);
  ASSERT_TRUE(out->corrections[0].has_value());
  EXPECT_NEAR(out->corrections[0]->z_mm, 420, 10);
}

TEST_F(MonitorTest, DriftCountsEveryVerificationOfTheVersion) {
  VerifyTheRun();
  auto drift = monitor_.Drift("cam-1", 0);
  ASSERT_TRUE(drift.ok()) << drift.status().ToString();
  EXPECT_EQ(drift->verifications, kBundledRunStops);
  ASSERT_EQ(drift->versions.size(), 1u);
  EXPECT_EQ(drift->versions[0].version, 1);
  EXPECT_EQ(drift->versions[0].verifications, kBundledRunStops);
  EXPECT_EQ(monitor_.Drift("nobody", 0).status().code(), Code::kNotFound);
}

TEST_F(MonitorTest, VerificationsBecomeARunOnlyWhenAsked) {
  EXPECT_EQ(monitor_.RunFromVerifications("cam-1", 0, {}).status().code(),
            Code::kFailedPrecondition);
  VerifyTheRun();
  EXPECT_EQ(cameras_.ListRuns("cam-1")->size(), 1u);
  auto run = monitor_.RunFromVerifications("cam-1", 0, {"from the cell", "", ""});
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  EXPECT_EQ(run->accepted, kBundledRunStops);
  EXPECT_EQ(cameras_.ListRuns("cam-1")->size(), 2u);
}

TEST_F(MonitorTest, ABadTruthIsRefusedAndNothingIsStored) {
  Verification v;
  v.camera_id = "cam-1";
  v.measured = InsideTheRun();
  v.true_z_mm = -1;
  EXPECT_EQ(monitor_.Verify(v, false).status().code(), Code::kInvalidArgument);
  EXPECT_EQ(monitor_.Drift("cam-1", 0)->verifications, 0u);
}

}  // namespace
}  // namespace luxpose::server
