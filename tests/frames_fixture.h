// The frame path's test fixture: a real server with the rig's camera registered, and
// frames encoded, raw, or rendered by the rig (frames_test.cc, frame_predict_test.cc).
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "client/client.h"
#include "rig/render.h"
#include "tests/test_support.h"

namespace luxpose::frames_testing {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::CommandResult;
using testing::RunCtl;

inline std::string Png(const cv::Mat& image) {
  std::vector<uchar> bytes;
  cv::imencode(".png", image, bytes);
  return std::string(bytes.begin(), bytes.end());
}

inline v1::Frame EncodedFrame(const cv::Mat& image) {
  v1::Frame f;
  f.set_encoded(Png(image));
  return f;
}

inline v1::Frame RawFrame(const cv::Mat& gray) {
  v1::Frame f;
  f.mutable_raw()->set_width(gray.cols);
  f.mutable_raw()->set_height(gray.rows);
  f.mutable_raw()->set_channels(1);
  f.mutable_raw()->set_pixels(reinterpret_cast<const char*>(gray.data), gray.total());
  return f;
}

inline rig::RigScene Scene(int width, int height) {
  rig::RigScene s;
  s.intrinsics = {1000, 1000, width / 2.0, height / 2.0, {}, width, height};
  return s;
}

using testing::ExpectStatus;

inline int RunRig(const std::vector<std::string>& args) {
  std::string cmd = LUXPOSE_RIG_BIN;
  for (const auto& a : args) cmd += " '" + a + "'";
  return std::system((cmd + " > /dev/null").c_str());
}

class FramesTest : public ::testing::Test {
 protected:
  void Start(std::vector<std::string> args = {}) {
    client_.reset();
    server_.reset();
    server_ = std::make_unique<testing::ServerProcess>(
        (dir_.path() / "luxpose.db").string(), args);
    ASSERT_FALSE(server_->address().empty());
    client_ = std::make_unique<Client>(ClientOptions{server_->address()});
  }
  void SetUp() override { Start(); }

  void RegisterVisionCamera(const std::string& id, const rig::RigScene& scene,
                            std::vector<double> ranges = {}) {
    v1::RegisterCameraRequest req;
    v1::Camera* c = req.mutable_camera();
    c->set_id(id);
    const Intrinsics& in = scene.intrinsics;
    c->mutable_intrinsics()->set_fx(in.fx);
    c->mutable_intrinsics()->set_fy(in.fy);
    c->mutable_intrinsics()->set_cx(in.cx);
    c->mutable_intrinsics()->set_cy(in.cy);
    c->mutable_intrinsics()->set_width(in.width);
    c->mutable_intrinsics()->set_height(in.height);
    c->mutable_marker()->set_dictionary("DICT_6X6_250");
    c->mutable_marker()->set_side_mm(40);
    if (ranges.empty()) req.set_single_range(true);
    for (double b : ranges) c->add_boundaries_lux(b);
    auto r = client_->RegisterCamera(req);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
  }

  // A model from raw poses that reads 3% too far, over z 150..1300 mm and all light.
  void TrainRawModel(const std::string& id) {
    std::vector<Sample> samples;
    for (int i = 0; i < 60; ++i) {
      Sample s;
      s.true_z_mm = 150 + 20.0 * i;
      s.measured = {0.1 * (i % 7), -0.1 * (i % 5), 1.03 * s.true_z_mm + (i % 3),
                    20.0 + 5 * i};
      samples.push_back(s);
    }
    v1::RunHeader h;
    h.set_camera_id(id);
    ASSERT_TRUE(client_->UploadRun(h, samples).ok());
    v1::TrainRequest t;
    t.set_camera_id(id);
    t.set_method("fixed");  // the published method: the camera's ranges
    for (const char* f : {"x", "y", "z", "lux"}) t.add_features(f);
    auto model = client_->Train(t);
    ASSERT_TRUE(model.ok()) << model.status().ToString();
  }

  static v1::Sample StopOf(double z, double lux, std::vector<v1::Frame> frames) {
    v1::Sample s;
    s.set_true_z_mm(z);
    s.set_lux(lux);
    for (auto& f : frames) *s.add_frames() = std::move(f);
    return s;
  }

  Result<v1::UploadRunResponse> UploadStops(const std::string& id,
                                            const std::vector<v1::Sample>& stops,
                                            bool skip_invalid = false,
                                            int drop_first = 0) {
    v1::CalibrationService::Stub stub(client_->channel());
    grpc::ClientContext ctx;
    v1::UploadRunResponse resp;
    auto writer = stub.UploadRun(&ctx, &resp);
    v1::UploadRunRequest msg;
    msg.mutable_header()->set_camera_id(id);
    msg.mutable_header()->set_skip_invalid(skip_invalid);
    msg.mutable_header()->set_drop_first_frames(drop_first);
    writer->Write(msg);
    bool open = true;
    for (const auto& s : stops) {
      msg.Clear();
      *msg.mutable_samples()->add_samples() = s;
      if (!(open = writer->Write(msg))) break;
    }
    msg.Clear();
    msg.mutable_end()->set_samples_sent(static_cast<int64_t>(stops.size()));
    if (open) writer->Write(msg);
    writer->WritesDone();
    grpc::Status st = writer->Finish();
    if (!st.ok()) return FromGrpc(st);
    return resp;
  }

  json Ctl(std::vector<std::string> args) {
    args.push_back("--json");
    CommandResult r = RunCtl(server_->address(), args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? json::parse(r.out) : json();
  }

  testing::TempDir dir_;
  std::unique_ptr<testing::ServerProcess> server_;
  std::unique_ptr<Client> client_;
};

// The acceptance run: calibrate from one simulated rail run, judge on another with other
// noise and light, at positions between the training stops.

}  // namespace luxpose::frames_testing
