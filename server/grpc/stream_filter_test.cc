// StreamFilter and FrameStreamFilter: the One Euro smoothing of streamed answers, its
// checks, and one filter per tracked marker that restarts when the marker is lost.
#include "server/grpc/stream_filter.h"

#include <gtest/gtest.h>

#include "server/grpc/frame_stream_filter.h"

namespace luxpose::server {
namespace {

v1::Prediction Answer(double z) {
  v1::Prediction p;
  p.set_x_mm(1);
  p.set_y_mm(2);
  p.set_z_mm(z);
  return p;
}

v1::OneEuroFilter Params() {
  v1::OneEuroFilter f;
  f.set_min_cutoff_hz(1);
  return f;
}

TEST(StreamFilterTest, WithoutParametersAnswersPassUnchanged) {
  StreamFilter filter;
  v1::Prediction p = Answer(500);
  ASSERT_TRUE(filter.Apply(nullptr, 0, false, &p).ok());
  EXPECT_EQ(p.z_mm(), 500);
  EXPECT_FALSE(p.filtered());
}

TEST(StreamFilterTest, AJumpIsSmoothedAndTheCorrectionKept) {
  StreamFilter filter;
  v1::OneEuroFilter params = Params();
  v1::Prediction first = Answer(500);
  ASSERT_TRUE(filter.Apply(&params, 1'000'000, false, &first).ok());
  EXPECT_EQ(first.z_mm(), 500);  // the first observation starts the filter
  v1::Prediction jump = Answer(520);
  jump.set_confidence(0.95);
  jump.set_z_lo_mm(510);
  jump.set_z_hi_mm(530);
  ASSERT_TRUE(filter.Apply(nullptr, 1'033'000, false, &jump).ok());
  EXPECT_TRUE(jump.filtered());
  EXPECT_EQ(jump.unfiltered_z_mm(), 520);
  EXPECT_GT(jump.z_mm(), 500);
  EXPECT_LT(jump.z_mm(), 520);
  EXPECT_DOUBLE_EQ(jump.z_hi_mm() - jump.z_lo_mm(), 20);  // the interval moves with z
  EXPECT_DOUBLE_EQ(jump.z_lo_mm(), jump.z_mm() - 10);
}

TEST(StreamFilterTest, AResetStartsAgainFromTheRequest) {
  StreamFilter filter;
  v1::OneEuroFilter params = Params();
  v1::Prediction a = Answer(500);
  ASSERT_TRUE(filter.Apply(&params, 1'000'000, false, &a).ok());
  v1::Prediction b = Answer(600);
  ASSERT_TRUE(filter.Apply(nullptr, 1'033'000, true, &b).ok());
  EXPECT_EQ(b.z_mm(), 600);
  v1::Prediction c = Answer(700);  // a gap beyond reset_after_ms restarts it too
  ASSERT_TRUE(filter.Apply(nullptr, 3'000'000, false, &c).ok());
  EXPECT_EQ(c.z_mm(), 700);
}

TEST(StreamFilterTest, BadParametersAndTimestampsAreRefusedAndChangeNothing) {
  v1::OneEuroFilter bad = Params();
  bad.set_beta(-1);
  EXPECT_EQ(StreamFilter::Check(bad).code(), Code::kInvalidArgument);
  StreamFilter filter;
  v1::OneEuroFilter params = Params();
  v1::Prediction a = Answer(500);
  ASSERT_TRUE(filter.Apply(&params, 2'000'000, false, &a).ok());
  v1::Prediction b = Answer(510);
  Status s = filter.Apply(nullptr, 2'000'000, false, &b);
  EXPECT_EQ(s.code(), Code::kInvalidArgument);
  EXPECT_NE(s.message().find("timestamps must increase"), std::string::npos);
  EXPECT_EQ(b.z_mm(), 510);
  EXPECT_FALSE(b.filtered());
}

v1::FramePredictResponse Frame(std::initializer_list<std::pair<int, double>> markers) {
  v1::FramePredictResponse r;
  for (const auto& [id, z] : markers) {
    v1::MarkerPrediction* m = r.add_markers();
    m->mutable_detection()->set_id(id);
    *m->mutable_prediction() = Answer(z);
  }
  return r;
}

TEST(FrameStreamFilterTest, EachMarkerHasItsOwnFilterRestartedWhenLost) {
  FrameStreamFilter filter;
  v1::FramePredictRequest req;
  *req.mutable_filter() = Params();
  req.set_timestamp_us(1'000'000);
  auto f1 = Frame({{1, 500}, {2, 800}});
  filter.Apply(req, &f1);
  req.clear_filter();
  req.set_timestamp_us(1'033'000);
  auto f2 = Frame({{1, 520}});  // marker 2 lost
  filter.Apply(req, &f2);
  EXPECT_LT(f2.markers(0).prediction().z_mm(), 520);
  req.set_timestamp_us(1'066'000);
  auto f3 = Frame({{1, 520}, {2, 900}});
  filter.Apply(req, &f3);
  EXPECT_EQ(f3.markers(1).prediction().z_mm(), 900);  // found again: starts afresh
  EXPECT_TRUE(f3.markers(1).prediction().filtered());
}

TEST(FrameStreamFilterTest, ATimestampThatDoesNotIncreaseFailsTheFrame) {
  FrameStreamFilter filter;
  v1::FramePredictRequest req;
  *req.mutable_filter() = Params();
  req.set_timestamp_us(5'000'000);
  auto f1 = Frame({{1, 500}});
  filter.Apply(req, &f1);
  auto f2 = Frame({{1, 500}});
  f2.set_sequence(7);
  filter.Apply(req, &f2);
  EXPECT_EQ(f2.error_code(), static_cast<int32_t>(Code::kInvalidArgument));
  EXPECT_EQ(f2.sequence(), 7);
  EXPECT_EQ(f2.markers_size(), 0);
}

}  // namespace
}  // namespace luxpose::server
