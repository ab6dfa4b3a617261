// The calibration plan: gaps between a workspace and what a version was tested on, and
// the rail runs (luxpose-rig's flags) that close them.
#include "model/calibration_plan.h"

#include <gtest/gtest.h>

#include "model/test_data.h"
#include "model/trainer.h"

namespace luxpose {
namespace {

using testdata::Rail;

const Workspace kCell{-60, 60, -40, 40, 240, 1040, 45, 300};

ModelVersion Trained(const std::vector<Sample>& samples) {
  TrainOptions o;
  o.light_ranges = LightRanges();
  auto m = TrainModel(samples, o);
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return *m;
}

TEST(CalibrationPlan, AnUntrainedCameraNeedsTheWholeWorkspace) {
  auto plan = PlanCalibration(nullptr, kCell);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  ASSERT_EQ(plan->gaps.size(), 4u);
  EXPECT_EQ(plan->gaps[0].what, "x");
  EXPECT_EQ(plan->gaps[0].why, "nothing was tested");
  ASSERT_EQ(plan->runs.size(), 5u);  // four corners and the centre
  EXPECT_EQ(plan->runs[0].x_mm, -60);
  EXPECT_EQ(plan->runs[0].y_mm, -40);
  EXPECT_EQ(plan->runs[0].z_from_mm, 240);
  EXPECT_EQ(plan->runs[0].z_to_mm, 1040);
  EXPECT_EQ(plan->runs[0].z_step_mm, 20);
  EXPECT_EQ(plan->runs[0].lux_from, 45);
  EXPECT_EQ(plan->runs[0].lux_to, 300);
  EXPECT_EQ(plan->runs[4].x_mm, 0);
  EXPECT_EQ(plan->stops, 5u * 41);
}

TEST(CalibrationPlan, OneRailOnTheAxisLacksOnlyTheLateralWorkspace) {
  const ModelVersion v = Trained(Rail(0, 0, 0, 1));
  auto plan = PlanCalibration(&v, kCell);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  for (const CoverageGap& g : plan->gaps)
    EXPECT_TRUE(g.what == "x" || g.what == "y") << g.what;
  EXPECT_EQ(plan->gaps.size(), 4u);      // below and above the rail, in x and in y
  EXPECT_NEAR(plan->gaps[0].hi, -5, 1);  // the rail's x, widened by 5 mm
  ASSERT_EQ(plan->runs.size(), 4u);      // the corners; the centre is the rail's
  EXPECT_EQ(plan->stops, 4u * 41);
}

TEST(CalibrationPlan, FollowingThePlanClosesEveryGap) {
  auto first = PlanCalibration(nullptr, kCell);
  ASSERT_TRUE(first.ok());
  std::vector<Sample> runs;
  uint32_t seed = 7;
  for (const PlannedRun& r : first->runs) {
    auto rail = Rail(r.x_mm, r.y_mm, static_cast<int>(runs.size()), seed++);
    runs.insert(runs.end(), rail.begin(), rail.end());
  }
  const ModelVersion v = Trained(runs);
  EXPECT_TRUE(v.features.Uses(FeatureSet::kXFeature)) << v.features.ToString();
  auto plan = PlanCalibration(&v, kCell);
  ASSERT_TRUE(plan.ok());
  EXPECT_TRUE(plan->gaps.empty()) << plan->gaps.front().what;
  EXPECT_TRUE(plan->runs.empty());
  EXPECT_EQ(plan->stops, 0u);
}

TEST(CalibrationPlan, RefusesAnEmptyOrUnphysicalWorkspace) {
  Workspace w = kCell;
  w.z_lo_mm = 2000;
  EXPECT_EQ(PlanCalibration(nullptr, w).status().code(), Code::kInvalidArgument);
  w = kCell;
  w.lux_hi = std::numeric_limits<double>::infinity();
  EXPECT_EQ(PlanCalibration(nullptr, w).status().code(), Code::kInvalidArgument);
  EXPECT_EQ(PlanCalibration(nullptr, kCell, 0).status().code(), Code::kInvalidArgument);
}

}  // namespace
}  // namespace luxpose
