// RetrainOptionsOf (model/retrain.h): a version retrains to the same choices and fits.
#include "model/retrain.h"

#include <gtest/gtest.h>

#include <utility>
#include <vector>

#include "common/status.h"
#include "model/interval.h"
#include "model/test_data.h"
#include "model/trainer.h"

namespace luxpose {
namespace {

using testdata::ActeckRun;
using testdata::Boundaries;

void ExpectSameFits(const ModelVersion& a, const ModelVersion& b) {
  EXPECT_EQ(a.method, b.method);
  EXPECT_EQ(a.features, b.features);
  EXPECT_EQ(a.light_ranges.boundaries(), b.light_ranges.boundaries());
  ASSERT_EQ(a.ranges.size(), b.ranges.size());
  for (size_t k = 0; k < a.ranges.size(); ++k) {
    ASSERT_EQ(a.ranges[k].fit.has_value(), b.ranges[k].fit.has_value());
    if (!a.ranges[k].fit) continue;
    const Coefficients& x = a.ranges[k].fit->coef;
    const Coefficients& y = b.ranges[k].fit->coef;
    for (auto [u, v] : {std::pair{x.intercept, y.intercept},
                        {x.x, y.x},
                        {x.y, y.y},
                        {x.z, y.z},
                        {x.lux, y.lux},
                        {x.z2, y.z2},
                        {x.lux_z, y.lux_z}})
      EXPECT_EQ(u, v) << "range " << k;
  }
  EXPECT_EQ(a.interval.abs_residuals, b.interval.abs_residuals);
}

// A version trained with every choice left open retrains to the same choices and
// coefficients; so does one whose method and features were forced.
TEST(RetrainOptionsOf, RetrainsToTheSameCoefficients) {
  auto samples = ActeckRun();
  TrainOptions open;
  open.light_ranges = *LightRanges::Make({165, 200});
  open.confidence = 0.9;
  for (const TrainOptions& o : {open, Boundaries({165, 200})}) {
    auto trained = TrainModel(samples, o);
    ASSERT_TRUE(trained.ok()) << trained.status().ToString();
    auto options = RetrainOptionsOf(*trained, o.min_samples_per_range);
    ASSERT_TRUE(options.ok()) << options.status().ToString();
    EXPECT_EQ(options->light_ranges.boundaries(), std::vector<double>({165, 200}));
    EXPECT_EQ(options->confidence, o.confidence);
    EXPECT_EQ(options->method.has_value(), o.method.has_value());
    EXPECT_EQ(options->features.has_value(), o.features.has_value());
    auto again = TrainModel(samples, *options);
    ASSERT_TRUE(again.ok()) << again.status().ToString();
    ExpectSameFits(*trained, *again);
  }
}

// A version without candidates (an older one) forces its own ranges, method and
// features; one without an interval gets the default confidence.
TEST(RetrainOptionsOf, OlderVersionForcesWhatItServes) {
  auto trained = TrainModel(ActeckRun(), Boundaries({165, 200}));
  ASSERT_TRUE(trained.ok());
  ModelVersion old = *trained;
  old.candidates.clear();
  old.interval = IntervalCalibration();
  auto options = RetrainOptionsOf(old, 9);
  ASSERT_TRUE(options.ok()) << options.status().ToString();
  EXPECT_EQ(options->min_samples_per_range, 9u);
  EXPECT_EQ(options->confidence, kDefaultConfidence);
  EXPECT_EQ(options->light_ranges.boundaries(), std::vector<double>({165, 200}));
  EXPECT_EQ(options->method, Method::kFixed);
  EXPECT_EQ(options->features, FeatureSet());

  ModelVersion bad = *trained;
  for (Candidate& c : bad.candidates) c.boundaries = {200, 165};
  auto refused = RetrainOptionsOf(bad, 8);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), Code::kInvalidArgument);
}

}  // namespace
}  // namespace luxpose
