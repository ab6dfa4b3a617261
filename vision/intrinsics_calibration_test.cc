// Intrinsics: calibration from rig board views of known intrinsics, the calibration
// file formats other tools write, and frames of other sizes and lens models.
#include "vision/intrinsics_calibration.h"

#include <gtest/gtest.h>

#include "rig/board_views.h"
#include "rig/render.h"
#include "vision/detector.h"
#include "vision/intrinsics_yaml.h"

namespace luxpose {
namespace {

// A 720p webcam with some barrel distortion.
Intrinsics Webcam() {
  return {905, 900, 652.5, 351.5, {-0.12, 0.06, 0.0005, -0.0008, 0}, 1280, 720};
}

std::vector<vision::CalibrationView> Views(const Intrinsics& in,
                                           const vision::BoardSpec& board, int count,
                                           uint64_t seed = 7) {
  cv::RNG rng(seed);
  std::vector<vision::CalibrationView> views;
  int i = 0;
  for (const rig::BoardPose& pose : rig::SpreadBoardPoses(in, board, count)) {
    views.push_back({"view" + std::to_string(i++),
                     rig::RenderBoardView(in, board, pose, /*ideal=*/false, rng)});
  }
  return views;
}

void ExpectRecovered(const vision::IntrinsicsFit& fit, const Intrinsics& truth) {
  EXPECT_NEAR(fit.intrinsics.fx / truth.fx, 1, 0.01);
  EXPECT_NEAR(fit.intrinsics.fy / truth.fy, 1, 0.01);
  EXPECT_NEAR(fit.intrinsics.cx, truth.cx, 5);
  EXPECT_NEAR(fit.intrinsics.cy, truth.cy, 5);
  EXPECT_NEAR(fit.intrinsics.Coefficient(0), truth.Coefficient(0), 0.03);
  EXPECT_LT(fit.rms_px, 0.5);
  EXPECT_EQ(fit.intrinsics.width, truth.width);
  for (const vision::ViewFit& v : fit.views) {
    EXPECT_TRUE(v.used) << v.name << ": " << v.corners << " corners";
    EXPECT_LT(v.error_px, 1.0) << v.name;
  }
}

TEST(IntrinsicsCalibration, ChArUcoViewsRecoverTheFocalLengthWithinOnePercent) {
  vision::BoardSpec board;  // 7x5, 40 mm squares, 30 mm DICT_6X6_250 markers
  auto fit = vision::CalibrateIntrinsics(board, Views(Webcam(), board, 12));
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  EXPECT_EQ(fit->views_used, 12);
  ExpectRecovered(*fit, Webcam());
  std::printf("charuco: fx %.2f (true 905) fy %.2f (900) cx %.2f cy %.2f rms %.3f px\n",
              fit->intrinsics.fx, fit->intrinsics.fy, fit->intrinsics.cx,
              fit->intrinsics.cy, fit->rms_px);
}

TEST(IntrinsicsCalibration, ChessboardViewsRecoverTheFocalLengthWithinOnePercent) {
  vision::BoardSpec board{"chessboard", 9, 6, 25};
  auto fit = vision::CalibrateIntrinsics(board, Views(Webcam(), board, 12));
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  ExpectRecovered(*fit, Webcam());
  std::printf("chessboard: fx %.2f fy %.2f cx %.2f cy %.2f rms %.3f px\n",
              fit->intrinsics.fx, fit->intrinsics.fy, fit->intrinsics.cx,
              fit->intrinsics.cy, fit->rms_px);
}

TEST(IntrinsicsCalibration, RefusesTooFewViewsAndSaysWhatEachHad) {
  vision::BoardSpec board;
  auto views = Views(Webcam(), board, 3);
  views.push_back({"blank.png", cv::Mat(720, 1280, CV_8UC1, cv::Scalar(128))});
  auto fit = vision::CalibrateIntrinsics(board, views);
  ASSERT_EQ(fit.status().code(), Code::kInvalidArgument);
  EXPECT_NE(fit.status().message().find("3 of 4 views"), std::string::npos)
      << fit.status().message();
  EXPECT_NE(fit.status().message().find("blank.png 0"), std::string::npos);

  views.push_back({"small.png", cv::Mat(480, 640, CV_8UC1, cv::Scalar(128))});
  EXPECT_NE(
      vision::CalibrateIntrinsics(board, views).status().message().find("small.png"),
      std::string::npos);
  EXPECT_EQ(vision::CalibrateIntrinsics(board, {}).status().code(),
            Code::kInvalidArgument);
}

// Views of a 7x5 ChArUco board calibrated as a 9x6 one: refused, naming the RMS, the
// focal lengths and the likely cause, instead of a file of nonsense.
TEST(IntrinsicsCalibration, AWrongBoardIsRefused) {
  vision::BoardSpec printed;  // 7x5
  auto views = Views(Webcam(), printed, 8);
  vision::BoardSpec given = printed;
  given.squares_x = 9;
  given.squares_y = 6;
  auto fit = vision::CalibrateIntrinsics(given, views);
  ASSERT_FALSE(fit.ok()) << "fx " << fit->intrinsics.fx << " rms " << fit->rms_px;
  EXPECT_EQ(fit.status().code(), Code::kInvalidArgument);
  EXPECT_NE(fit.status().message().find("the views do not calibrate: RMS"),
            std::string::npos)
      << fit.status().message();
  EXPECT_NE(fit.status().message().find("--squares"), std::string::npos);
  std::printf("7x5 views as 9x6: %s\n", fit.status().message().c_str());
}

// --fix-k3 holds k3 at 0; --rational fits 8 terms; both at once are refused.
TEST(IntrinsicsCalibration, K3CanBeHeldAndTheRationalModelFitted) {
  vision::BoardSpec board;
  auto views = Views(Webcam(), board, 12);
  auto held = vision::CalibrateIntrinsics(board, views, {.fix_k3 = true});
  ASSERT_TRUE(held.ok()) << held.status().ToString();
  EXPECT_EQ(held->intrinsics.Coefficient(4), 0);
  ASSERT_TRUE(held->std_dev);
  EXPECT_EQ(held->std_dev->distortion.size(), 5u);
  EXPECT_EQ(held->std_dev->distortion[4], 0);  // held, not fitted
  ExpectRecovered(*held, Webcam());
  auto rational = vision::CalibrateIntrinsics(board, views, {.rational = true});
  ASSERT_TRUE(rational.ok()) << rational.status().ToString();
  EXPECT_GE(rational->intrinsics.distortion.size(), 8u);  // OpenCV writes 14
  EXPECT_NEAR(rational->intrinsics.fx / Webcam().fx, 1, 0.01);
  EXPECT_EQ(vision::CalibrateIntrinsics(board, views, {true, true}).status().code(),
            Code::kInvalidArgument);
}

// Each fitted term comes with its standard deviation, and the truth lies within a few of
// them; on 12 chessboard views with k3 held at 0 every distortion term is determined.
TEST(IntrinsicsCalibration, EveryFittedTermHasItsStandardDeviation) {
  vision::BoardSpec board{"chessboard", 9, 6, 25};
  auto fit =
      vision::CalibrateIntrinsics(board, Views(Webcam(), board, 12), {.fix_k3 = true});
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  ASSERT_TRUE(fit->std_dev);
  const vision::IntrinsicsStdDev& sd = *fit->std_dev;
  const Intrinsics& in = fit->intrinsics;
  const Intrinsics truth = Webcam();
  EXPECT_GT(sd.fx, 0);
  EXPECT_LT(sd.fx, 0.002 * in.fx);
  EXPECT_NEAR(in.fx, truth.fx, 4 * sd.fx);
  EXPECT_NEAR(in.fy, truth.fy, 4 * sd.fy);
  EXPECT_NEAR(in.cx, truth.cx, 4 * sd.cx);
  EXPECT_NEAR(in.cy, truth.cy, 4 * sd.cy);
  ASSERT_EQ(sd.distortion.size(), in.distortion.size());
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_GT(sd.distortion[i], 0) << i;
    EXPECT_NEAR(in.Coefficient(i), truth.Coefficient(i), 4 * sd.distortion[i]) << i;
  }
  EXPECT_EQ(fit->warnings, std::vector<std::string>{});
  std::printf("chessboard, k3 held: fx %.2f ± %.3g k1 %.5f ± %.3g k2 %.5f ± %.3g\n",
              in.fx, sd.fx, in.Coefficient(0), sd.distortion[0], in.Coefficient(1),
              sd.distortion[1]);
}

// The case issue 38 reported: 12 ChArUco views of a webcam of k2 0.05 and k3 0, the
// board kept to the middle of the frame (as SpreadBoardPoses places it). k3 runs away to
// 1.285 and k2 to -0.126, each with a standard deviation larger than itself: both are
// warned about, naming --fix-k3. With k3 held at 0 nothing is said about k3, and k2 is
// back within three standard deviations of 0.05 (0.113 +- 0.054).
TEST(IntrinsicsCalibration, ARunawayK3IsWarnedAboutAndHoldingItSettlesIt) {
  Intrinsics truth = Webcam();
  truth.distortion = {-0.12, 0.05, 0, 0, 0};
  vision::BoardSpec board;
  const auto views = Views(truth, board, 12, /*seed=*/1);
  auto free = vision::CalibrateIntrinsics(board, views);
  ASSERT_TRUE(free.ok()) << free.status().ToString();
  ASSERT_TRUE(free->std_dev);
  EXPECT_NEAR(free->intrinsics.Coefficient(4), 1.285, 0.01);
  EXPECT_NEAR(free->intrinsics.Coefficient(1), -0.126, 0.01);
  auto terms = vision::IllDeterminedTerms(free->intrinsics, *free->std_dev);
  ASSERT_EQ(terms.size(), 2u);
  EXPECT_EQ(terms[0].name, "k2");
  EXPECT_TRUE(terms[0].comparable);
  EXPECT_GE(terms[0].std_dev, std::abs(terms[0].value));
  EXPECT_EQ(terms[1].name, "k3");
  EXPECT_TRUE(terms[1].runaway_k3);
  EXPECT_TRUE(terms[1].k3_free);
  ASSERT_EQ(free->warnings.size(), 2u);
  EXPECT_EQ(free->warnings[1], vision::DistortionWarning(terms[1]));
  EXPECT_EQ(free->warnings[1].rfind("k3 1.28", 0), 0u) << free->warnings[1];
  EXPECT_NE(free->warnings[1].find("--fix-k3"), std::string::npos);
  EXPECT_NE(free->warnings[0].find("--fix-k3"), std::string::npos);

  auto held = vision::CalibrateIntrinsics(board, views, {.fix_k3 = true});
  ASSERT_TRUE(held.ok()) << held.status().ToString();
  for (const std::string& w : held->warnings) {
    EXPECT_EQ(w.find("k3"), std::string::npos) << w;
    EXPECT_EQ(w.find("--fix-k3"), std::string::npos) << w;
  }
  EXPECT_NEAR(held->intrinsics.Coefficient(1), 0.05, 3 * held->std_dev->distortion[1]);
  for (const std::string& w : free->warnings)
    std::printf("k3 free: warning: %s\n", w.c_str());
  std::printf("k3 held: k2 %.5f ± %.3g, %zu warnings\n", held->intrinsics.Coefficient(1),
              held->std_dev->distortion[1], held->warnings.size());
}

// The rule alone: a term of at least 1e-3 with a standard deviation of half of it or
// more, one of 0.1 or more whatever its value, or k3 of the 5-term model above 0.5;
// never a term held fixed, and --fix-k3 is advised only where k3 was fitted and may be
// held.
TEST(IntrinsicsCalibration, IllDeterminedTermsFollowTheRule) {
  const Intrinsics fitted{900,  900, 640, 360, {-0.12, 0.05, 0.0004, 0.002, 0.9},
                          1280, 720};
  // k1 8%, k2 40%, p1 below 1e-3 (its standard deviation above it does not matter), p2
  // 60%, k3 6% but beyond 0.5.
  vision::IntrinsicsStdDev sd{1, 1, 1, 1, {0.01, 0.02, 0.0005, 0.0012, 0.05}};
  auto terms = vision::IllDeterminedTerms(fitted, sd);
  ASSERT_EQ(terms.size(), 2u);
  EXPECT_EQ(terms[0].name, "p2");
  EXPECT_TRUE(terms[0].comparable);
  EXPECT_FALSE(terms[0].runaway_k3);
  EXPECT_EQ(terms[1].name, "k3");
  EXPECT_FALSE(terms[1].comparable);
  EXPECT_TRUE(terms[1].runaway_k3);
  EXPECT_EQ(vision::DistortionWarning(terms[0]),
            "p2 0.002 (standard deviation 0.0012) is not determined by the views: its "
            "standard deviation is 60% of it; hold k3 at 0 (--fix-k3) or add views with "
            "the board at the image's edges and corners");
  EXPECT_EQ(vision::DistortionWarning(terms[1]),
            "k3 0.9 (standard deviation 0.05) is not determined by the views: |k3| is "
            "above 0.5 (a lens's k3 is a few tenths at most); hold k3 at 0 (--fix-k3) or "
            "add views with the board at the image's edges and corners");

  // k3 held at 0 but a p1 of any size with a standard deviation of 0.1 or more.
  Intrinsics held = fitted;
  held.distortion[4] = 0;
  sd.distortion = {0.01, 0.02, 0.1, 0.0001, 0};
  terms = vision::IllDeterminedTerms(held, sd);
  ASSERT_EQ(terms.size(), 1u);
  EXPECT_EQ(terms[0].name, "p1");
  EXPECT_TRUE(terms[0].large);
  EXPECT_FALSE(terms[0].comparable);
  EXPECT_FALSE(terms[0].k3_free);
  EXPECT_EQ(vision::DistortionWarning(terms[0]),
            "p1 0.0004 (standard deviation 0.1) is not determined by the views: its "
            "standard deviation is 0.1 or more; add views with the board at the image's "
            "edges and corners");

  // The rational model: a large k3 is no runaway there (k4..k6 divide it back).
  Intrinsics rational = fitted;
  rational.distortion = {-0.12, 0.05, 0.0004, 0.0001, 0.9, 0.1, 0.02, 0.5};
  sd.distortion = {0.01, 0.01, 0.0001, 0.0001, 0.05, 0.01, 0.005, 0.05};
  EXPECT_TRUE(vision::IllDeterminedTerms(rational, sd).empty());
}

// A 720p camera behind a fisheye lens (about 130 degrees across).
Intrinsics Fisheye() {
  Intrinsics in{300, 300, 641.5, 358.5, {-0.02, 0.01, -0.004, 0.001}, 1280, 720};
  in.model = DistortionModel::kFisheye;
  return in;
}

// --fisheye fits cv::fisheye's 4 terms, and through such a lens they recover the
// camera; with another model flag it is refused. (On views that keep to the middle
// half of the frame, as these do, OpenCV's 5 radial-tangential terms fit nearly as
// well: printed for comparison.)
TEST(IntrinsicsCalibration, AFisheyeLensIsFittedByTheFisheyeModel) {
  vision::BoardSpec board;
  auto views = Views(Fisheye(), board, 12);
  auto fit = vision::CalibrateIntrinsics(board, views, {.fisheye = true});
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  EXPECT_EQ(fit->intrinsics.model, DistortionModel::kFisheye);
  ASSERT_EQ(fit->intrinsics.distortion.size(), 4u);
  ExpectRecovered(*fit, Fisheye());
  EXPECT_NEAR(fit->intrinsics.Coefficient(1), Fisheye().Coefficient(1), 0.03);
  EXPECT_FALSE(fit->std_dev);  // cv::fisheye::calibrate gives none
  EXPECT_TRUE(fit->warnings.empty());
  auto pinhole = vision::CalibrateIntrinsics(board, views);
  std::printf(
      "fisheye: fx %.2f (true 300) cx %.2f cy %.2f k1 %.4f rms %.3f px; "
      "5 terms: %s\n",
      fit->intrinsics.fx, fit->intrinsics.cx, fit->intrinsics.cy,
      fit->intrinsics.Coefficient(0), fit->rms_px,
      pinhole.ok() ? ("rms " + std::to_string(pinhole->rms_px)).c_str()
                   : pinhole.status().message().c_str());
  EXPECT_EQ(vision::CalibrateIntrinsics(board, views, {.rational = true, .fisheye = true})
                .status()
                .code(),
            Code::kInvalidArgument);
}

TEST(IntrinsicsYaml, ReadsWhatRosCameraCalibrationWrites) {
  const std::string ros =
      "image_width: 640\n"
      "image_height: 480\n"
      "camera_name: narrow_stereo\n"
      "camera_matrix:\n  rows: 3\n  cols: 3\n"
      "  data: [812.5, 0, 320.5, 0, 810.25, 241, 0, 0, 1]\n"
      "distortion_model: rational_polynomial\n"
      "distortion_coefficients:\n  rows: 1\n  cols: 8\n"
      "  data: [-0.1, 0.02, 0.001, -0.002, 0.003, 0.01, 0.002, 0.0003]\n"
      "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
      "projection_matrix:\n  rows: 3\n  cols: 4\n"
      "  data: [812.5, 0, 320.5, 0, 0, 810.25, 241, 0, 0, 0, 1, 0]\n";
  auto in = vision::ParseIntrinsicsYaml(ros);
  ASSERT_TRUE(in.ok()) << in.status().ToString();
  EXPECT_EQ(in->fx, 812.5);
  EXPECT_EQ(in->fy, 810.25);
  EXPECT_EQ(in->cy, 241);
  EXPECT_EQ(in->distortion.size(), 8u);
  EXPECT_EQ(in->Coefficient(7), 0.0003);
  EXPECT_EQ(in->width, 640);

  std::string fisheye = ros;
  fisheye.replace(fisheye.find("rational_polynomial"), 19, "equidistant");
  fisheye.replace(fisheye.find("cols: 8"), 7, "cols: 4");
  fisheye.replace(fisheye.find("-0.1, 0.02, 0.001, -0.002, 0.003, 0.01, 0.002, 0.0003"),
                  53, "0.05, -0.01, 0.002, -0.0005");
  auto fe = vision::ParseIntrinsicsYaml(fisheye);
  ASSERT_TRUE(fe.ok()) << fe.status().ToString();
  EXPECT_EQ(fe->model, DistortionModel::kFisheye);
  EXPECT_EQ(fe->distortion, (std::vector<double>{0.05, -0.01, 0.002, -0.0005}));
  auto back = vision::ParseIntrinsicsYaml(vision::IntrinsicsToYaml(*fe));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->model, DistortionModel::kFisheye);
  EXPECT_EQ(back->distortion, fe->distortion);

  std::string unknown = ros;
  unknown.replace(unknown.find("rational_polynomial"), 19, "kannala");
  EXPECT_NE(vision::ParseIntrinsicsYaml(unknown).status().message().find("accepted"),
            std::string::npos);
}

TEST(IntrinsicsYaml, TakesEveryOpenCvTermCountAndNoImageSize) {
  for (int terms : {4, 5, 8, 12, 14}) {
    std::string d = "[";
    for (int i = 0; i < terms; ++i)
      d += (i ? ", " : "") + std::to_string(0.001 * (i + 1));
    std::string yaml =
        "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
        "  data: [1000, 0, 640, 0, 1000, 360, 0, 0, 1]\n"
        "distortion_coefficients: !!opencv-matrix\n  rows: 1\n  cols: " +
        std::to_string(terms) + "\n  dt: d\n  data: " + d + "]\n";
    auto in = vision::ParseIntrinsicsYaml(yaml);
    ASSERT_TRUE(in.ok()) << terms << ": " << in.status().ToString();
    EXPECT_EQ(in->distortion.size(), size_t(terms));
    EXPECT_FALSE(in->HasImageSize());
    VisionConfig v{*in, {}};
    EXPECT_TRUE(ValidateVisionConfig(v).ok()) << terms;
  }
  auto none = vision::ParseIntrinsicsYaml(
      "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
      "  data: [1000, 0, 640, 0, 1000, 360, 0, 0, 1]\n");
  ASSERT_TRUE(none.ok()) << none.status().ToString();
  EXPECT_TRUE(none->distortion.empty());
  EXPECT_NE(vision::IntrinsicsToYaml(*none).find("distortion_coefficients"),
            std::string::npos);
  std::string six =
      "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
      "  data: [1000, 0, 640, 0, 1000, 360, 0, 0, 1]\n"
      "distortion_coefficients: !!opencv-matrix\n  rows: 1\n  cols: 6\n  dt: d\n"
      "  data: [0, 0, 0, 0, 0, 0]\n";
  auto refused = vision::ParseIntrinsicsYaml(six);
  ASSERT_EQ(refused.status().code(), Code::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("4, 5, 8, 12 or 14"), std::string::npos);
}

TEST(IntrinsicsForSize, ScalesTheCameraMatrixWithinOneAspectRatio) {
  Intrinsics in = Webcam();
  auto half = IntrinsicsForSize(in, 640, 360);
  ASSERT_TRUE(half.ok());
  EXPECT_DOUBLE_EQ(half->fx, in.fx / 2);
  EXPECT_DOUBLE_EQ(half->cx, (in.cx + 0.5) / 2 - 0.5);
  EXPECT_EQ(half->distortion, in.distortion);
  auto other = IntrinsicsForSize(in, 640, 480);
  ASSERT_EQ(other.status().code(), Code::kInvalidArgument);
  EXPECT_NE(other.status().message().find("same aspect ratio"), std::string::npos);
  EXPECT_EQ(other.status().reason(), "FRAME_SIZE_MISMATCH");
  // Within one pixel of the other side scaled: the tolerance shrinks as frames grow, so
  // tiny frames pass here (DecodeFrame refuses them for their size).
  Intrinsics hd = in;
  hd.width = 1280;
  hd.height = 720;
  for (auto [w, h] : {std::pair{1, 1}, {2, 1}, {3, 2}, {640, 360}, {1920, 1080}})
    EXPECT_TRUE(IntrinsicsForSize(hd, w, h).ok()) << w << "x" << h;
  for (auto [w, h] : {std::pair{640, 480}, {1280, 722}, {4, 1}})
    EXPECT_FALSE(IntrinsicsForSize(hd, w, h).ok()) << w << "x" << h;
  Intrinsics unsized = in;
  unsized.width = unsized.height = 0;
  EXPECT_EQ(IntrinsicsForSize(unsized, 640, 480)->fx, in.fx);
}

// The rail marker at 600 mm, rendered through `in`, measured by a detector configured
// with `configured`.
double MeasuredZ(const Intrinsics& in, const Intrinsics& configured) {
  rig::RigScene scene;
  scene.intrinsics = in;
  cv::RNG rng(3);
  cv::Mat frame = rig::RenderFrame(scene, {60, -40, 600, true}, {150, true}, rng);
  VisionConfig v{configured, {"DICT_6X6_250", {0}, scene.marker_mm}};
  auto detector = vision::MarkerDetector::Make(v);
  EXPECT_TRUE(detector.ok()) << detector.status().ToString();
  auto d = (*detector)->Detect(frame);
  EXPECT_TRUE(d.ok()) << d.status().ToString();
  if (!d.ok() || d->markers.empty()) return 0;
  return d->markers[0].z_mm;
}

// A camera of odd height sending half-size frames (the floor of half: 400x309 sends
// 200x154) is taken, each axis scaled as a resize to that size scales it, and measures
// true depth; two pixels short is another aspect ratio.
TEST(IntrinsicsForSize, AHalfSizeFrameOfAnOddSizedCameraIsTaken) {
  const Intrinsics full{1000, 1000, 199.5, 154, {}, 400, 309};
  auto half = IntrinsicsForSize(full, 200, 154);
  ASSERT_TRUE(half.ok()) << half.status().ToString();
  EXPECT_DOUBLE_EQ(half->fx, 500);
  EXPECT_DOUBLE_EQ(half->fy, 1000 * 154.0 / 309);
  EXPECT_EQ(IntrinsicsForSize(full, 200, 152).status().code(), Code::kInvalidArgument);
  EXPECT_NEAR(MeasuredZ(*half, full), 600, 6);
}

TEST(IntrinsicsForSize, FramesOfAnotherSizeAndFisheyeLensesMeasureTrueDepth) {
  // Frames at 1280x720 from a camera calibrated at 1920x1080.
  Intrinsics at720 = Webcam();
  Intrinsics at1080 = at720;
  at1080.fx *= 1.5;
  at1080.fy *= 1.5;
  at1080.cx = (at720.cx + 0.5) * 1.5 - 0.5;
  at1080.cy = (at720.cy + 0.5) * 1.5 - 0.5;
  at1080.width = 1920;
  at1080.height = 1080;
  EXPECT_NEAR(MeasuredZ(at720, at1080), 600, 6);

  Intrinsics fisheye{700, 700, 640, 360, {0.08, -0.02, 0.004, -0.001}, 1280, 720};
  fisheye.model = DistortionModel::kFisheye;
  EXPECT_NEAR(MeasuredZ(fisheye, fisheye), 600, 6);
  Intrinsics ignored = fisheye;
  ignored.distortion.clear();
  ignored.model = DistortionModel::kRadialTangential;
  // Without its lens model the same frame reads visibly off.
  EXPECT_GT(std::abs(MeasuredZ(fisheye, ignored) - 600),
            2 * std::abs(MeasuredZ(fisheye, fisheye) - 600));
}

}  // namespace
}  // namespace luxpose
