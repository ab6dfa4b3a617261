// Features (model/features.h): lateral x corrected only where runs move it, z² chosen
// where the error is quadratic, feature sets parsed.
#include "model/features.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "model/correction.h"
#include "model/trainer.h"

namespace luxpose {
namespace {

// A run that moves the marker along x gets x corrected; one that does not passes x
// through and says so.
TEST(Lateral, XIsCorrectedOnlyWhenTheRunsMoveIt) {
  std::vector<Sample> samples;
  for (int i = 0; i < 40; ++i) {
    Sample s;
    s.true_x_mm = -100 + 5.0 * i;
    s.true_z_mm = 300 + 10.0 * ((i * 7) % 40);
    double lux = 60 + 4.0 * ((i * 3) % 40);
    // The tracker overreads x by 8% plus an offset growing with distance.
    s.measured = {1.08 * s.true_x_mm + 0.01 * s.true_z_mm + 0.2 * std::sin(i), 0,
                  1.2 * s.true_z_mm + 0.1 * lux + 0.5 * std::cos(i), lux};
    samples.push_back(s);
  }
  TrainOptions o;
  o.light_ranges = LightRanges();
  auto model = TrainModel(samples, o);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_TRUE(model->lateral_x.corrected) << model->lateral_x.note;
  EXPECT_FALSE(model->lateral_y.corrected);
  EXPECT_NE(model->lateral_y.note.find("passes through"), std::string::npos);
  EXPECT_LT(model->lateral_x.holdout.mae_mm, 0.5);
  EXPECT_GT(model->lateral_x.holdout.reduction_pct, 90);
  auto c = Correct(*model, samples[10].measured, false);
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE(c->x_corrected);
  EXPECT_FALSE(c->y_corrected);
  EXPECT_NEAR(c->x_mm, samples[10].true_x_mm, 1.0);
  EXPECT_EQ(c->y_mm, samples[10].measured.y_mm);
  // x gets its own interval, calibrated on its held-out residuals; y none.
  EXPECT_EQ(model->lateral_x.interval.count, 40u);
  EXPECT_GE(model->lateral_x.interval.coverage,
            model->lateral_x.interval.required_coverage);
  EXPECT_TRUE(c->has_x_interval);
  EXPECT_FALSE(c->has_y_interval);
  EXPECT_LT(c->x_lo_mm, c->x_mm);
  EXPECT_GT(c->x_hi_mm, c->x_mm);
  EXPECT_GT(c->x_sd_mm, 0);
  EXPECT_LT(c->x_hi_mm - c->x_lo_mm, 4.0);  // x held out to well under 0.5 mm MAE
  EXPECT_LE(samples[10].true_x_mm, c->x_hi_mm + 1.0);
}

// z² earns its place where the tracker's error grows with the square of the distance.
TEST(Features, SquareOfDistanceIsChosenWhenTheErrorIsQuadratic) {
  std::vector<Sample> samples;
  for (int i = 0; i < 60; ++i) {
    Sample s;
    s.true_z_mm = 250 + 10.0 * i;
    double lux = 50 + 3.0 * ((i * 7) % 60);
    s.measured = {0.3 * std::sin(i), 0.3 * std::cos(i),
                  s.true_z_mm + 4e-4 * s.true_z_mm * s.true_z_mm + 0.3 * std::sin(3 * i),
                  lux};
    samples.push_back(s);
  }
  TrainOptions o;
  o.light_ranges = LightRanges();
  o.method = Method::kSimple;
  auto model = TrainModel(samples, o);
  ASSERT_TRUE(model.ok());
  EXPECT_TRUE(model->features.Uses(4)) << model->features.ToString();
  EXPECT_LT(model->holdout.ranged.mae_mm, 0.5 * model->holdout.simple.mae_mm);
  EXPECT_EQ(FeatureSet::Parse("x,y,z")->ToString(), "x,y,z");  // lux left out
  EXPECT_FALSE(FeatureSet::Parse("x,y,lux").ok());             // never without z
  EXPECT_FALSE(FeatureSet::Parse("z,z").ok());
  EXPECT_FALSE(FeatureSet::Parse("x,y,z,lux,w").ok());
  EXPECT_EQ(FeatureSet::Parse("x,y,z,lux,lux_z")->ToString(), "x,y,z,lux,lux_z");
}

}  // namespace
}  // namespace luxpose
