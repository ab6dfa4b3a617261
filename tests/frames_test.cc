// The frame path through a real server: cameras with intrinsics, calibration runs of
// simulated rig frames, stops without a marker, where samples came from, and detection.
#include "tests/frames_fixture.h"

namespace luxpose {
namespace {

using namespace frames_testing;
using nlohmann::json;
using testing::CommandResult;
using testing::ExpectStatus;
using testing::RunCtl;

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

}  // namespace
}  // namespace luxpose
