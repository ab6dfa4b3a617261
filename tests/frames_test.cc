// The frame path through a real server: cameras with intrinsics, calibration runs of
// simulated rig frames, detection, prediction from frames, and the video stream.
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

namespace luxpose {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::CommandResult;
using testing::RunCtl;

std::string Png(const cv::Mat& image) {
  std::vector<uchar> bytes;
  cv::imencode(".png", image, bytes);
  return std::string(bytes.begin(), bytes.end());
}

v1::Frame EncodedFrame(const cv::Mat& image) {
  v1::Frame f;
  f.set_encoded(Png(image));
  return f;
}

v1::Frame RawFrame(const cv::Mat& gray) {
  v1::Frame f;
  f.mutable_raw()->set_width(gray.cols);
  f.mutable_raw()->set_height(gray.rows);
  f.mutable_raw()->set_channels(1);
  f.mutable_raw()->set_pixels(reinterpret_cast<const char*>(gray.data), gray.total());
  return f;
}

rig::RigScene Scene(int width, int height) {
  rig::RigScene s;
  s.intrinsics = {1000, 1000, width / 2.0, height / 2.0, {}, width, height};
  return s;
}

using testing::ExpectStatus;

int RunRig(const std::vector<std::string>& args) {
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
TEST_F(FramesTest, CalibrateFromFramesAndCorrectAHeldOutRun) {
  std::string train_dir = (dir_.path() / "train").string();
  std::string test_dir = (dir_.path() / "test").string();
  ASSERT_EQ(RunRig({"--out", train_dir, "--seed", "1"}), 0);
  ASSERT_EQ(
      RunRig({"--out", test_dir, "--seed", "2", "--z-from", "225", "--z-to", "1055"}), 0);

  Ctl({"camera", "add", "sim", "--intrinsics", train_dir + "/intrinsics.yml",
       "--marker-mm", "40", "--ranges", "150,230"});
  // A far stop under bright light can show no readable marker (bare ArUco reads none
  // either): left out, as an operator would.
  json up = Ctl({"upload", "sim", "--frames", train_dir, "--skip-invalid"});
  EXPECT_GE(up["accepted"], 83);
  EXPECT_EQ(up["accepted"].get<int>() + up["rejected"].get<int>(), 85);
  EXPECT_EQ(up["detections"].size(), up["accepted"].get<size_t>());
  json model = Ctl({"train", "sim"});
  EXPECT_GT(model["ranges"].size(), 1u);  // with 85 stops, ranges pay
  json held_out = Ctl({"evaluate", "sim", "--frames", test_dir, "--allow-extrapolation"});
  double raw = held_out["raw_mae_mm"], corrected = held_out["corrected_mae_mm"];
  std::cout << "held-out run: " << held_out["predictions"].size() << " stops ("
            << held_out["frames_without_marker"].size()
            << " without a marker), z MAE raw " << raw << " mm -> corrected " << corrected
            << " mm (" << raw / corrected << "x), " << model["ranges"].size()
            << " light range(s) serving\n";
  EXPECT_GE(held_out["predictions"].size(), 80u);
  EXPECT_GT(raw, 10.0);
  EXPECT_LE(3 * corrected, raw);
}

// Several frames per stop, the first ones taken while the focus settles: uploaded
// without --drop-first, the server finds each stop's settled frames itself. The held-out
// run must correct at least 3x better than raw, and within 10% of the best fixed number
// of frames dropped.
TEST_F(FramesTest, SettledFramesByDefaultCorrectAsWellAsTheBestDropFirst) {
  std::string train_dir = (dir_.path() / "train").string();
  std::string test_dir = (dir_.path() / "test").string();
  ASSERT_EQ(RunRig({"--out", train_dir, "--seed", "1", "--frames-per-stop", "6",
                    "--z-step", "30"}),
            0);
  ASSERT_EQ(
      RunRig({"--out", test_dir, "--seed", "2", "--z-from", "225", "--z-to", "1055"}), 0);
  auto corrected_with = [&](const std::string& camera, std::vector<std::string> flags) {
    Ctl({"camera", "add", camera, "--intrinsics", train_dir + "/intrinsics.yml",
         "--marker-mm", "40", "--ranges", "150,230"});
    std::vector<std::string> upload = {"upload", camera, "--frames", train_dir,
                                       "--skip-invalid"};
    upload.insert(upload.end(), flags.begin(), flags.end());
    json up = Ctl(upload);
    int dropped = 0, outliers = 0;
    for (const json& d : up["detections"]) {
      dropped += d["frames_dropped"].get<int>();
      outliers += d["frames_outliers"].get<int>();
    }
    Ctl({"train", camera});
    json held_out =
        Ctl({"evaluate", camera, "--frames", test_dir, "--allow-extrapolation"});
    std::cout << camera << ": " << dropped << " frames dropped, " << outliers
              << " outliers; held-out z MAE raw " << held_out["raw_mae_mm"]
              << " mm -> corrected " << held_out["corrected_mae_mm"] << " mm\n";
    return std::pair{held_out["raw_mae_mm"].get<double>(),
                     held_out["corrected_mae_mm"].get<double>()};
  };
  auto [raw, settled] = corrected_with("settled", {});
  double best = settled;
  for (int drop = 0; drop <= 3; ++drop) {
    auto [r, corrected] = corrected_with("drop" + std::to_string(drop),
                                         {"--drop-first", std::to_string(drop)});
    best = std::min(best, corrected);
  }
  EXPECT_LE(3 * settled, raw);
  EXPECT_LE(settled, 1.1 * best);
}

TEST_F(FramesTest, RigIsDeterministicByteForByte) {
  std::string a = (dir_.path() / "a").string(), b = (dir_.path() / "b").string();
  ASSERT_EQ(
      RunRig({"--out", a, "--seed", "5", "--z-step", "200", "--frames-per-stop", "2"}),
      0);
  ASSERT_EQ(
      RunRig({"--out", b, "--seed", "5", "--z-step", "200", "--frames-per-stop", "2"}),
      0);
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(a)) {
    std::ifstream fa(entry.path(), std::ios::binary),
        fb(fs::path(b) / entry.path().filename(), std::ios::binary);
    std::string ta((std::istreambuf_iterator<char>(fa)), {}),
        tb((std::istreambuf_iterator<char>(fb)), {});
    EXPECT_EQ(ta, tb) << entry.path().filename();
    ++files;
  }
  EXPECT_EQ(files, 5u * 2 + 2);  // 5 stops x 2 frames, manifest.csv, intrinsics.yml
}

TEST_F(FramesTest, SeveralFramesPerStopDropTheFirstAndTakeTheMedian) {
  std::string run = (dir_.path() / "run").string();
  ASSERT_EQ(RunRig({"--out", run, "--seed", "3", "--z-from", "300", "--z-to", "700",
                    "--z-step", "100", "--frames-per-stop", "5"}),
            0);
  Ctl({"camera", "add", "sim", "--intrinsics", run + "/intrinsics.yml", "--marker-mm",
       "40"});
  json up = Ctl({"upload", "sim", "--frames", run, "--drop-first", "2"});
  EXPECT_EQ(up["accepted"], 5);
  ASSERT_EQ(up["detections"].size(), 5u);
  for (const auto& d : up["detections"]) {
    EXPECT_EQ(d["frames"], 5);
    EXPECT_EQ(d["frames_used"], 3);
    EXPECT_EQ(d["frames_found"], 3);
    EXPECT_LT(d["z_spread_mm"].get<double>(), 5.0);
  }
  double z_first = up["detections"][0]["measured_z_mm"];
  EXPECT_NEAR(z_first, 300, 20);
  json runs = Ctl({"runs", "sim"});
  EXPECT_EQ(runs[0]["samples"], 5);
}

TEST_F(FramesTest, StopWithoutMarkerIsReportedNotDropped) {
  rig::RigScene scene = Scene(640, 480);
  RegisterVisionCamera("cam", scene);
  cv::RNG rng(1);
  std::vector<v1::Sample> stops;
  for (double z : {300.0, 400.0, 500.0}) {
    stops.push_back(
        StopOf(z, 150, {EncodedFrame(rig::RenderFrame(scene, {0, 0, z}, {150}, rng))}));
  }
  stops.push_back(StopOf(
      600, 150, {EncodedFrame(rig::RenderFrame(scene, {0, 0, 600, false}, {150}, rng))}));
  auto rejected = UploadStops("cam", stops);
  ExpectStatus(rejected.status(), Code::kInvalidArgument,
               "sample 4 frames: tracked marker not found in any of the 1 frames used");
  EXPECT_EQ(client_->ListRuns("cam")->runs_size(), 0);

  auto skipped = UploadStops("cam", stops, true);
  ASSERT_TRUE(skipped.ok()) << skipped.status().ToString();
  EXPECT_EQ(skipped->accepted(), 3);
  EXPECT_EQ(skipped->rejected(), 1);
  EXPECT_EQ(skipped->errors(0).row(), 4);
  EXPECT_EQ(skipped->detections_size(), 3);
  EXPECT_NEAR(skipped->detections(1).measured_z_mm(), 400, 10);
}

TEST_F(FramesTest, TheServerQuotesWhereASampleCameFromBounded) {
  rig::RigScene scene = Scene(640, 480);
  RegisterVisionCamera("cam", scene);
  cv::RNG rng(1);
  std::vector<v1::Sample> stops = {
      StopOf(300, 150, {EncodedFrame(rig::RenderFrame(scene, {0, 0, 300}, {150}, rng))}),
      StopOf(600, 150,
             {EncodedFrame(rig::RenderFrame(scene, {0, 0, 600, false}, {150}, rng))}),
      StopOf(700, 150,
             {EncodedFrame(rig::RenderFrame(scene, {0, 0, 700, false}, {150}, rng))})};
  stops[0].set_source("rail/stop0000_f000.png");
  stops[1].set_source("rail/stop0001_f000.png and 5 more");
  stops[2].set_source(std::string(5000, 'x') + "\n\x01");
  ExpectStatus(UploadStops("cam", stops).status(), Code::kInvalidArgument,
               "sample 2 (rail/stop0001_f000.png and 5 more) frames: tracked marker");
  auto refused = UploadStops("cam", stops);
  EXPECT_LT(refused.status().message().size(), 600u) << "the long source is cut";
  EXPECT_NE(refused.status().message().find("sample 3 (" + std::string(97, 'x') + "...)"),
            std::string::npos)
      << refused.status().message();

  auto stored = UploadStops("cam", stops, true);
  ASSERT_TRUE(stored.ok()) << stored.status().ToString();
  ASSERT_EQ(stored->errors_size(), 2);
  EXPECT_EQ(stored->errors(0).source(), "rail/stop0001_f000.png and 5 more");
  EXPECT_EQ(stored->errors(1).source(), std::string(97, 'x') + "...");
  ASSERT_EQ(stored->detections_size(), 1);
  EXPECT_EQ(stored->detections(0).source(), "rail/stop0000_f000.png");

  // A frame the server will not take at all ends the upload, naming its sample.
  Start({"--max-frame-bytes", "1000"});
  ExpectStatus(UploadStops("cam", {stops[0]}).status(), Code::kResourceExhausted,
               "sample 1 (rail/stop0000_f000.png): ");
}

TEST_F(FramesTest, BadFramesInAStopAreSampleErrorsAndOversizeStopsTheUpload) {
  rig::RigScene scene = Scene(640, 480);
  RegisterVisionCamera("cam", scene);
  cv::RNG rng(1);
  v1::Frame good = EncodedFrame(rig::RenderFrame(scene, {0, 0, 400}, {150}, rng));
  v1::Frame corrupt;
  corrupt.set_encoded(good.encoded().substr(0, good.encoded().size() / 3));
  ExpectStatus(UploadStops("cam", {StopOf(400, 150, {good}), StopOf(500, 150, {corrupt})})
                   .status(),
               Code::kInvalidArgument, "sample 2 frames: frame 0:");

  v1::Sample both = StopOf(400, 150, {good});
  both.set_measured_z_mm(420);
  ExpectStatus(UploadStops("cam", {both}).status(), Code::kInvalidArgument,
               "leave measured");
  ExpectStatus(UploadStops("cam", {StopOf(400, 150, {good})}, false, 1).status(),
               Code::kInvalidArgument, "all dropped");

  Start({"--max-frame-bytes", "1000"});
  ExpectStatus(UploadStops("cam", {StopOf(400, 150, {good})}).status(),
               Code::kResourceExhausted, "the maximum is 1000");
  EXPECT_EQ(client_->ListRuns("cam")->runs_size(), 0);
}

TEST_F(FramesTest, DetectAnswersEveryMarkerOrSaysWhy) {
  rig::RigScene scene = Scene(1280, 720);
  RegisterVisionCamera("cam", scene);
  cv::RNG rng(2);
  cv::Mat image = rig::RenderFrame(scene, {20, -10, 600}, {150, true}, rng);
  for (const v1::Frame& frame : {EncodedFrame(image), RawFrame(image)}) {
    auto d = client_->Detect("cam", frame);
    ASSERT_TRUE(d.ok()) << d.status().ToString();
    ASSERT_EQ(d->markers_size(), 1);
    EXPECT_TRUE(d->found());
    EXPECT_NEAR(d->markers(0).x_mm(), 20, 1);
    EXPECT_NEAR(d->markers(0).y_mm(), -10, 1);
    EXPECT_NEAR(d->markers(0).z_mm(), 600, 6);
  }
  auto empty = client_->Detect(
      "cam", EncodedFrame(rig::RenderFrame(scene, {0, 0, 600, false}, {150}, rng)));
  ASSERT_TRUE(empty.ok());
  EXPECT_FALSE(empty->found());
  EXPECT_EQ(empty->markers_size(), 0);

  v1::Frame garbage;
  garbage.set_encoded("GIF89a not what we take");
  ExpectStatus(client_->Detect("cam", garbage).status(), Code::kInvalidArgument,
               "not a PNG or JPEG");
  v1::Frame short_raw = RawFrame(image);
  short_raw.mutable_raw()->set_height(700);
  ExpectStatus(client_->Detect("cam", short_raw).status(), Code::kInvalidArgument,
               "needs");
  cv::Mat small(480, 640, CV_8U, cv::Scalar(100));
  ExpectStatus(client_->Detect("cam", EncodedFrame(small)).status(),
               Code::kInvalidArgument, "intrinsics are for 1280x720");

  v1::RegisterCameraRequest plain;
  plain.mutable_camera()->set_id("poses-only");
  ASSERT_TRUE(client_->RegisterCamera(plain).ok());
  ExpectStatus(client_->Detect("poses-only", EncodedFrame(image)).status(),
               Code::kFailedPrecondition, "no intrinsics and marker");
  ExpectStatus(client_->Detect("ghost", EncodedFrame(image)).status(), Code::kNotFound,
               "not registered");

  Start({"--max-frame-bytes", "100000"});
  ExpectStatus(client_->Detect("cam", RawFrame(image)).status(), Code::kResourceExhausted,
               "921600 bytes; the maximum is 100000");
}

// A calibration file without an image size (and with 8 distortion terms): the first
// frame sets the size, stored across restarts; frames at half that size are measured
// through the scaled camera matrix; another aspect ratio is refused.
TEST_F(FramesTest, FirstFrameSetsTheImageSizeAndSmallerFramesScale) {
  std::string yaml = (dir_.path() / "no-size.yml").string();
  std::ofstream(yaml) << "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n"
                         "  rows: 3\n  cols: 3\n  dt: d\n"
                         "  data: [1000, 0, 639.5, 0, 1000, 359.5, 0, 0, 1]\n"
                         "distortion_coefficients: !!opencv-matrix\n"
                         "  rows: 1\n  cols: 8\n  dt: d\n"
                         "  data: [0, 0, 0, 0, 0, 0, 0, 0]\n";
  json added = Ctl({"camera", "add", "cam", "--intrinsics", yaml, "--marker-mm", "40"});
  EXPECT_EQ(added["intrinsics"]["width"], 0);
  EXPECT_EQ(added["intrinsics"]["distortion"].size(), 8u);
  EXPECT_EQ(added["intrinsics"]["distortion_model"], "radial_tangential");

  rig::RigScene scene = Scene(1280, 720);
  scene.intrinsics.cx = 639.5;
  scene.intrinsics.cy = 359.5;
  rig::RigScene half = scene;
  half.intrinsics = *IntrinsicsForSize(scene.intrinsics, 640, 360);
  cv::RNG rng(2);
  auto d = client_->Detect(
      "cam", EncodedFrame(rig::RenderFrame(scene, {20, -10, 600}, {150, true}, rng)));
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  ASSERT_EQ(d->markers_size(), 1);
  EXPECT_NEAR(d->markers(0).z_mm(), 600, 6);

  Start();  // the size set by the first frame is stored
  EXPECT_EQ(Ctl({"camera", "get", "cam"})["intrinsics"]["width"], 1280);
  d = client_->Detect(
      "cam", EncodedFrame(rig::RenderFrame(half, {20, -10, 600}, {150, true}, rng)));
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  ASSERT_EQ(d->markers_size(), 1);
  EXPECT_NEAR(d->markers(0).z_mm(), 600, 6);
  EXPECT_NEAR(d->markers(0).x_mm(), 20, 1);
  cv::Mat other(480, 640, CV_8U, cv::Scalar(100));
  ExpectStatus(client_->Detect("cam", EncodedFrame(other)).status(),
               Code::kInvalidArgument, "same aspect ratio");
}

TEST_F(FramesTest, CamerasWithBadVisionConfigAreRefused) {
  rig::RigScene scene = Scene(640, 480);
  v1::RegisterCameraRequest req;
  req.mutable_camera()->set_id("cam");
  req.mutable_camera()->mutable_intrinsics()->set_fx(0);
  req.mutable_camera()->mutable_intrinsics()->set_fy(1000);
  req.mutable_camera()->mutable_intrinsics()->set_width(640);
  req.mutable_camera()->mutable_intrinsics()->set_height(480);
  req.mutable_camera()->mutable_marker()->set_dictionary("DICT_6X6_250");
  req.mutable_camera()->mutable_marker()->set_side_mm(40);
  ExpectStatus(client_->RegisterCamera(req).status(), Code::kInvalidArgument,
               "intrinsics fx 0");
  req.mutable_camera()->mutable_intrinsics()->set_fx(1000);
  req.mutable_camera()->mutable_intrinsics()->set_cx(320);
  req.mutable_camera()->mutable_intrinsics()->set_cy(240);
  req.mutable_camera()->mutable_marker()->set_dictionary("DICT_42");
  ExpectStatus(client_->RegisterCamera(req).status(), Code::kInvalidArgument,
               "'DICT_42' is not one of the accepted: DICT_4X4_50");
  req.mutable_camera()->mutable_marker()->set_dictionary("DICT_4X4_50");
  req.mutable_camera()->mutable_marker()->set_side_mm(-1);
  ExpectStatus(client_->RegisterCamera(req).status(), Code::kInvalidArgument, "side_mm");
  req.mutable_camera()->mutable_marker()->set_side_mm(40);
  auto ok = client_->RegisterCamera(req);
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_EQ(ok->marker().dictionary(), "DICT_4X4_50");
  EXPECT_EQ(ok->intrinsics().width(), 640);
}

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
