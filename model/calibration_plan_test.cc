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
  EXPECT_EQ(plan->gaps[0].what, "x/z");
  EXPECT_DOUBLE_EQ(plan->gaps[0].lo, -60.0 / 240);  // the near corner, in the image
  EXPECT_DOUBLE_EQ(plan->gaps[0].hi, 60.0 / 240);
  EXPECT_EQ(plan->gaps[0].why.rfind("no run saw the marker there", 0), 0u);
  EXPECT_EQ(plan->gaps[2].what, "z");
  ASSERT_EQ(plan->runs.size(), 5u);  // four corners and the centre
  EXPECT_EQ(plan->runs[0].x_mm, -60);
  EXPECT_EQ(plan->runs[0].y_mm, -40);
  EXPECT_EQ(plan->runs[0].z_from_mm, 240);
  EXPECT_EQ(plan->runs[0].z_to_mm, 1040);
  EXPECT_EQ(plan->runs[0].z_step_mm, 20);
  // The light reaches 2% of its span beyond the workspace's.
  EXPECT_DOUBLE_EQ(plan->runs[0].lux_from, 45 - 0.02 * 255);
  EXPECT_DOUBLE_EQ(plan->runs[0].lux_to, 300 + 0.02 * 255);
  EXPECT_EQ(plan->runs[4].x_mm, 0);
  EXPECT_EQ(plan->stops, 5u * 41);
}

TEST(CalibrationPlan, OneRailOnTheAxisLacksOnlyTheLateralWorkspace) {
  const ModelVersion v = Trained(Rail(0, 0, 0, 1));
  auto plan = PlanCalibration(&v, kCell);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  for (const CoverageGap& g : plan->gaps)
    EXPECT_TRUE(g.what == "x/z" || g.what == "y/z") << g.what << ": " << g.why;
  // Left and right of the rail in the image, above and below it.
  EXPECT_EQ(plan->gaps.size(), 4u);
  // The rail's x/z (noise about 0), widened by the image margin.
  EXPECT_NEAR(plan->gaps[0].hi, -Span::kImageMargin, 0.002);
  ASSERT_EQ(plan->runs.size(), 4u);  // the corners; the centre is the rail's
  EXPECT_EQ(plan->stops, 4u * 41);
}

// The runs a plan asks for, as the synthetic rail renders them.
void Follow(const CalibrationPlan& plan, uint32_t& seed, std::vector<Sample>& runs) {
  for (const PlannedRun& r : plan.runs) {
    auto rail = Rail(r.x_mm, r.y_mm, static_cast<int>(runs.size()), seed++, r.lux_from,
                     r.lux_to, r.z_from_mm, r.z_to_mm, r.z_step_mm);
    runs.insert(runs.end(), rail.begin(), rail.end());
  }
}

TEST(CalibrationPlan, FollowingThePlanClosesEveryGap) {
  auto plan = PlanCalibration(nullptr, kCell);
  ASSERT_TRUE(plan.ok());
  std::vector<Sample> runs;
  uint32_t seed = 7;
  // Light is drawn stop by stop, so a light range may miss an end of the depth: the
  // plan then asks for a rail under that range's light. Two rounds close everything.
  ModelVersion v;
  for (int round = 0; round < 2 && !plan->runs.empty(); ++round) {
    Follow(*plan, seed, runs);
    v = Trained(runs);
    plan = PlanCalibration(&v, kCell);
    ASSERT_TRUE(plan.ok());
  }
  EXPECT_TRUE(v.features.Uses(FeatureSet::kXFeature)) << v.features.ToString();
  EXPECT_TRUE(plan->gaps.empty())
      << plan->gaps.front().what << " " << plan->gaps.front().lo << ".."
      << plan->gaps.front().hi << ": " << plan->gaps.front().why;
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
