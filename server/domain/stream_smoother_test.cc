// StreamSmoother and FrameSmoother: the One Euro smoothing of streamed answers, its
// checks, and one filter per tracked marker that restarts when the marker is lost.
#include "server/domain/stream_smoother.h"

#include <gtest/gtest.h>

#include <initializer_list>
#include <utility>

namespace luxpose::server {
namespace {

PredictOutcome Answer(double z) {
  PredictOutcome p;
  p.correction.x_mm = 1;
  p.correction.y_mm = 2;
  p.correction.z_mm = z;
  return p;
}

SmoothingParams Params() {
  SmoothingParams f;
  f.min_cutoff_hz = 1;
  return f;
}

TEST(StreamSmootherTest, WithoutParametersAnswersPassUnchanged) {
  StreamSmoother smoother;
  PredictOutcome p = Answer(500);
  ASSERT_TRUE(smoother.Apply(nullptr, 0, false, p).ok());
  EXPECT_EQ(p.correction.z_mm, 500);
  EXPECT_FALSE(p.filtered);
}

TEST(StreamSmootherTest, AJumpIsSmoothedAndTheCorrectionKept) {
  StreamSmoother smoother;
  SmoothingParams params = Params();
  PredictOutcome first = Answer(500);
  ASSERT_TRUE(smoother.Apply(&params, 1'000'000, false, first).ok());
  EXPECT_EQ(first.correction.z_mm, 500);  // the first observation starts the filter
  PredictOutcome jump = Answer(520);
  jump.correction.has_interval = true;
  jump.correction.z_lo_mm = 510;
  jump.correction.z_hi_mm = 530;
  ASSERT_TRUE(smoother.Apply(nullptr, 1'033'000, false, jump).ok());
  EXPECT_TRUE(jump.filtered);
  EXPECT_EQ(jump.unfiltered_z_mm, 520);
  EXPECT_GT(jump.correction.z_mm, 500);
  EXPECT_LT(jump.correction.z_mm, 520);
  // The interval moves with z.
  EXPECT_DOUBLE_EQ(jump.correction.z_hi_mm - jump.correction.z_lo_mm, 20);
  EXPECT_DOUBLE_EQ(jump.correction.z_lo_mm, jump.correction.z_mm - 10);
}

TEST(StreamSmootherTest, AResetStartsAgainFromTheRequest) {
  StreamSmoother smoother;
  SmoothingParams params = Params();
  PredictOutcome a = Answer(500);
  ASSERT_TRUE(smoother.Apply(&params, 1'000'000, false, a).ok());
  PredictOutcome b = Answer(600);
  ASSERT_TRUE(smoother.Apply(nullptr, 1'033'000, true, b).ok());
  EXPECT_EQ(b.correction.z_mm, 600);
  PredictOutcome c = Answer(700);  // a gap beyond reset_after_ms restarts it too
  ASSERT_TRUE(smoother.Apply(nullptr, 3'000'000, false, c).ok());
  EXPECT_EQ(c.correction.z_mm, 700);
}

TEST(StreamSmootherTest, BadParametersAndTimestampsAreRefusedAndChangeNothing) {
  SmoothingParams bad = Params();
  bad.beta = -1;
  EXPECT_EQ(StreamSmoother::Check(bad).code(), Code::kInvalidArgument);
  EXPECT_EQ(StreamSmoother::Check(bad).reason(), "INVALID_FILTER");
  StreamSmoother smoother;
  SmoothingParams params = Params();
  PredictOutcome a = Answer(500);
  ASSERT_TRUE(smoother.Apply(&params, 2'000'000, false, a).ok());
  PredictOutcome b = Answer(510);
  Status s = smoother.Apply(nullptr, 2'000'000, false, b);
  EXPECT_EQ(s.code(), Code::kInvalidArgument);
  EXPECT_EQ(s.reason(), "TIMESTAMP_NOT_INCREASING");
  EXPECT_NE(s.message().find("timestamps must increase"), std::string::npos);
  EXPECT_EQ(b.correction.z_mm, 510);
  EXPECT_FALSE(b.filtered);
}

FramePrediction Frame(std::initializer_list<std::pair<int, double>> markers) {
  FramePrediction f;
  for (const auto& [id, z] : markers) {
    MarkerCorrection m;
    m.pose.id = id;
    m.outcome = Answer(z);
    f.markers.push_back(m);
  }
  return f;
}

TEST(FrameSmootherTest, EachMarkerHasItsOwnFilterRestartedWhenLost) {
  FrameSmoother smoother;
  SmoothingParams params = Params();
  auto f1 = Frame({{1, 500}, {2, 800}});
  ASSERT_TRUE(smoother.Apply(&params, 1'000'000, f1).ok());
  auto f2 = Frame({{1, 520}});  // marker 2 lost
  ASSERT_TRUE(smoother.Apply(nullptr, 1'033'000, f2).ok());
  EXPECT_LT(f2.markers[0].outcome.correction.z_mm, 520);
  auto f3 = Frame({{1, 520}, {2, 900}});
  ASSERT_TRUE(smoother.Apply(nullptr, 1'066'000, f3).ok());
  EXPECT_EQ(f3.markers[1].outcome.correction.z_mm, 900);  // found again: starts afresh
  EXPECT_TRUE(f3.markers[1].outcome.filtered);
}

TEST(FrameSmootherTest, ATimestampThatDoesNotIncreaseFailsTheFrame) {
  FrameSmoother smoother;
  SmoothingParams params = Params();
  auto f1 = Frame({{1, 500}});
  ASSERT_TRUE(smoother.Apply(&params, 5'000'000, f1).ok());
  auto f2 = Frame({{1, 500}});
  Status s = smoother.Apply(&params, 5'000'000, f2);
  EXPECT_EQ(s.code(), Code::kInvalidArgument);
  EXPECT_EQ(s.reason(), "TIMESTAMP_NOT_INCREASING");
}

}  // namespace
}  // namespace luxpose::server
