#include "model/scale_check.h"

#include <gtest/gtest.h>

namespace luxpose {
namespace {

// A rail run measured from frames: stops at z 300..700 mm and at (x, y), read with
// depth scaled by `depth` and x, y by `lateral`.
std::vector<Sample> RailRun(double depth, double lateral, double x = 0, double y = 0) {
  std::vector<Sample> out;
  for (double z = 300; z <= 700; z += 50) {
    Sample s;
    s.true_x_mm = x;
    s.true_y_mm = y;
    s.true_z_mm = z;
    s.measured = {x * lateral, y * lateral, z * depth, 150};
    s.detection = DetectionStats{};
    out.push_back(s);
  }
  return out;
}

const RegisteredScale kCamera{50, 903, "", ""};

TEST(ScaleCheckTest, AMarkerRegisteredTooLargeScalesDepthAndLateralAlike) {
  auto warnings = ScaleWarnings(RailRun(1.25, 1.25, 60, -40), kCamera);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("measured depth is 1.25x the true depth"), std::string::npos)
      << warnings[0];
  EXPECT_NE(warnings[0].find("is the marker 40 mm, not 50?"), std::string::npos)
      << warnings[0];
  EXPECT_EQ(warnings[0].find("focal"), std::string::npos) << warnings[0];
}

TEST(ScaleCheckTest, WhereTheOperatorSetsItFollowsTheQuestion) {
  RegisteredScale named = kCamera;
  named.marker_where = "the marker's side";
  auto warnings = ScaleWarnings(RailRun(1.25, 1.25, 60, -40), named);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("is the marker 40 mm, not 50? (the marker's side)"),
            std::string::npos)
      << warnings[0];
  // Without a name the question ends the warning.
  auto bare = ScaleWarnings(RailRun(1.25, 1.25, 60, -40), kCamera);
  ASSERT_EQ(bare.size(), 1u);
  EXPECT_EQ(bare[0].find('('), bare[0].find("(median")) << bare[0];
  EXPECT_EQ(bare[0].back(), '?') << bare[0];
}

TEST(ScaleCheckTest, AWrongFocalLengthScalesDepthOnly) {
  auto warnings = ScaleWarnings(RailRun(0.903, 1.0, 60, 0), kCamera);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("while lateral position is right"), std::string::npos)
      << warnings[0];
  EXPECT_NE(warnings[0].find("is the focal length 1000 px, not 903?"), std::string::npos)
      << warnings[0];
}

TEST(ScaleCheckTest, OnTheAxisBothCausesAreNamed) {
  auto warnings = ScaleWarnings(RailRun(1.25, 1.25), kCamera);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("40 mm, not 50"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("722 px, not 903"), std::string::npos) << warnings[0];
}

TEST(ScaleCheckTest, WithinFivePercentIsQuiet) {
  EXPECT_TRUE(ScaleWarnings(RailRun(1.02, 0.99, 60, 60), kCamera).empty());
  EXPECT_TRUE(ScaleWarnings(RailRun(0.96, 1.0), kCamera).empty());
  EXPECT_FALSE(ScaleWarnings(RailRun(0.94, 1.0), kCamera).empty());
}

TEST(ScaleCheckTest, PosesFromAnotherTrackerAreNotChecked) {
  auto run = RailRun(1.3, 1.3, 60, 0);
  for (Sample& s : run) s.detection.reset();
  EXPECT_FALSE(ReadScale(run));
  EXPECT_TRUE(ScaleWarnings(run, kCamera).empty());
}

TEST(ScaleCheckTest, ReadsTheMedianSoOneBadStopDoesNotWarn) {
  auto run = RailRun(1.0, 1.0, 60, 0);
  run[2].measured.z_mm *= 2;
  auto reading = ReadScale(run);
  ASSERT_TRUE(reading);
  EXPECT_EQ(reading->stops, run.size());
  EXPECT_DOUBLE_EQ(reading->depth_ratio, 1.0);
  ASSERT_TRUE(reading->lateral_ratio);
  EXPECT_DOUBLE_EQ(*reading->lateral_ratio, 1.0);
  EXPECT_TRUE(ScaleWarnings(run, kCamera).empty());
}

}  // namespace
}  // namespace luxpose
