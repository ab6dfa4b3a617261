// Wire conversions of model versions (wire/model_version.h): round trips field by field,
// every method, infinite and missing values, versions from before, the checks an
// imported version must pass, a trained version, and report samples.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "model/trainer.h"
#include "wire/model_version.h"
#include "wire/wire_test_support.h"

namespace luxpose::wire {
namespace {

using testdata::ExpectSameVersion;
using testdata::Figs;
using testdata::Interval;
using testdata::kInf;

// A fit with the lateral and image spans known, or unbounded (a version from before).
LinearFit FitOf(double intercept, bool spans_known) {
  LinearFit f;
  f.coef = {intercept, 0.1169, -0.3371, 0.76148, -0.02785, 2.5e-4, -1.5e-5};
  f.dropped_features = {"y"};
  f.span = {40, 119.5, 300.25, 900.75};
  if (spans_known) {
    f.span.x_min_mm = -10.5, f.span.x_max_mm = 12.25;
    f.span.y_min_mm = -3, f.span.y_max_mm = 4.5;
    f.span.u_min = -0.035, f.span.u_max = 0.041;
    f.span.v_min = -0.01, f.span.v_max = 0.015;
  }
  f.figures = Figs(15, 2.5);
  return f;
}

Edges Checked() { return {true, {3, 2, 12.5, true, 6.25}, {2, 1, 30, false, 15}}; }

// Fitted with x and y, edges checked; skipped; a fallback fit to infinite lux.
std::vector<RangeModel> Ranges() {
  std::vector<RangeModel> r(3);
  r[0].samples = 15;
  r[0].fit = FitOf(28.77, true);
  r[0].x_fit = FitOf(0.5, true);
  r[0].y_fit = FitOf(-0.25, true);
  r[0].lux_edges = r[0].z_edges = Checked();
  r[1].samples = 4;
  r[1].skipped_reason = "too few samples: 4, needs at least 8";
  r[2].samples = 22;
  r[2].fallback = true;
  r[2].fit = FitOf(22.01, false);
  r[2].z_edges = Checked();
  const LightRanges ranges = *LightRanges::Make({120, 240});
  for (int k = 0; k < 3; ++k) {
    r[k].index = k;
    r[k].lux_lo = ranges.lo(k);
    r[k].lux_hi = ranges.hi(k);
  }
  return r;
}

// One candidate per method, each with other features and boundaries.
std::vector<Candidate> Candidates() {
  const FeatureSet no_lux = FeatureSet().Without(FeatureSet::kLuxFeature);
  const FeatureSet no_x = FeatureSet(true, true).Without(FeatureSet::kXFeature);
  const std::pair<Method, FeatureSet> methods[] = {
      {Method::kSimple, FeatureSet()},
      {Method::kFixed, FeatureSet(true, false)},
      {Method::kAuto, no_x},
      {Method::kFixedFallback, no_lux},
      {Method::kFixedShrunk, FeatureSet(false, true)}};
  std::vector<Candidate> out;
  for (const auto& [method, features] : methods) {
    Candidate c;
    c.method = method;
    c.features = features;
    if (method != Method::kSimple) c.boundaries = {120, 240};
    if (method == Method::kAuto) c.boundaries = {97, 204.5};
    c.shrink = method == Method::kFixedShrunk ? 0.3 : 0;
    const double k = static_cast<int>(method);
    c.in_sample = Figs(41, 2 + k), c.holdout = Figs(41, 3 + k),
    c.nested = Figs(41, 4 + k);
    c.stops = method == Method::kFixed ? 31 : 41;
    c.chosen = c.served = method == Method::kFixedShrunk;
    out.push_back(c);
  }
  return out;
}

std::vector<MethodSummary> Methods() {
  return {
      {Method::kFixed,
       FeatureSet(true, false),
       {120, 240},
       Figs(31, 4.25),
       31,
       "judged on 31 of the 41 stops the others were"},
      {Method::kFixedShrunk, FeatureSet(false, true), {120, 240}, Figs(41, 3.5), 41, ""}};
}

void SetLaterals(ModelVersion& m) {
  m.lateral_x = {true, "x corrected: the runs moved it 80 mm", Figs(41, 0.25),
                 Figs(41, 0.3), Interval()};
  m.lateral_x.interval.scale = {ScaleKind::kConstant, 1.5, 0, 1.5};
  m.lateral_y = {false, "y passes through: the runs moved it 0.1 mm", Figs(41, 0.2),
                 Figs(41, 0.21), IntervalCalibration()};
}

void SetIdentity(ModelVersion& m) {
  m.camera_id = "cam-1";
  m.version = 5;
  m.trained_at_unix = 1'700'000'000;
  m.run_ids = {3, 8};
  m.server_build = "luxpose 0.1.0 (test)";
  m.origin = Origin{"cam-0", 12, "luxpose 0.0.9 (abc1234)", 1'600'000'000, 1'700'000'100};
  m.feature_support = {{"x", true, 80, 0.2, ""},
                       {"y", false, 0.1, 0.21, "y left out: the runs moved it 0.1 mm"},
                       {"z", true, 840, 0.4, ""},
                       {"lux", true, 255, 1.5, ""}};
}

// Every field set, none to its default.
ModelVersion HandBuilt() {
  ModelVersion m;
  SetIdentity(m);
  m.method = Method::kFixedShrunk;
  m.light_ranges = *LightRanges::Make({120, 240});
  m.features = FeatureSet(true, false).Without(FeatureSet::kYFeature);
  m.sample_count = 41;
  m.ranges = Ranges();
  m.simple = FitOf(22.01, true);
  m.raw = Figs(41, 133.385);
  m.ranged = Figs(41, 2.225);
  m.holdout = {"leave-one-stop-out", 41,
               Figs(41, 133.385),    Figs(41, 3.302),
               Figs(36, 4.027),      Figs(41, 3.475)};
  m.candidates = Candidates();
  m.methods = Methods();
  SetLaterals(m);
  m.interval = Interval();
  return m;
}

ModelVersion RoundTrip(const ModelVersion& m) {
  v1::ModelVersion p;
  ToProto(m, {}, &p);
  auto back = FromProto(p);
  EXPECT_TRUE(back.ok()) << back.status().ToString();
  return back.ok() ? *back : ModelVersion();
}

TEST(WireModelVersion, EveryFieldRoundTrips) {
  const ModelVersion m = HandBuilt();
  v1::ModelVersion p;
  ToProto(m, {{"production", 5}, {"shadow", 4}, {"staging", 5}}, &p);
  EXPECT_EQ(std::vector<std::string>(p.aliases().begin(), p.aliases().end()),
            (std::vector<std::string>{"production", "staging"}));
  EXPECT_EQ(p.method(), "fixed-shrunk");
  EXPECT_EQ(p.method_kind(), v1::TRAINING_METHOD_FIXED_SHRUNK);
  EXPECT_EQ(std::vector<std::string>(p.features().begin(), p.features().end()),
            (std::vector<std::string>{"x", "z", "lux", "z2"}));
  ASSERT_EQ(p.ranges_size(), 3);
  EXPECT_TRUE(std::isinf(p.ranges(2).lux_hi()));
  EXPECT_FALSE(p.ranges(1).has_fit());
  EXPECT_FALSE(p.ranges(2).has_lux_low());
  EXPECT_FALSE(p.ranges(2).fit().has_measured_x_min_mm());
  EXPECT_EQ(p.ranges(0).fit().measured_x_max_mm(), 12.25);
  EXPECT_EQ(p.ranges(0).fit().image_y_max(), 0.015);
  EXPECT_EQ(p.origin().version(), 12);
  EXPECT_FALSE(p.lateral_y().has_interval());
  EXPECT_EQ(p.feature_support(1).note(), "y left out: the runs moved it 0.1 mm");
  auto back = FromProto(p);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameVersion(*back, m);
}

TEST(WireModelVersion, EveryMethodRoundTripsByName) {
  const std::pair<Method, const char*> methods[] = {
      {Method::kSimple, "simple"},
      {Method::kFixed, "fixed"},
      {Method::kAuto, "auto"},
      {Method::kFixedFallback, "fixed-fallback"},
      {Method::kFixedShrunk, "fixed-shrunk"}};
  for (const auto& [method, name] : methods) {
    ModelVersion m = HandBuilt();
    m.method = method;
    v1::ModelVersion p;
    ToProto(m, {}, &p);
    EXPECT_EQ(p.method(), name);
    EXPECT_EQ(p.aliases_size(), 0);
    EXPECT_EQ(RoundTrip(m).method, method) << name;
  }
}

// No origin, no lateral fits, no edge checks, unbounded spans, one range to infinity:
// nothing appears on the way back.
TEST(WireModelVersion, EmptyOptionalsStayEmpty) {
  ModelVersion m;
  m.camera_id = "cam-2";
  m.version = 1;
  m.method = Method::kSimple;
  RangeModel only;
  only.lux_hi = kInf;
  only.samples = 41;
  only.fit = FitOf(22.01, false);
  m.ranges = {only};
  m.simple = FitOf(22.01, false);
  const ModelVersion back = RoundTrip(m);
  EXPECT_FALSE(back.origin);
  EXPECT_TRUE(back.light_ranges.boundaries().empty());
  ASSERT_EQ(back.ranges.size(), 1u);
  EXPECT_TRUE(std::isinf(back.ranges[0].lux_hi));
  EXPECT_FALSE(back.ranges[0].x_fit || back.ranges[0].y_fit);
  EXPECT_FALSE(back.ranges[0].lux_edges.checked || back.ranges[0].z_edges.checked);
  EXPECT_FALSE(back.ranges[0].fit->span.LateralKnown());
  EXPECT_FALSE(back.ranges[0].fit->span.ImageKnown());
  EXPECT_TRUE(back.candidates.empty() && back.methods.empty());
  ExpectSameVersion(back, m);
}

// A version from before features, methods and intervals: the published four, the fixed
// method, a constant scale.
TEST(WireModelVersion, AVersionFromBeforeReadsWithTheDefaults) {
  v1::ModelVersion p;
  ToProto(HandBuilt(), {}, &p);
  p.clear_features();
  p.clear_method();
  p.clear_interval();
  p.mutable_ranges(0)->clear_lux_low();  // one end of a check: still checked
  p.mutable_ranges(0)->mutable_fit()->clear_measured_y_max_mm();
  auto back = FromProto(p);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->features, FeatureSet());
  EXPECT_EQ(back->method, Method::kFixed);
  EXPECT_EQ(back->interval.scale.kind, ScaleKind::kConstant);
  EXPECT_TRUE(back->interval.abs_residuals.empty());
  EXPECT_TRUE(back->ranges[0].lux_edges.checked);
  EXPECT_EQ(back->ranges[0].lux_edges.low.reach, 0);
  // One end of a lateral span missing reads as NaN, which CheckVersion refuses.
  EXPECT_TRUE(std::isnan(back->ranges[0].fit->span.y_max_mm));
  EXPECT_EQ(back->ranges[0].fit->span.y_min_mm, -3);
}

using Spoil = void (*)(v1::ModelVersion*);

// Refused, saying why: what an import could not be read as.
TEST(WireModelVersion, FromProtoRefusesWhatItCannotRead) {
  const std::pair<Spoil, const char*> bad[] = {
      {[](v1::ModelVersion* p) { p->set_boundaries_lux(1, 100); }, "strictly ascending"},
      {[](v1::ModelVersion* p) { p->set_method("best"); }, "method 'best' is unknown"},
      {[](v1::ModelVersion* p) { p->add_features("w"); }, "feature 'w' is unknown"},
      {[](v1::ModelVersion* p) { p->mutable_candidates(0)->set_method("?"); },
       "method '?' is unknown"},
      {[](v1::ModelVersion* p) { p->mutable_candidates(4)->set_shrink(-1); },
       "candidates.shrink must be finite"},
      {[](v1::ModelVersion* p) {
         p->mutable_methods(0)->set_not_compared(std::string(513, 'x'));
       },
       "methods.not_compared must be at most 512"},
      {[](v1::ModelVersion* p) { p->set_quarantined("unreadable"); }, "is quarantined"},
      {[](v1::ModelVersion* p) {
         for (int i = 0; i < 257; ++i) p->add_candidates();
       },
       "model.candidates holds 262 entries; accepted: at most 256"},
      {[](v1::ModelVersion* p) {
         p->mutable_lateral_x()->mutable_interval()->set_abs_residuals_mm(0, 99);
       },
       "lateral_x.interval.abs_residuals_mm"}};
  for (const auto& [spoil, says] : bad) {
    v1::ModelVersion p;
    ToProto(HandBuilt(), {}, &p);
    spoil(&p);
    auto refused = FromProto(p);
    ASSERT_FALSE(refused.ok()) << says;
    EXPECT_EQ(refused.status().code(), Code::kInvalidArgument);
    EXPECT_NE(refused.status().message().find(says), std::string::npos)
        << refused.status().message();
  }
}

// Two rails at x = -40 and 40 mm, z 250 to 1030 mm, light 50 to 300 lux; the tracker
// reads z too far, more with distance and light.
std::vector<Sample> TwoRails() {
  std::vector<Sample> out;
  for (int k = 0; k < 80; ++k) {
    Sample s;
    s.true_x_mm = k % 2 ? 40 : -40;
    s.true_z_mm = 250 + 20.0 * (k / 2);
    const double lux = 50 + 250.0 * ((k * 37) % 80) / 79;
    s.measured = {
        1.02 * s.true_x_mm + 0.3 * std::sin(k), 0.2 * std::cos(k),
        s.true_z_mm + 2e-4 * s.true_z_mm * s.true_z_mm + 0.05 * lux + std::sin(3.0 * k),
        lux};
    s.stop = k;
    out.push_back(s);
  }
  return out;
}

// A real training's version, with whatever it chose, comes back the same.
TEST(WireModelVersion, ATrainedVersionRoundTrips) {
  auto trained = TrainModel(TwoRails(), TrainOptions());
  ASSERT_TRUE(trained.ok()) << trained.status().ToString();
  trained->camera_id = "cam-3";
  trained->version = 2;
  EXPECT_FALSE(trained->candidates.empty());
  EXPECT_TRUE(trained->lateral_x.corrected) << trained->lateral_x.note;
  ExpectSameVersion(RoundTrip(*trained), *trained);
}

// What the training predicted for sample i, and the served interval around its
// held-out z: 19 residuals, the 19th at 95%, times the depth scale 0.5 + 0.001 z.
TEST(WireModelVersion, ReportSampleCarriesTheTraceOfItsRow) {
  IntervalCalibration cal;
  for (int r = 1; r <= 19; ++r) cal.abs_residuals.push_back(r);
  cal.count = 19;
  cal.scale = {ScaleKind::kDepth, 0.5, 0.001, 0.1};
  TrainingTrace t{{0, 611}, {0, 612}, {0, 613}, {0, 614}, {0, 2}, {0, 600}, {0, 1}};
  Sample s;
  s.measured = {1, 2, 640.5, 180};
  s.true_z_mm = 605.25;
  s.stop = 17;
  v1::ReportSample p;
  ToProto(s, t, 1, cal, 0.95, &p);
  EXPECT_EQ(p.stop(), 17);
  EXPECT_EQ(p.lux(), 180);
  EXPECT_EQ(p.true_z_mm(), 605.25);
  EXPECT_EQ(p.raw_z_mm(), 640.5);
  EXPECT_EQ(p.simple_z_mm(), 611);
  EXPECT_EQ(p.simple_holdout_z_mm(), 612);
  EXPECT_EQ(p.ranged_z_mm(), 613);
  EXPECT_EQ(p.ranged_holdout_z_mm(), 614);
  EXPECT_EQ(p.ranged_range(), 2);
  EXPECT_EQ(p.served_holdout_z_mm(), 600);
  EXPECT_EQ(p.served_range(), 1);
  EXPECT_DOUBLE_EQ(p.z_lo_mm(), 600 - 19 * 1.1);
  EXPECT_DOUBLE_EQ(p.z_hi_mm(), 600 + 19 * 1.1);
  s.stop.reset();
  v1::ReportSample no_stop;
  ToProto(s, t, 0, cal, 0.95, &no_stop);
  EXPECT_FALSE(no_stop.has_stop());
  EXPECT_EQ(no_stop.served_holdout_z_mm(), 0);
}

}  // namespace
}  // namespace luxpose::wire
