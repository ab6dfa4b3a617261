// Edge checks: a range answers beyond its trained light or depth only as far as holding
// out its edge stops showed the interval still keeps its promise.
#include "model/edge_checks.h"

#include <gtest/gtest.h>

#include "model/correction.h"
#include "model/test_data.h"
#include "model/trainer.h"

namespace luxpose {
namespace {

using testdata::Rail;

// One range, z, lux and z²: the interval the edges are judged with comes from the same
// rail, trained whole.
ModelVersion OneRange(const std::vector<Sample>& samples) {
  TrainOptions o;
  o.light_ranges = LightRanges();
  o.method = Method::kFixed;
  o.features = *FeatureSet::Parse("z,lux,z2");
  auto m = TrainModel(samples, o);
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return *m;
}

EdgeCheckInput Whole(const std::vector<Sample>& samples, double lo, double hi) {
  return {samples, AllRows(samples.size()), *FeatureSet::Parse("z,lux,z2"), lo, hi, 8};
}

TEST(EdgeChecks, ASmoothEdgePassesAndAnswersHalfAsFarAsItWasTested) {
  const auto rail = Rail(0, 0, 0, 3);
  const ModelVersion v = OneRange(rail);
  const Edges lux = CheckEdges(Whole(rail, 0, 1e9), EdgeInput::kLux, v.interval, 0.95);
  ASSERT_TRUE(lux.checked);
  EXPECT_EQ(lux.low.held_out, 7u);  // 15% of 43 stops
  EXPECT_GE(lux.low.covered, 6u);
  ASSERT_TRUE(lux.low.passed);
  EXPECT_GT(lux.low.tested, 0);
  EXPECT_DOUBLE_EQ(lux.low.reach, 45 - 0.5 * lux.low.tested);  // the rail's lowest: 45
  EXPECT_TRUE(lux.high.passed);
  EXPECT_DOUBLE_EQ(lux.high.reach, 300 + 0.5 * lux.high.tested);

  // Depth: the farthest 7 stops are 140 mm of rail, farther than z² extrapolates within
  // 1 mm of noise; whichever the verdict, the reach follows it.
  const Edges z = CheckEdges(Whole(rail, 0, 1e9), EdgeInput::kZ, v.interval, 0.95);
  EXPECT_EQ(z.high.held_out, 7u);
  double z_max = 0;
  for (const Sample& s : rail) z_max = std::max(z_max, s.measured.z_mm);
  EXPECT_DOUBLE_EQ(z.high.reach, z_max + (z.high.passed ? 0.5 * z.high.tested : 0));
}

TEST(EdgeChecks, AReachNeverPassesTheRangesBound) {
  const auto rail = Rail(0, 0, 0, 3);
  const ModelVersion v = OneRange(rail);
  const Edges lux = CheckEdges(Whole(rail, 44, 301), EdgeInput::kLux, v.interval, 0.95);
  ASSERT_TRUE(lux.low.passed && lux.high.passed);
  EXPECT_EQ(lux.low.reach, 44);
  EXPECT_EQ(lux.high.reach, 301);
}

TEST(EdgeChecks, AnEdgeThatBehavesOtherwiseFailsAndAnswersOnlyItsTrainedLight) {
  const auto smooth = Rail(0, 0, 0, 3);
  const ModelVersion v = OneRange(smooth);
  // In the dark the tracker reads 40 mm farther: a fit on the brighter stops cannot
  // know it, and the interval does not cover it.
  auto bent = smooth;
  for (Sample& s : bent)
    if (s.measured.lux < 90) s.measured.z_mm += 40;
  const Edges lux = CheckEdges(Whole(bent, 0, 1e9), EdgeInput::kLux, v.interval, 0.95);
  EXPECT_GT(lux.low.held_out, 0u);
  EXPECT_LT(lux.low.covered, lux.low.held_out);
  EXPECT_FALSE(lux.low.passed);
  EXPECT_EQ(lux.low.reach, 45);  // the trained edge
}

TEST(EdgeChecks, TooFewStopsAreNotChecked) {
  auto rail = Rail(0, 0, 0, 3);
  rail.resize(9);  // 2 held out would leave 7, below 8 samples
  const ModelVersion v = OneRange(Rail(0, 0, 0, 3));
  const Edges lux = CheckEdges(Whole(rail, 0, 1e9), EdgeInput::kLux, v.interval, 0.95);
  EXPECT_EQ(lux.low.held_out, 0u);
  EXPECT_FALSE(lux.low.passed);
  EXPECT_FALSE(lux.high.passed);
}

TEST(EdgeChecks, TrainingChecksEveryFittedRangeAndCorrectAnswersUpToTheReach) {
  const ModelVersion v = OneRange(Rail(0, 0, 0, 3));
  const RangeModel& r = v.ranges[0];
  ASSERT_TRUE(r.lux_edges.checked && r.z_edges.checked);
  ASSERT_TRUE(r.lux_edges.low.passed);
  const double inside = 0.5 * (r.AnswersLuxFrom() + r.fit->span.lux_min);
  const double outside = r.AnswersLuxFrom() - 1;
  ASSERT_GT(outside, 0);
  Measurement m{0, 0, 600, inside};
  auto answered = Correct(v, m, false);
  ASSERT_TRUE(answered.ok()) << answered.status().ToString();
  EXPECT_FALSE(answered->extrapolated);
  m.lux = outside;
  auto refused = Correct(v, m, false);
  EXPECT_EQ(refused.status().code(), Code::kOutOfRange);
  EXPECT_NE(refused.status().message().find("in lux ("), std::string::npos)
      << refused.status().message();
}

}  // namespace
}  // namespace luxpose
