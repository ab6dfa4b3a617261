// The checks every version passes before it serves (trained, imported or read back),
// the quarantined stand-in, and trainings whose figures stay finite on degenerate runs.
#include "model/version_checks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "model/correction.h"
#include "model/test_data.h"
#include "model/trainer.h"

namespace luxpose {
namespace {

using testdata::ActeckRun;
using testdata::Boundaries;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Refused(const ModelVersion& m) {
  Status s = CheckVersion(m);
  EXPECT_EQ(s.code(), Code::kInvalidArgument) << s.ToString();
  return s.message();
}

TEST(CheckVersion, RefusesInconsistentOrNonFiniteVersions) {
  auto trained = TrainModel(ActeckRun(), Boundaries({165, 200}));
  ASSERT_TRUE(trained.ok());
  EXPECT_TRUE(CheckVersion(*trained).ok()) << CheckVersion(*trained).ToString();

  ModelVersion m = *trained;
  m.ranges.pop_back();
  EXPECT_EQ(Refused(m), "model has 2 range models for 3 light ranges");

  m = *trained;
  m.ranges[1].fit->coef.lux = kNaN;
  EXPECT_EQ(Refused(m), "ranges[1].fit coefficients must be finite");

  m = *trained;
  m.ranges[1].fit->coef.lux_z = kInf;
  EXPECT_EQ(Refused(m), "ranges[1].fit coefficients must be finite");

  m = *trained;
  m.ranges[2].fit->span.lux_max = kInf;
  EXPECT_EQ(Refused(m),
            "ranges[2].fit span must be a finite number of magnitude at most 1e9");

  m = *trained;
  std::swap(m.ranges[0].fit->span.z_min_mm, m.ranges[0].fit->span.z_max_mm);
  EXPECT_EQ(Refused(m), "ranges[0].fit trained span is empty (min above max)");

  m = *trained;
  m.ranges[0].fit->span.y_max_mm = kNaN;
  EXPECT_EQ(Refused(m),
            "ranges[0].fit x and y span must be four finite numbers or unset");

  m = *trained;
  std::swap(m.ranges[0].fit->span.x_min_mm, m.ranges[0].fit->span.x_max_mm);
  EXPECT_EQ(Refused(m), "ranges[0].fit x or y span is empty (min above max)");

  m = *trained;
  for (RangeModel& r : m.ranges) r.fit.reset();
  EXPECT_EQ(Refused(m), "model has no fitted light range");

  m = *trained;
  m.simple.coef.intercept = kInf;
  EXPECT_EQ(Refused(m), "simple coefficients must be finite");

  // A range that was skipped at training is not checked.
  m = *trained;
  m.ranges[1].fit.reset();
  EXPECT_TRUE(CheckVersion(m).ok());

  // An export from before x and y spans and image spans were recorded: accepted,
  // checked on lux and z.
  m = *trained;
  for (RangeModel& r : m.ranges) {
    Span& s = r.fit->span;
    s.x_min_mm = s.y_min_mm = s.u_min = s.v_min = -Span::kInf;
    s.x_max_mm = s.y_max_mm = s.u_max = s.v_max = Span::kInf;
  }
  EXPECT_TRUE(CheckVersion(m).ok());
  EXPECT_TRUE(Correct(m, {5000, 33, 600, 180}, false).ok());
  EXPECT_EQ(Correct(*trained, {5000, 33, 600, 180}, false).status().code(),
            Code::kOutOfRange);
}

TEST(CheckVersion, EveryNumberAndEveryListIsChecked) {
  auto trained = TrainModel(ActeckRun(), TrainOptions{});
  ASSERT_TRUE(trained.ok());
  ASSERT_TRUE(CheckVersion(*trained).ok()) << CheckVersion(*trained).ToString();
  ASSERT_FALSE(trained->candidates.empty());
  ASSERT_FALSE(trained->interval.abs_residuals.empty());
  struct Case {
    const char* field;
    void (*mutate)(ModelVersion&);
  };
  const Case cases[] = {
      {"holdout.nested.mae_mm", [](ModelVersion& m) { m.holdout.nested.mae_mm = kNaN; }},
      {"raw.r2", [](ModelVersion& m) { m.raw.r2 = kNaN; }},
      {"candidates.holdout.mae_mm",
       [](ModelVersion& m) { m.candidates[0].holdout.mae_mm = kInf; }},
      {"candidates.shrink", [](ModelVersion& m) { m.candidates[0].shrink = -1; }},
      {"candidates", [](ModelVersion& m) { m.candidates.resize(300); }},
      {"interval.abs_residuals_mm",
       [](ModelVersion& m) { m.interval.abs_residuals.back() = kNaN; }},
      {"interval.abs_residuals_mm",
       [](ModelVersion& m) {
         for (double& r : m.interval.abs_residuals) r = 0;
       }},
      {"interval.score_rms_mm", [](ModelVersion& m) { m.interval.score_rms = kInf; }},
      {"interval.coverage", [](ModelVersion& m) { m.interval.coverage = 1.5; }},
      {"interval.scale", [](ModelVersion& m) { m.interval.scale.slope = kNaN; }},
      {"server_build",
       [](ModelVersion& m) { m.server_build = std::string(1 << 20, 'b'); }},
      {"origin.camera_id",
       [](ModelVersion& m) {
         m.origin = Origin{std::string(100'000, 'c'), 1, "", 0, 0};
       }},
      {"ranges[0].fit.dropped_features",
       [](ModelVersion& m) { m.ranges[0].fit->dropped_features = {"w"}; }},
      {"lateral_x.interval.abs_residuals_mm",
       [](ModelVersion& m) {
         m.lateral_x.interval = m.interval;
         m.lateral_x.interval.abs_residuals.front() = kNaN;
       }},
  };
  for (const Case& c : cases) {
    ModelVersion m = *trained;
    c.mutate(m);
    std::string message = Refused(m);
    EXPECT_EQ(message.rfind(c.field, 0), 0u) << c.field << ": " << message;
    EXPECT_LE(message.size(), 200u) << message;
  }
}

TEST(CheckVersion, EveryMethodTrainsASoundVersion) {
  for (Method method : {Method::kSimple, Method::kFixed, Method::kAuto,
                        Method::kFixedFallback, Method::kFixedShrunk}) {
    TrainOptions o;
    o.light_ranges = *LightRanges::Make({165, 200});
    o.method = method;
    auto trained = TrainModel(ActeckRun(), o);
    ASSERT_TRUE(trained.ok()) << MethodName(method) << ": "
                              << trained.status().ToString();
    EXPECT_TRUE(CheckVersion(*trained).ok())
        << MethodName(method) << ": " << CheckVersion(*trained).ToString();
  }
}

TEST(CheckVersion, ARangeNoSampleFellInServesNothingRatherThanAnInfiniteSpan) {
  // The bundled run's light ends at 250 lux: a range [300, inf) holds no sample.
  for (Method method : {Method::kFixedFallback, Method::kFixedShrunk, Method::kFixed}) {
    TrainOptions o;
    o.light_ranges = *LightRanges::Make({165, 300});
    o.method = method;
    auto trained = TrainModel(ActeckRun(), o);
    ASSERT_TRUE(trained.ok()) << MethodName(method) << ": "
                              << trained.status().ToString();
    EXPECT_TRUE(CheckVersion(*trained).ok())
        << MethodName(method) << ": " << CheckVersion(*trained).ToString();
    EXPECT_FALSE(trained->ranges[2].fit.has_value()) << MethodName(method);
    EXPECT_EQ(Correct(*trained, {-12, 33, 500, 310}, false).status().code(),
              Code::kFailedPrecondition);
  }
}

TEST(CheckVersion, IdenticalSamplesGiveAFiniteRSquaredOrAClearRefusal) {
  std::vector<Sample> same(40, ActeckRun()[10]);
  for (size_t i = 0; i < same.size(); ++i) same[i].stop = static_cast<int>(i);
  TrainOptions o;
  o.light_ranges = LightRanges();
  auto trained = TrainModel(same, o);
  // One true position: nothing can be held out, and TrainModel says so.
  ASSERT_FALSE(trained.ok());
  EXPECT_EQ(trained.status().code(), Code::kFailedPrecondition);
  EXPECT_NE(trained.status().message().find("one true position"), std::string::npos)
      << trained.status().message();
  // Truths that do not vary leave R² undefined: reported 0, never NaN.
  FigureSums sums;
  for (size_t i = 0; i < same.size(); ++i) sums.Add(500 + 0.1 * (i % 3), 500, 520);
  EXPECT_EQ(sums.Get().r2, 0);
}

TEST(Quarantined, KeepsTheIdentityAndServesNothing) {
  auto trained = TrainModel(ActeckRun(), Boundaries({165, 200}));
  ASSERT_TRUE(trained.ok());
  ModelVersion sound = *trained;
  sound.camera_id = "acteck";
  sound.version = 7;
  sound.run_ids = {3, 4};
  ModelVersion q = Quarantined(sound, "stored version 7 has malformed details: x");
  EXPECT_EQ(q.camera_id, "acteck");
  EXPECT_EQ(q.version, 7);
  EXPECT_EQ(q.run_ids, sound.run_ids);
  EXPECT_EQ(q.ranges.size(), q.light_ranges.count());
  EXPECT_EQ(q.quarantined, "stored version 7 has malformed details: x");
  Status s = Correct(q, {-12, 33, 500, 180}, true).status();
  EXPECT_EQ(s.code(), Code::kFailedPrecondition);
  EXPECT_NE(s.message().find("quarantined"), std::string::npos) << s.message();
  EXPECT_EQ(s.reason(), "VERSION_QUARANTINED");
  EXPECT_EQ(Quarantined(sound, std::string(5000, 'r')).quarantined.size(), 512u);
}

}  // namespace
}  // namespace luxpose
