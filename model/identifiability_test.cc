// Identifiable features: what a run did not move beyond noise is never a regressor
// unless forced, and every version says why per feature.
#include "model/identifiability.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "model/correction.h"
#include "model/test_data.h"
#include "model/trainer.h"

namespace luxpose {
namespace {

using testdata::ActeckRun;
using testdata::Rail;

TEST(Identifiability, TheBundledRailRunMovedOnlyZAndLux) {
  auto support = JudgeFeatures(ActeckRun());
  ASSERT_EQ(support.size(), 4u);
  EXPECT_EQ(support[0].name, "x");
  EXPECT_FALSE(support[0].identifiable);
  EXPECT_EQ(support[0].span, 0);
  EXPECT_NE(support[0].note.find("x left out: the runs moved it 0 mm"), std::string::npos)
      << support[0].note;
  EXPECT_FALSE(support[1].identifiable);
  EXPECT_TRUE(support[2].identifiable);
  EXPECT_EQ(support[2].span, 400);
  EXPECT_TRUE(support[3].identifiable);
  EXPECT_EQ(support[3].span, 224);

  auto sets = IdentifiableSets(support);
  ASSERT_EQ(sets.size(), 4u);
  EXPECT_EQ(sets[0].ToString(), "z,lux");
  EXPECT_EQ(sets[3].ToString(), "z,lux,z2,lux_z");
}

TEST(Identifiability, AServedVersionNeverUsesWhatTheRunsDidNotMove) {
  const std::vector<Sample> rail = Rail(0, 0, 0, 5101);
  TrainOptions o;
  o.light_ranges = *LightRanges::Make({150});
  auto model = TrainModel(rail, o);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_FALSE(model->features.Uses(0)) << model->features.ToString();
  EXPECT_FALSE(model->features.Uses(1)) << model->features.ToString();
  for (const Candidate& c : model->candidates)
    EXPECT_FALSE(c.features.Uses(0) || c.features.Uses(1)) << c.features.ToString();
  ASSERT_EQ(model->feature_support.size(), 4u);
  EXPECT_FALSE(model->feature_support[0].identifiable);
  // A marker 4 mm off the rail gets the answer the rail gives.
  Measurement on_rail = rail[20].measured, off_rail = on_rail;
  off_rail.x_mm += 4, off_rail.y_mm += 0.75;
  auto on = Correct(*model, on_rail, false);
  auto off = Correct(*model, off_rail, false);
  ASSERT_TRUE(on.ok() && off.ok()) << on.status().ToString() << off.status().ToString();
  EXPECT_EQ(on->z_mm, off->z_mm);

  // Forced, the published features are fitted as asked (the published tables).
  o.features = FeatureSet();
  o.method = Method::kFixed;
  auto forced = TrainModel(rail, o);
  ASSERT_TRUE(forced.ok());
  EXPECT_EQ(forced->features.ToString(), "x,y,z,lux");
}

TEST(Identifiability, RailsAtSeveralOffsetsMakeXAndYIdentifiable) {
  std::vector<Sample> runs;
  for (auto [x, y, seed] :
       {std::tuple{-40.0, -30.0, 1u}, {40.0, 30.0, 2u}, {0.0, 0.0, 3u}}) {
    auto rail = Rail(x, y, static_cast<int>(runs.size()), seed);
    runs.insert(runs.end(), rail.begin(), rail.end());
  }
  auto support = JudgeFeatures(runs);
  EXPECT_TRUE(support[0].identifiable) << support[0].note;
  EXPECT_TRUE(support[1].identifiable) << support[1].note;
  EXPECT_NE(support[0].note.find("x used: the runs moved it 80 mm"), std::string::npos)
      << support[0].note;
  EXPECT_EQ(IdentifiableSets(support)[0].ToString(), "x,y,z,lux");
}

TEST(Identifiability, ScatterAtOnePositionRaisesTheBar) {
  // Two readings per position, 4 mm apart in x: 10x that scatter is more than the 6 mm
  // the runs moved the marker.
  std::vector<Sample> samples;
  for (int k = 0; k < 20; ++k) {
    for (double jitter : {-2.0, 2.0}) {
      Sample s;
      s.true_x_mm = k % 2 ? 6 : 0, s.true_z_mm = 300 + 10 * k;
      s.measured = {s.true_x_mm + jitter, 0, s.true_z_mm * 1.1, 100.0 + k};
      samples.push_back(s);
    }
  }
  auto support = JudgeFeatures(samples);
  EXPECT_FALSE(support[0].identifiable);
  EXPECT_NEAR(support[0].scatter, 2.0 * std::sqrt(2.0), 1e-9);
  EXPECT_NE(support[0].note.find("10x its scatter of 2.83 mm"), std::string::npos)
      << support[0].note;
}

TEST(Identifiability, ConstantLightLeavesLuxAndLuxZOut) {
  std::vector<Sample> rail = Rail(0, 0, 0, 9);
  for (Sample& s : rail) s.measured.lux = 150;
  auto support = JudgeFeatures(rail);
  EXPECT_FALSE(support[3].identifiable);
  auto sets = IdentifiableSets(support);
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_EQ(sets[0].ToString(), "z");
  EXPECT_EQ(sets[1].ToString(), "z,z2");
  TrainOptions o;
  o.light_ranges = LightRanges();
  auto model = TrainModel(rail, o);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_FALSE(model->features.Uses(3));
}

}  // namespace
}  // namespace luxpose
