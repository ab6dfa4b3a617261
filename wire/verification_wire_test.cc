// Wire conversions of answers (wire/prediction.h, wire/verification.h): predictions,
// verifications and their responses, drift, report history and paired comparisons.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "wire/prediction.h"
#include "wire/verification.h"

namespace luxpose::wire {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A correction in the last light range (to infinite lux), with every interval.
Correction Corrected() {
  Correction c;
  c.x_mm = 1.25, c.y_mm = -2.5, c.z_mm = 471;
  c.x_corrected = true;
  c.has_interval = true;
  c.confidence = 0.95;
  c.z_lo_mm = 466, c.z_hi_mm = 476, c.z_sd_mm = 2.5;
  c.has_x_interval = true;
  c.x_lo_mm = 0.25, c.x_hi_mm = 2.25, c.x_sd_mm = 0.5;
  c.has_y_interval = true;
  c.y_lo_mm = -3.5, c.y_hi_mm = -1.5, c.y_sd_mm = 0.75;
  c.range = 2;
  c.lux_lo = 200, c.lux_hi = kInf;
  c.extrapolated = true;
  return c;
}

TEST(WirePrediction, CorrectionSetsEveryField) {
  v1::Prediction p;
  ToProto(Corrected(), 5, {1.5, -2.5, 480.25, 210}, &p);
  EXPECT_EQ(std::vector<double>({p.x_mm(), p.y_mm(), p.z_mm()}),
            std::vector<double>({1.25, -2.5, 471}));
  EXPECT_EQ(p.measured().z_mm(), 480.25);
  EXPECT_EQ(p.measured().lux(), 210);
  EXPECT_EQ(p.range(), 2);
  EXPECT_EQ(p.range_lux_lo(), 200);
  EXPECT_TRUE(std::isinf(p.range_lux_hi()));
  EXPECT_EQ(p.version(), 5);
  EXPECT_TRUE(p.extrapolated());
  EXPECT_TRUE(p.x_corrected());
  EXPECT_FALSE(p.y_corrected());
  EXPECT_EQ(std::vector<double>({p.z_lo_mm(), p.z_hi_mm(), p.confidence(), p.z_sd_mm()}),
            std::vector<double>({466, 476, 0.95, 2.5}));
  EXPECT_EQ(std::vector<double>({p.x_lo_mm(), p.x_hi_mm(), p.x_sd_mm()}),
            std::vector<double>({0.25, 2.25, 0.5}));
  EXPECT_EQ(std::vector<double>({p.y_lo_mm(), p.y_hi_mm(), p.y_sd_mm()}),
            std::vector<double>({-3.5, -1.5, 0.75}));
}

// Intervals the correction does not have stay unset: confidence 0 means none.
TEST(WirePrediction, NoIntervalLeavesTheIntervalFieldsUnset) {
  Correction c = Corrected();
  c.has_interval = c.has_x_interval = c.has_y_interval = false;
  v1::Prediction p;
  ToProto(c, 5, {1.5, -2.5, 480.25, 210}, &p);
  EXPECT_EQ(p.confidence(), 0);
  EXPECT_EQ(std::vector<double>({p.z_lo_mm(), p.z_hi_mm(), p.z_sd_mm(), p.x_lo_mm(),
                                 p.x_sd_mm(), p.y_hi_mm(), p.y_sd_mm()}),
            std::vector<double>(7, 0));
  EXPECT_EQ(p.z_mm(), 471);
}

TEST(WirePrediction, MarkerPredictionMeasuresThePoseAtTheFramesLux) {
  vision::MarkerPose pose;
  pose.id = 7;
  pose.x_mm = -12.5, pose.y_mm = 30.25, pose.z_mm = 480.5;
  pose.tracked = true;
  v1::MarkerPrediction p;
  ToProto(pose, Corrected(), 3, 185.5, &p);
  EXPECT_EQ(p.detection().id(), 7);
  EXPECT_TRUE(p.detection().tracked());
  EXPECT_EQ(p.detection().z_mm(), 480.5);
  const v1::Measurement& m = p.prediction().measured();
  EXPECT_EQ(std::vector<double>({m.x_mm(), m.y_mm(), m.z_mm(), m.lux()}),
            std::vector<double>({-12.5, 30.25, 480.5, 185.5}));
  EXPECT_EQ(p.prediction().z_mm(), 471);
  EXPECT_EQ(p.prediction().version(), 3);
}

// The optional truths keep their presence: true x 0 is set, true y is missing.
TEST(WireVerification, RequestFromProtoKeepsTheOptionalTruths) {
  v1::VerifyRequest req;
  req.set_camera_id("cam-1");
  req.mutable_measurement()->set_z_mm(480.25);
  req.mutable_measurement()->set_lux(210);
  req.set_true_z_mm(470.5);
  req.set_true_x_mm(0);
  req.set_timestamp_us(2'000'000);
  const Verification v = FromProto(req);
  EXPECT_EQ(v.camera_id, "cam-1");
  EXPECT_EQ(v.measured.z_mm, 480.25);
  EXPECT_EQ(v.measured.lux, 210);
  EXPECT_EQ(v.true_z_mm, 470.5);
  EXPECT_EQ(v.true_x_mm, std::optional<double>(0));
  EXPECT_FALSE(v.true_y_mm);
  EXPECT_EQ(v.measured_at_us, 2'000'000);
  EXPECT_EQ(v.id, 0);
  EXPECT_TRUE(v.answers.empty());
}

// Answered by production (its interval holds the truth), refused by shadow, answered by
// staging without a correction to show, and by canary without an interval.
Verification Verified() {
  Verification v;
  v.id = 77;
  v.camera_id = "cam-1";
  v.measured = {1.5, -2.5, 480.25, 210};
  v.true_z_mm = 470.5;
  v.true_x_mm = 1.0;
  v.measured_at_us = 2'000'000;
  v.answers = {{"production", 3, true, "", 1.25, -2.5, 471, true, 466, 476, false, ""},
               {.alias = "shadow",
                .version = 4,
                .refusal = "lux 210 is outside 40..200",
                .refusal_reason = ""},
               {"staging", 5, true, "", 0, 0, 470, true, 469, 471, false, ""},
               {"canary", 6, true, "", 0.5, 0, 480.5, false, 0, 0, false, ""}};
  return v;
}

TEST(WireVerification, ResponseCarriesEveryAnswerAndItsErrors) {
  Correction canary = Corrected();
  canary.z_mm = 480.5;
  v1::VerifyResponse p;
  ToProto(Verified(), {Corrected(), std::nullopt, std::nullopt, canary}, &p);
  EXPECT_EQ(p.verification_id(), 77);
  EXPECT_EQ(p.measured_at_us(), 2'000'000);
  ASSERT_EQ(p.answers_size(), 4);
  const v1::VerifyAnswer& production = p.answers(0);
  EXPECT_EQ(production.alias(), "production");
  EXPECT_EQ(production.version(), 3);
  EXPECT_TRUE(production.answered());
  EXPECT_EQ(production.prediction().version(), 3);
  EXPECT_EQ(production.prediction().measured().z_mm(), 480.25);
  EXPECT_EQ(production.z_error_mm(), 0.5);
  EXPECT_TRUE(production.covered());
  EXPECT_EQ(production.x_error_mm(), 0.25);
  EXPECT_FALSE(production.has_y_error_mm());
  const v1::VerifyAnswer& shadow = p.answers(1);
  EXPECT_FALSE(shadow.answered());
  EXPECT_EQ(shadow.refusal(), "lux 210 is outside 40..200");
  EXPECT_FALSE(shadow.has_prediction());
  EXPECT_FALSE(shadow.has_x_error_mm());
  EXPECT_FALSE(p.answers(2).has_prediction());  // answered, no correction given
  EXPECT_EQ(p.answers(2).z_error_mm(), 0);
  EXPECT_EQ(p.answers(3).z_error_mm(), 10);
  EXPECT_FALSE(p.answers(3).covered());  // no interval
  // Fewer corrections than answers: the rest have none.
  v1::VerifyResponse bare;
  ToProto(Verified(), {}, &bare);
  ASSERT_EQ(bare.answers_size(), 4);
  for (const v1::VerifyAnswer& a : bare.answers()) EXPECT_FALSE(a.has_prediction());
  EXPECT_TRUE(bare.answers(0).answered());
}

TEST(WireVerification, DriftSetsEveryField) {
  VersionDrift d;
  d.version = 3;
  d.alias = "production";
  d.verifications = 40, d.answered = 38;
  d.live_mae_mm = 3.5, d.nested_mae_mm = 2.5, d.live_to_nested = 1.4;
  d.live_coverage = 0.9, d.with_interval = 30;
  d.verified = {50, 260, 310, 990};
  d.trained = {40, 250, 300, 1000};
  d.outside_lux = 2;
  d.first_at_us = 1'000'000, d.last_at_us = 9'000'000;
  v1::VersionDrift p;
  ToProto(d, &p);
  EXPECT_EQ(p.version(), 3);
  EXPECT_EQ(p.alias(), "production");
  EXPECT_EQ(p.verifications(), 40);
  EXPECT_EQ(p.answered(), 38);
  EXPECT_EQ(std::vector<double>({p.live_mae_mm(), p.nested_mae_mm(), p.live_to_nested(),
                                 p.live_coverage()}),
            std::vector<double>({3.5, 2.5, 1.4, 0.9}));
  EXPECT_EQ(p.with_interval(), 30);
  EXPECT_EQ(std::vector<double>({p.lux_min(), p.lux_max(), p.z_min_mm(), p.z_max_mm()}),
            std::vector<double>({50, 260, 310, 990}));
  EXPECT_EQ(std::vector<double>({p.trained_lux_min(), p.trained_lux_max(),
                                 p.trained_z_min_mm(), p.trained_z_max_mm()}),
            std::vector<double>({40, 250, 300, 1000}));
  EXPECT_EQ(p.outside_lux(), 2);
  EXPECT_EQ(p.first_at_us(), 1'000'000);
  EXPECT_EQ(p.last_at_us(), 9'000'000);
}

// One entry per version: a version on two aliases is listed once, by its first alias.
TEST(WireVerification, ReportHistoryHasOneEntryPerVersion) {
  Verification v = Verified();
  v.answers.push_back(
      {"production-copy", 3, true, "", 0, 0, 400, true, 399, 401, false, ""});
  v.answers[1].has_interval = true;  // a refusal has no interval, whatever it holds
  google::protobuf::RepeatedPtrField<v1::ReportVerification> out;
  ToProto(v, &out);
  ASSERT_EQ(out.size(), 4);
  EXPECT_EQ(out[0].alias(), "production");
  EXPECT_EQ(out[0].version(), 3);
  EXPECT_EQ(out[0].measured_at_us(), 2'000'000);
  EXPECT_TRUE(out[0].answered());
  EXPECT_EQ(out[0].z_error_mm(), 0.5);
  EXPECT_TRUE(out[0].has_interval());
  EXPECT_TRUE(out[0].covered());
  EXPECT_FALSE(out[1].answered());
  EXPECT_FALSE(out[1].has_interval());
  EXPECT_FALSE(out[1].covered());
  EXPECT_EQ(out[1].z_error_mm(), 0);
  EXPECT_EQ(out[2].z_error_mm(), -0.5);
  EXPECT_TRUE(out[2].covered());  // 469..471 holds 470.5
  EXPECT_EQ(out[3].version(), 6);
  EXPECT_EQ(out[3].z_error_mm(), 10);
  EXPECT_FALSE(out[3].has_interval());
  EXPECT_FALSE(out[3].covered());
}

PairedComparison Compared(PairedVerdict verdict) {
  PairedComparison c;
  c.baseline = {3, 3.4, 0.6, 5};
  c.candidate = {4, 1.3, std::nan(""), 0};
  c.verifications = 6, c.pairs = 5;
  c.mean_difference_mm = -2.1, c.difference_se_mm = 0.5;
  c.difference_lo_mm = -3.5, c.difference_hi_mm = -0.7;
  c.candidate_closer = 4, c.baseline_closer = 0, c.ties = 1;
  c.verdict = verdict;
  return c;
}

TEST(WireVerification, ComparisonSetsEveryFieldForEveryVerdict) {
  const std::pair<PairedVerdict, v1::CompareVerdict> verdicts[] = {
      {PairedVerdict::kTooFew, v1::COMPARE_VERDICT_TOO_FEW},
      {PairedVerdict::kUndecided, v1::COMPARE_VERDICT_UNDECIDED},
      {PairedVerdict::kCandidateBetter, v1::COMPARE_VERDICT_CANDIDATE_BETTER},
      {PairedVerdict::kBaselineBetter, v1::COMPARE_VERDICT_BASELINE_BETTER}};
  for (const auto& [verdict, wire_verdict] : verdicts) {
    v1::CompareResponse p;
    ToProto(Compared(verdict), &p);
    EXPECT_EQ(p.verdict(), wire_verdict);
    EXPECT_EQ(p.baseline().version(), 3);
    EXPECT_EQ(p.baseline().mae_mm(), 3.4);
    EXPECT_EQ(p.baseline().coverage(), 0.6);
    EXPECT_EQ(p.baseline().with_interval(), 5);
    EXPECT_TRUE(p.baseline().alias().empty());  // the caller's
    EXPECT_EQ(p.candidate().version(), 4);
    EXPECT_TRUE(std::isnan(p.candidate().coverage()));
    EXPECT_EQ(p.verifications(), 6);
    EXPECT_EQ(p.pairs(), 5);
    EXPECT_EQ(std::vector<double>({p.mean_difference_mm(), p.difference_se_mm(),
                                   p.difference_lo_mm(), p.difference_hi_mm()}),
              std::vector<double>({-2.1, 0.5, -3.5, -0.7}));
    EXPECT_EQ(p.candidate_closer(), 4);
    EXPECT_EQ(p.baseline_closer(), 0);
    EXPECT_EQ(p.ties(), 1);
  }
}

}  // namespace
}  // namespace luxpose::wire
