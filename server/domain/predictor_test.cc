// Predictor on a real SQLite store: answers inside the trained domain with the version
// an alias names, refusals with a reason a client can switch on, and choices of model
// that do not hold.
#include "server/domain/predictor.h"

#include <gtest/gtest.h>

#include <cmath>

#include "server/domain/test_support.h"

namespace luxpose::server {
namespace {

class PredictorTest : public DomainTest {
 protected:
  void SetUp() override { ASSERT_NE(Calibrated("cam-1"), nullptr); }
};

TEST_F(PredictorTest, InsideTheRunItAnswersWithProductionNearTheTruth) {
  auto out = predictor_.Predict("cam-1", InsideTheRun(), {}, false);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->version, 1);
  // Stop 15 of the bundled run is at true z 420 mm; the tracker read 547 mm.
  EXPECT_NEAR(out->correction.z_mm, 420, 10);
  EXPECT_TRUE(out->correction.has_interval);
  EXPECT_LE(out->correction.z_lo_mm, out->correction.z_mm);
}

TEST_F(PredictorTest, BeyondTheTestedDepthItRefusesWithItsReason) {
  Measurement far = InsideTheRun();
  far.z_mm = 5000;
  Status s = predictor_.Predict("cam-1", far, {}, false).status();
  EXPECT_EQ(s.code(), Code::kOutOfRange);
  EXPECT_EQ(s.reason(), "OUTSIDE_DEPTH_SPAN");
  // The way out, in the words of luxpose's tools, ends the message.
  const std::string hint =
      "; luxposectl plan says which runs cover it; set allow_extrapolation to answer "
      "anyway";
  ASSERT_GE(s.message().size(), hint.size());
  EXPECT_EQ(s.message().substr(s.message().size() - hint.size()), hint) << s.message();
}

TEST_F(PredictorTest, ARefusalOtherThanOutsideGetsNoHint) {
  Measurement bad = InsideTheRun();
  bad.lux = -1;
  Status s = predictor_.Predict("cam-1", bad, {}, false).status();
  EXPECT_EQ(s.reason(), "INVALID_MEASUREMENT");
  EXPECT_EQ(s.message().find("allow_extrapolation"), std::string::npos) << s.message();
}

TEST_F(PredictorTest, AChoiceOfModelMustNameOneThatIsThere) {
  EXPECT_EQ(predictor_.Predict("cam-1", InsideTheRun(), {7, ""}, false).status().code(),
            Code::kNotFound);
  EXPECT_EQ(
      predictor_.Predict("cam-1", InsideTheRun(), {0, "shadow"}, false).status().code(),
      Code::kNotFound);
  EXPECT_EQ(predictor_.Predict("cam-1", InsideTheRun(), {1, kProductionAlias}, false)
                .status()
                .code(),
            Code::kInvalidArgument);
  EXPECT_EQ(predictor_.Predict("nobody", InsideTheRun(), {}, false).status().code(),
            Code::kNotFound);
  auto pinned = predictor_.Predict("cam-1", InsideTheRun(), {1, ""}, false);
  ASSERT_TRUE(pinned.ok()) << pinned.status().ToString();
  EXPECT_EQ(pinned->version, 1);
}

TEST_F(PredictorTest, AnInvalidMeasurementIsAnInvalidArgument) {
  Measurement bad = InsideTheRun();
  bad.lux = std::nan("");
  EXPECT_EQ(predictor_.Predict("cam-1", bad, {}, false).status().code(),
            Code::kInvalidArgument);
}

TEST_F(PredictorTest, ACameraWithoutAVersionIsAFailedPrecondition) {
  Register("cam-2");
  EXPECT_EQ(predictor_.Predict("cam-2", InsideTheRun(), {}, false).status().code(),
            Code::kFailedPrecondition);
}

}  // namespace
}  // namespace luxpose::server
