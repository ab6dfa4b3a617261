// Anti-jitter on PredictStream: the One Euro filter on rig-simulated video of a still and
// a moving marker, through a real server. Prints the jitter and lag figures.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numeric>
#include <opencv2/core.hpp>

#include "client/client.h"
#include "model/one_euro.h"
#include "rig/render.h"
#include "tests/test_support.h"
#include "vision/detector.h"
#include "wire/sample.h"

namespace luxpose {
namespace {

constexpr int64_t kFrameUs = 33'333;  // 30 frames/s

// What the tracker measures in rig frames of the marker at each true z, under `lux`.
std::vector<Measurement> Track(const std::vector<double>& true_z, double lux,
                               uint64_t seed) {
  rig::RigScene scene;
  scene.intrinsics = {1000, 1000, 320, 240, {}, 640, 480};
  auto detector =
      vision::MarkerDetector::Make({scene.intrinsics, {"DICT_6X6_250", {0}, 40}});
  EXPECT_TRUE(detector.ok()) << detector.status().ToString();
  cv::RNG rng(seed);
  std::vector<Measurement> out;
  for (double z : true_z) {
    cv::Mat frame = rig::RenderFrame(scene, {0, 0, z}, {lux}, rng);
    auto d = (*detector)->Detect(frame);
    EXPECT_TRUE(d.ok()) << d.status().ToString();
    const vision::MarkerPose* p = d.ok() ? d->FirstTracked() : nullptr;
    EXPECT_NE(p, nullptr) << "marker lost at z " << z;
    if (p) out.push_back({p->x_mm, p->y_mm, p->z_mm, lux});
  }
  return out;
}

double StdDev(const std::vector<double>& v, size_t from) {
  double n = static_cast<double>(v.size() - from);
  double mean = std::accumulate(v.begin() + from, v.end(), 0.0) / n;
  double sq = 0;
  for (size_t i = from; i < v.size(); ++i) sq += (v[i] - mean) * (v[i] - mean);
  return std::sqrt(sq / (n - 1));
}

class FilterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = std::make_unique<testing::ServerProcess>((dir_.path() / "f.db").string());
    ASSERT_FALSE(server_->address().empty());
    client_ = std::make_unique<Client>(ClientOptions{server_->address()});
    // A calibration run of the rig itself: the rail from 300 to 900 mm under 120 lux.
    v1::RegisterCameraRequest cam;
    cam.mutable_camera()->set_id("sim");
    cam.set_single_range(true);
    ASSERT_TRUE(client_->RegisterCamera(cam).ok());
    std::vector<double> rail;
    for (double z = 300; z <= 900; z += 20) rail.push_back(z);
    std::vector<Measurement> seen = Track(rail, 120, 7);
    ASSERT_EQ(seen.size(), rail.size());
    std::vector<Sample> run;
    for (size_t i = 0; i < rail.size(); ++i) {
      Sample s;
      s.measured = seen[i];
      s.true_z_mm = rail[i];
      run.push_back(s);
    }
    v1::RunHeader header;
    header.set_camera_id("sim");
    ASSERT_TRUE(client_->UploadRun(header, run).ok());
    v1::TrainRequest t;
    t.set_camera_id("sim");
    ASSERT_TRUE(client_->Train(t).ok());
  }

  // The stream's answers to `measurements`, one frame apart; with `filter` set on the
  // first request.
  std::vector<v1::Prediction> Stream(const std::vector<Measurement>& measurements,
                                     const v1::OneEuroFilter* filter) {
    v1::PredictionService::Stub stub(client_->channel());
    grpc::ClientContext ctx;
    auto stream = stub.PredictStream(&ctx);
    std::vector<v1::Prediction> out;
    for (size_t i = 0; i < measurements.size(); ++i) {
      v1::PredictRequest req;
      req.set_camera_id("sim");
      req.set_allow_extrapolation(true);
      *req.mutable_measurement() = ToRequest(measurements[i]);
      req.set_timestamp_us(1'000'000 + static_cast<int64_t>(i) * kFrameUs);
      if (filter && i == 0) *req.mutable_filter() = *filter;
      EXPECT_TRUE(stream->Write(req));
      v1::Prediction p;
      EXPECT_TRUE(stream->Read(&p));
      out.push_back(p);
    }
    stream->WritesDone();
    grpc::Status s = stream->Finish();
    EXPECT_TRUE(s.ok()) << s.error_message();
    return out;
  }

  static v1::Measurement ToRequest(const Measurement& m) {
    v1::Measurement p;
    wire::ToProto(m, &p);
    return p;
  }

  static v1::OneEuroFilter Params(double min_cutoff, double beta) {
    v1::OneEuroFilter f;
    f.set_min_cutoff_hz(min_cutoff);
    f.set_beta(beta);
    f.set_d_cutoff_hz(1.0);
    return f;
  }

  testing::TempDir dir_;
  std::unique_ptr<testing::ServerProcess> server_;
  std::unique_ptr<Client> client_;
};

std::vector<double> Z(const std::vector<v1::Prediction>& answers) {
  std::vector<double> z;
  for (const auto& p : answers) z.push_back(p.z_mm());
  return z;
}

// Jitter on a still marker, lag on one moving at 100 mm/s: One Euro against no filter
// and against a plain low-pass (beta 0) of the same rest cutoff.
TEST_F(FilterTest, OneEuroCutsJitterOnAStillMarkerAndLagsLittleOnAMovingOne) {
  const v1::OneEuroFilter one_euro = Params(0.5, 0.05);
  const v1::OneEuroFilter low_pass = Params(0.5, 0.0);

  std::vector<Measurement> still = Track(std::vector<double>(120, 600), 120, 11);
  ASSERT_EQ(still.size(), 120u);
  auto raw = Stream(still, nullptr);
  auto smooth = Stream(still, &one_euro);
  for (size_t i = 0; i < raw.size(); ++i) {
    EXPECT_FALSE(raw[i].filtered());
    EXPECT_TRUE(smooth[i].filtered());
    EXPECT_DOUBLE_EQ(smooth[i].unfiltered_z_mm(), raw[i].z_mm());
  }
  const size_t settle = 15;  // half a second
  double jitter_raw = StdDev(Z(raw), settle);
  double jitter_smooth = StdDev(Z(smooth), settle);

  std::vector<double> path;
  for (int i = 0; i < 120; ++i) path.push_back(400 + 100.0 * i * kFrameUs * 1e-6);
  std::vector<Measurement> moving = Track(path, 120, 13);
  ASSERT_EQ(moving.size(), path.size());
  auto follow = Stream(moving, &one_euro);
  auto damped = Stream(moving, &low_pass);
  // Lag: how far behind the unfiltered correction the filtered one runs, over its speed.
  auto lag_ms = [&](const std::vector<v1::Prediction>& answers) {
    double behind = 0, first = 0, last = 0;
    size_t n = 0;
    for (size_t i = 30; i < answers.size(); ++i, ++n)
      behind += answers[i].unfiltered_z_mm() - answers[i].z_mm();
    first = answers[30].unfiltered_z_mm();
    last = answers.back().unfiltered_z_mm();
    double speed = (last - first) / ((answers.size() - 1 - 30) * kFrameUs * 1e-6);
    return 1000 * behind / static_cast<double>(n) / speed;
  };
  double lag_one_euro = lag_ms(follow);
  double lag_low_pass = lag_ms(damped);
  std::printf(
      "still marker at 600 mm, 120 lux, 30 frames/s: corrected z jitter (sd) %.3f mm "
      "unfiltered, %.3f mm One Euro (min_cutoff 0.5 Hz, beta 0.05)\n"
      "marker moving at 100 mm/s: lag %.1f ms One Euro, %.1f ms low-pass (beta 0)\n",
      jitter_raw, jitter_smooth, lag_one_euro, lag_low_pass);
  EXPECT_LT(jitter_smooth, 0.5 * jitter_raw);
  EXPECT_LT(lag_one_euro, 100);
  EXPECT_LT(lag_one_euro, lag_low_pass / 3);
}

TEST_F(FilterTest, ResetStartsAgainAndBadParametersAreRefused) {
  std::vector<Measurement> still = Track(std::vector<double>(6, 500), 120, 3);
  v1::PredictionService::Stub stub(client_->channel());
  grpc::ClientContext ctx;
  auto stream = stub.PredictStream(&ctx);
  v1::Prediction p;
  for (size_t i = 0; i < still.size(); ++i) {
    v1::PredictRequest req;
    req.set_camera_id("sim");
    req.set_allow_extrapolation(true);
    *req.mutable_measurement() = ToRequest(still[i]);
    if (i == 0) *req.mutable_filter() = Params(0.5, 0.05);
    req.set_reset_filter(i == 4);  // the marker was lost before frame 4
    ASSERT_TRUE(stream->Write(req));
    ASSERT_TRUE(stream->Read(&p));
    if (i == 0 || i == 4) {
      EXPECT_DOUBLE_EQ(p.z_mm(), p.unfiltered_z_mm()) << i;
    } else {
      EXPECT_NE(p.z_mm(), p.unfiltered_z_mm()) << i;
    }
  }
  v1::PredictRequest bad;
  bad.set_camera_id("sim");
  bad.set_allow_extrapolation(true);
  *bad.mutable_measurement() = ToRequest(still[0]);
  bad.mutable_filter()->set_beta(-1);
  ASSERT_TRUE(stream->Write(bad));
  EXPECT_FALSE(stream->Read(&p));
  grpc::Status s = stream->Finish();
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("filter.beta"), std::string::npos)
      << s.error_message();

  grpc::ClientContext ctx2;
  auto again = stub.PredictStream(&ctx2);
  for (int64_t ts : {2'000'000, 1'000'000}) {
    v1::PredictRequest req = bad;
    req.mutable_filter()->set_beta(0);
    req.set_timestamp_us(ts);
    ASSERT_TRUE(again->Write(req));
  }
  ASSERT_TRUE(again->Read(&p));
  EXPECT_FALSE(again->Read(&p));
  s = again->Finish();
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("timestamps must increase"), std::string::npos)
      << s.error_message();

  // A unary call has nothing to smooth: a filter there is refused, not ignored.
  grpc::ClientContext ctx3;
  v1::PredictRequest unary = bad;
  unary.mutable_filter()->set_beta(0.05);
  s = stub.Predict(&ctx3, unary, &p);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("PredictStream only"), std::string::npos)
      << s.error_message();
}

TEST(OneEuroFilter, FirstValuePassesAndAStepIsFollowed) {
  OneEuroFilter f({1.0, 0.0, 1.0});
  EXPECT_EQ(f.Filter(10, 0.01), 10);
  double y = 10;
  for (int i = 0; i < 1000; ++i) y = f.Filter(20, 0.01);  // 10 s at 1 Hz cutoff
  EXPECT_NEAR(y, 20, 1e-6);
  f.Reset();
  EXPECT_EQ(f.Filter(-5, 0.01), -5);
  // A faster cutoff with speed: beta follows a step sooner.
  OneEuroFilter slow({1.0, 0.0, 1.0}), fast({1.0, 1.0, 1.0});
  slow.Filter(0, 0.01);
  fast.Filter(0, 0.01);
  EXPECT_GT(fast.Filter(100, 0.01), slow.Filter(100, 0.01));
}

}  // namespace
}  // namespace luxpose
