// Prediction from frames through a real server: one frame, the video stream in order,
// a failing frame answered in its place, and the stream's filter.
#include "tests/frames_fixture.h"

namespace luxpose {
namespace {

using namespace frames_testing;
using nlohmann::json;
using testing::CommandResult;
using testing::ExpectStatus;
using testing::RunCtl;

TEST_F(FramesTest, PredictFromAFrameCorrectsTheDetectedPose) {
  rig::RigScene scene = Scene(1280, 720);
  RegisterVisionCamera("cam", scene);
  TrainRawModel("cam");
  cv::RNG rng(4);
  cv::Mat image = rig::RenderFrame(scene, {0, 0, 700}, {150}, rng);
  v1::FramePredictRequest req;
  req.set_camera_id("cam");
  *req.mutable_frame() = EncodedFrame(image);
  req.set_lux(150);
  auto p = client_->PredictFrame(req);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  ASSERT_TRUE(p->found());
  ASSERT_EQ(p->markers_size(), 1);
  const v1::MarkerDetection& d = p->markers(0).detection();
  const v1::Prediction& pred = p->markers(0).prediction();
  EXPECT_EQ(pred.measured().z_mm(), d.z_mm());
  EXPECT_EQ(pred.version(), 1);
  v1::PredictRequest raw;
  raw.set_camera_id("cam");
  raw.mutable_measurement()->set_x_mm(d.x_mm());
  raw.mutable_measurement()->set_y_mm(d.y_mm());
  raw.mutable_measurement()->set_z_mm(d.z_mm());
  raw.mutable_measurement()->set_lux(150);
  EXPECT_EQ(client_->Predict(raw)->z_mm(), pred.z_mm());

  *req.mutable_frame() =
      EncodedFrame(rig::RenderFrame(scene, {0, 0, 700, false}, {150}, rng));
  auto none = client_->PredictFrame(req);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->found());
  req.set_lux(-5);
  ExpectStatus(client_->PredictFrame(req).status(), Code::kInvalidArgument, "lux");

  std::string path = (dir_.path() / "frame.png").string();
  cv::imwrite(path, image);
  json j = Ctl({"predict", "cam", "--frame", path, "--lux", "150"});
  EXPECT_EQ(j["z_mm"], pred.z_mm());
  EXPECT_EQ(j["measured_z_mm"], d.z_mm());
  EXPECT_EQ(j["version"], 1);
  json sure =
      Ctl({"predict", "cam", "--frame", path, "--lux", "150", "--confidence", "0.9"});
  EXPECT_EQ(sure["confidence"], 0.9);
  EXPECT_LE(sure["z_lo_mm"].get<double>(), pred.z_mm());
  EXPECT_GE(sure["z_hi_mm"].get<double>(), pred.z_mm());
  json markers = Ctl({"detect", "cam", "--frame", path});
  ASSERT_EQ(markers.size(), 1u);
  EXPECT_EQ(markers[0]["id"], 0);
  EXPECT_EQ(markers[0]["z_mm"], d.z_mm());
}

// Video: 300 frames at 1080p, raw gray as a camera driver hands them over, answered one
// for one and in order. The frames rate is printed, not asserted (machines are noisy).
TEST_F(FramesTest, StreamAnswersEveryFrameInOrder) {
  rig::RigScene scene = Scene(1920, 1080);
  RegisterVisionCamera("cam", scene);
  TrainRawModel("cam");
  std::vector<cv::Mat> frames;
  std::vector<double> truth;
  cv::RNG rng(9);
  for (int i = 0; i < 30; ++i) {
    truth.push_back(300 + 20.0 * i);
    frames.push_back(rig::RenderFrame(scene, {0, 0, truth.back()}, {60.0 + 5 * i}, rng));
  }
  v1::PredictionService::Stub stub(client_->channel());
  grpc::ClientContext ctx;
  auto stream = stub.PredictFrameStream(&ctx);
  constexpr int kFrames = 300;
  std::vector<v1::FramePredictResponse> answers;
  auto start = std::chrono::steady_clock::now();
  std::thread reader([&] {
    v1::FramePredictResponse resp;
    while (stream->Read(&resp)) answers.push_back(resp);
  });
  for (int i = 0; i < kFrames; ++i) {
    v1::FramePredictRequest req;
    req.set_camera_id("cam");
    req.set_lux(60.0 + 5 * (i % 30));
    *req.mutable_frame() = RawFrame(frames[i % 30]);
    ASSERT_TRUE(stream->Write(req));
  }
  stream->WritesDone();
  reader.join();
  double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(stream->Finish().ok());
  ASSERT_EQ(answers.size(), static_cast<size_t>(kFrames));
  for (int i = 0; i < kFrames; ++i) {
    const auto& a = answers[i];
    EXPECT_EQ(a.sequence(), i);
    EXPECT_EQ(a.error_code(), 0) << a.error_message();
    ASSERT_TRUE(a.found()) << "frame " << i;
    EXPECT_NEAR(a.markers(0).detection().z_mm(), truth[i % 30], 0.1 * truth[i % 30])
        << "frame " << i;
  }
  std::cout << kFrames << " frames of 1920x1080 through PredictFrameStream in " << seconds
            << " s: " << kFrames / seconds << " frames/s\n";
}

TEST_F(FramesTest, StreamAnswersAFailingFrameAndGoesOn) {
  rig::RigScene scene = Scene(640, 480);
  RegisterVisionCamera("cam", scene);
  TrainRawModel("cam");
  cv::RNG rng(9);
  cv::Mat image = rig::RenderFrame(scene, {0, 0, 500}, {150}, rng);
  v1::PredictionService::Stub stub(client_->channel());
  grpc::ClientContext ctx;
  auto stream = stub.PredictFrameStream(&ctx);
  for (int i = 0; i < 3; ++i) {
    v1::FramePredictRequest req;
    req.set_camera_id("cam");
    req.set_lux(150);
    if (i == 1) {
      req.mutable_frame()->set_encoded("broken");
    } else {
      *req.mutable_frame() = RawFrame(image);
    }
    ASSERT_TRUE(stream->Write(req));
  }
  stream->WritesDone();
  std::vector<v1::FramePredictResponse> answers;
  v1::FramePredictResponse resp;
  while (stream->Read(&resp)) answers.push_back(resp);
  ASSERT_TRUE(stream->Finish().ok());
  ASSERT_EQ(answers.size(), 3u);
  EXPECT_TRUE(answers[0].found());
  EXPECT_EQ(answers[1].error_code(), static_cast<int>(Code::kInvalidArgument));
  EXPECT_NE(answers[1].error_message().find("not a PNG or JPEG"), std::string::npos);
  EXPECT_TRUE(answers[2].found());
  EXPECT_EQ(answers[2].sequence(), 2);
}

// Video through PredictFrameStream with a One Euro filter: the still marker's corrected
// z jitters less than the unfiltered one, the filter starts again after frames that lose
// the marker, each answer has its interval at the asked confidence, and bad timestamps
// or parameters fail their frame only.
TEST_F(FramesTest, StreamFilterSmoothsAStillMarkerAndRestartsWhenItIsLost) {
  rig::RigScene scene = Scene(640, 480);
  RegisterVisionCamera("cam", scene);
  {
    // Reads 3% too far, with the light independent of the distance (so z carries the
    // correction) and a millimetre of scatter (so the interval has a width).
    std::vector<Sample> samples;
    for (int i = 0; i < 60; ++i) {
      Sample s;
      s.true_z_mm = 300 + 10.0 * i;
      s.measured = {0.1 * (i % 7), -0.1 * (i % 5), 1.03 * s.true_z_mm + (i % 3),
                    60.0 + 40 * (i % 4)};
      samples.push_back(s);
    }
    v1::RunHeader h;
    h.set_camera_id("cam");
    ASSERT_TRUE(client_->UploadRun(h, samples).ok());
    v1::TrainRequest t;
    t.set_camera_id("cam");
    auto model = client_->Train(t);
    ASSERT_TRUE(model.ok()) << model.status().ToString();
  }
  cv::RNG rng(11);
  const cv::Mat blank = cv::Mat::zeros(480, 640, CV_8UC1);
  constexpr int kFrames = 34, kLostFrom = 20, kFoundAgain = 22;
  std::vector<v1::FramePredictRequest> reqs;
  for (int i = 0; i < kFrames; ++i) {
    v1::FramePredictRequest req;
    req.set_camera_id("cam");
    req.set_lux(120);
    req.set_confidence(0.9);
    req.set_timestamp_us(1'000'000 + 33'333 * i);
    bool lost = i >= kLostFrom && i < kFoundAgain;
    *req.mutable_frame() =
        RawFrame(lost ? blank : rig::RenderFrame(scene, {0, 0, 600}, {120}, rng));
    if (i == 0) {
      req.mutable_filter()->set_min_cutoff_hz(0.5);
      req.mutable_filter()->set_beta(0.05);
    }
    if (i == 30) req.set_timestamp_us(1'000'000);  // goes back in time
    if (i == 31) req.mutable_filter()->set_beta(-1);
    reqs.push_back(req);
  }
  v1::PredictionService::Stub stub(client_->channel());
  grpc::ClientContext ctx;
  auto stream = stub.PredictFrameStream(&ctx);
  for (const auto& req : reqs) ASSERT_TRUE(stream->Write(req));
  stream->WritesDone();
  std::vector<v1::FramePredictResponse> answers;
  v1::FramePredictResponse resp;
  while (stream->Read(&resp)) answers.push_back(resp);
  ASSERT_TRUE(stream->Finish().ok());
  ASSERT_EQ(answers.size(), static_cast<size_t>(kFrames));

  std::vector<double> filtered, unfiltered;
  for (int i = 0; i < kFrames; ++i) {
    const auto& a = answers[i];
    EXPECT_EQ(a.sequence(), i);
    if (i == 30) {
      EXPECT_EQ(a.error_code(), static_cast<int>(Code::kInvalidArgument));
      EXPECT_NE(a.error_message().find("timestamps must increase"), std::string::npos)
          << a.error_message();
      continue;
    }
    if (i == 31) {
      EXPECT_EQ(a.error_code(), static_cast<int>(Code::kInvalidArgument));
      EXPECT_NE(a.error_message().find("filter.beta"), std::string::npos)
          << a.error_message();
      continue;
    }
    ASSERT_EQ(a.error_code(), 0) << "frame " << i << ": " << a.error_message();
    if (i >= kLostFrom && i < kFoundAgain) {
      EXPECT_FALSE(a.found()) << "frame " << i;
      continue;
    }
    ASSERT_TRUE(a.found()) << "frame " << i;
    const v1::Prediction& p = a.markers(0).prediction();
    EXPECT_TRUE(p.filtered()) << "frame " << i;
    EXPECT_DOUBLE_EQ(p.confidence(), 0.9);
    EXPECT_LT(p.z_lo_mm(), p.z_mm());
    EXPECT_GT(p.z_hi_mm(), p.z_mm());
    if (i == 0 || i == kFoundAgain) {
      // A new filter: the first value passes through.
      EXPECT_DOUBLE_EQ(p.z_mm(), p.unfiltered_z_mm()) << "frame " << i;
    } else {
      EXPECT_NE(p.z_mm(), p.unfiltered_z_mm()) << "frame " << i;
    }
    if (i >= 5 && i < kLostFrom) {
      filtered.push_back(p.z_mm());
      unfiltered.push_back(p.unfiltered_z_mm());
    }
  }
  auto sd = [](const std::vector<double>& v) {
    double mean = 0, sq = 0;
    for (double x : v) mean += x / static_cast<double>(v.size());
    for (double x : v) sq += (x - mean) * (x - mean);
    return std::sqrt(sq / static_cast<double>(v.size() - 1));
  };
  EXPECT_GT(sd(unfiltered), 0.05) << "no jitter to smooth: the check would be empty";
  EXPECT_LT(sd(filtered), 0.5 * sd(unfiltered));
  std::cout << "still marker through PredictFrameStream: sd of corrected z "
            << sd(unfiltered) << " mm unfiltered, " << sd(filtered) << " mm filtered\n";

  // A single frame has nothing to smooth, and 99% needs more residuals than 60 samples.
  v1::FramePredictResponse one;
  grpc::ClientContext c1;
  grpc::Status s = stub.PredictFrame(&c1, reqs[0], &one);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("PredictFrameStream only"), std::string::npos)
      << s.error_message();
  v1::FramePredictRequest sure = reqs[1];
  sure.set_confidence(0.99);
  grpc::ClientContext c2;
  s = stub.PredictFrame(&c2, sure, &one);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(s.error_message().find("held-out residuals"), std::string::npos)
      << s.error_message();
  sure.set_confidence(0.9);
  grpc::ClientContext c3;
  s = stub.PredictFrame(&c3, sure, &one);
  ASSERT_TRUE(s.ok()) << s.error_message();
  ASSERT_TRUE(one.found());
  EXPECT_DOUBLE_EQ(one.markers(0).prediction().confidence(), 0.9);
  EXPECT_FALSE(one.markers(0).prediction().filtered());
}

}  // namespace
}  // namespace luxpose
