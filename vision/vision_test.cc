// The vision module on real images: frames rendered by the rig simulator, decoded and
// detected through OpenCV.
#include <gtest/gtest.h>

#include <opencv2/aruco.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rig/render.h"
#include "vision/detector.h"
#include "vision/dictionary.h"
#include "vision/frame.h"
#include "vision/intrinsics_yaml.h"
#include "vision/settle.h"
#include "vision/stop.h"

namespace luxpose {
namespace {

using rig::Light;
using rig::MarkerPlacement;
using rig::RigScene;

RigScene Scene(int width, int height) {
  RigScene s;
  s.intrinsics = {1000, 1000, width / 2.0, height / 2.0, {}, width, height};
  return s;
}

VisionConfig ConfigOf(const RigScene& s) {
  VisionConfig v;
  v.intrinsics = s.intrinsics;
  v.marker.dictionary = s.dictionary;
  v.marker.side_mm = s.marker_mm;
  return v;
}

vision::Detection DetectIn(const RigScene& scene, const cv::Mat& image) {
  auto detector = vision::MarkerDetector::Make(ConfigOf(scene));
  EXPECT_TRUE(detector.ok()) << detector.status().ToString();
  auto d = (*detector)->Detect(image);
  EXPECT_TRUE(d.ok()) << d.status().ToString();
  return d.ok() ? *d : vision::Detection{};
}

std::string Png(const cv::Mat& image) {
  std::vector<uchar> bytes;
  cv::imencode(".png", image, bytes);
  return std::string(bytes.begin(), bytes.end());
}

// Without noise or blur the pose is limited by how well corners are found on an
// antialiased edge, about 0.1 px. At 1 m a 40 mm marker is 40 px wide, so 0.1 px per
// corner moves z by about 0.25% and x, y by well under 1 mm: the test allows 1% in z
// and 1 mm laterally, at every frame size (the two larger ones take the half-resolution
// search with corners refined at full resolution).
TEST(MarkerDetector, FindsTheTruePoseOfAnIdealFrame) {
  for (auto [w, h] : {std::pair{640, 480}, {1280, 720}, {1920, 1080}}) {
    for (MarkerPlacement where :
         {MarkerPlacement{0, 0, 1000}, {35, -20, 1000}, {-10, 15, 400}}) {
      RigScene scene = Scene(w, h);
      cv::RNG rng(7);
      cv::Mat image = rig::RenderFrame(scene, where, Light{150, true}, rng);
      vision::Detection d = DetectIn(scene, image);
      ASSERT_EQ(d.markers.size(), 1u) << w << "x" << h << " z " << where.z_mm;
      const vision::MarkerPose& m = d.markers[0];
      EXPECT_EQ(m.id, 0);
      EXPECT_TRUE(m.tracked);
      EXPECT_NEAR(m.x_mm, where.x_mm, 1.0) << w << "x" << h;
      EXPECT_NEAR(m.y_mm, where.y_mm, 1.0) << w << "x" << h;
      EXPECT_NEAR(m.z_mm, where.z_mm, 0.01 * where.z_mm) << w << "x" << h;
      EXPECT_LT(m.reprojection_px, 0.5);
      EXPECT_NEAR(m.side_px, 1000 * 40 / where.z_mm, 2.0);
      EXPECT_GT(m.ambiguity, 0.0);
      EXPECT_LE(m.ambiguity, 1.0);
    }
  }
}

// Sharp frames once gave each marker twice: the outer border quad and an inner quad one
// cell smaller that decodes to the same id and reprojects as well, read ~11% too far.
// The outer one must win, once per marker, at every 10 mm of the published rail.
TEST(MarkerDetector, SharpFramesGiveTheOuterQuadOnce) {
  for (auto [w, h] : {std::pair{1280, 720}, {1920, 1080}}) {
    double worst = 0;
    for (double z = 220; z <= 1060; z += 10) {
      RigScene scene = Scene(w, h);
      cv::RNG rng(11);
      cv::Mat image = rig::RenderFrame(scene, {-8, 12, z}, Light{150, true}, rng);
      vision::Detection d = DetectIn(scene, image);
      ASSERT_EQ(d.markers.size(), 1u) << w << "x" << h << " z " << z;
      double error = std::abs(d.markers[0].z_mm - z) / z;
      EXPECT_LT(error, 0.015) << w << "x" << h << " z " << z << ": " << d.markers[0].z_mm;
      worst = std::max(worst, error);
    }
    // The inner quad read 869 mm at 800 (+8.7%); corners alone stay near 1%.
    EXPECT_LT(worst, 0.015) << w << "x" << h << ": worst relative z error";
  }
}

// A big marker found at half resolution must not hide a small one elsewhere: every
// marker bare detectMarkers finds in the frame is found.
TEST(MarkerDetector, ASmallMarkerBesideABigOneIsFound) {
  RigScene big = Scene(1920, 1080), small = Scene(1920, 1080);
  small.marker_id = 7;
  cv::RNG rng(3);
  cv::Mat a = rig::RenderFrame(big, {-150, 0, 350}, Light{150, true}, rng);
  cv::Mat b = rig::RenderFrame(small, {500, 200, 1300}, Light{150, true}, rng);
  cv::Mat both;
  cv::min(a, b, both);
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> bare_ids;
  auto params = cv::aruco::DetectorParameters::create();
  cv::aruco::detectMarkers(both,
                           cv::aruco::getPredefinedDictionary(cv::aruco::DICT_6X6_250),
                           corners, bare_ids, params);
  std::sort(bare_ids.begin(), bare_ids.end());
  ASSERT_EQ(bare_ids, (std::vector<int>{0, 7}));
  vision::Detection d = DetectIn(big, both);
  std::vector<int> ids;
  for (const auto& m : d.markers) ids.push_back(m.id);
  EXPECT_EQ(ids, bare_ids);
}

TEST(MarkerDetector, FrameWithoutMarkerFindsNothing) {
  RigScene scene = Scene(1280, 720);
  cv::RNG rng(3);
  cv::Mat image = rig::RenderFrame(scene, {0, 0, 500, false}, Light{150}, rng);
  vision::Detection d = DetectIn(scene, image);
  EXPECT_TRUE(d.markers.empty());
  EXPECT_EQ(d.FirstTracked(), nullptr);
  EXPECT_GE(d.rejected_candidates, 0);
}

TEST(MarkerDetector, OtherDictionaryIsNotTracked) {
  RigScene scene = Scene(1280, 720);
  scene.dictionary = "DICT_4X4_50";
  cv::RNG rng(3);
  cv::Mat image = rig::RenderFrame(scene, {0, 0, 500}, Light{150, true}, rng);
  RigScene camera = Scene(1280, 720);  // expects DICT_6X6_250
  vision::Detection d = DetectIn(camera, image);
  EXPECT_EQ(d.FirstTracked(), nullptr);
  EXPECT_GT(d.rejected_candidates, 0);
}

TEST(MarkerDetector, OnlyTheConfiguredIdsAreTracked) {
  RigScene scene = Scene(1280, 720);
  scene.marker_id = 7;
  cv::RNG rng(3);
  cv::Mat image = rig::RenderFrame(scene, {0, 0, 500}, Light{150, true}, rng);
  VisionConfig config = ConfigOf(scene);
  config.marker.ids = {3};
  auto detector = vision::MarkerDetector::Make(config);
  auto d = (*detector)->Detect(image);
  ASSERT_TRUE(d.ok());
  ASSERT_EQ(d->markers.size(), 1u);
  EXPECT_EQ(d->markers[0].id, 7);
  EXPECT_FALSE(d->markers[0].tracked);
  EXPECT_EQ(d->FirstTracked(), nullptr);
}

TEST(MarkerDetector, MarkerPartlyOutsideTheImageIsNotMadeUp) {
  RigScene scene = Scene(1280, 720);
  cv::RNG rng(3);
  // At 500 mm the image spans x = +-320 mm; a marker centred at 318 mm is half out.
  cv::Mat image = rig::RenderFrame(scene, {318, 0, 500}, Light{150, true}, rng);
  vision::Detection d = DetectIn(scene, image);
  EXPECT_EQ(d.FirstTracked(), nullptr);
}

// The case of the vision notes: a narrow white quiet zone on a grey part. Corners stay
// within 1% in z down to half a cell of quiet zone (the refinement window is 0.3 cell);
// a fifth of a cell is still found.
TEST(MarkerDetector, NarrowQuietZoneOnAGreyPartIsFound) {
  for (double cells : {0.2, 0.5, 1.0}) {
    RigScene scene = Scene(1280, 720);
    scene.quiet_zone_cells = cells;
    cv::RNG rng(3);
    cv::Mat image = rig::RenderFrame(scene, {0, 0, 300}, Light{150, true}, rng);
    vision::Detection d = DetectIn(scene, image);
    ASSERT_NE(d.FirstTracked(), nullptr) << cells << " cells of quiet zone";
    if (cells >= 0.5) {
      EXPECT_NEAR(d.FirstTracked()->z_mm, 300, 3) << cells << " cells";
    }
  }
}

TEST(MarkerDetector, FrameOfTheWrongSizeIsRefused) {
  RigScene scene = Scene(1280, 720);
  auto detector = vision::MarkerDetector::Make(ConfigOf(scene));
  auto d = (*detector)->Detect(cv::Mat(480, 640, CV_8U, cv::Scalar(128)));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code(), Code::kInvalidArgument);
  EXPECT_NE(d.status().message().find("640x480"), std::string::npos);
}

TEST(MarkerDetector, UnknownDictionaryIsRefusedWithTheList) {
  VisionConfig config = ConfigOf(Scene(640, 480));
  config.marker.dictionary = "DICT_9X9_1";
  auto detector = vision::MarkerDetector::Make(config);
  ASSERT_FALSE(detector.ok());
  EXPECT_EQ(detector.status().code(), Code::kInvalidArgument);
  EXPECT_NE(detector.status().message().find("DICT_APRILTAG_36h11"), std::string::npos);
  EXPECT_NE(detector.status().message().find("apriltag:tagStandard41h12"),
            std::string::npos);
  // OpenCV's 17 ArUco and 4 AprilTag names, and libapriltag's 9 families.
  EXPECT_EQ(vision::DictionaryNames().size(), 30u);
}

// The lighting model: bright light saturates the white quiet zone, the black border
// looks thinner and the marker reads too far, more so the farther it is.
TEST(RigLighting, DepthErrorGrowsWithLightAndDistance) {
  RigScene scene = Scene(1280, 720);
  auto error_at = [&](double lux, double z) {
    double sum = 0;
    for (int seed = 0; seed < 4; ++seed) {
      cv::RNG rng(seed);
      cv::Mat image = rig::RenderFrame(scene, {0, 0, z}, Light{lux}, rng);
      vision::Detection d = DetectIn(scene, image);
      EXPECT_NE(d.FirstTracked(), nullptr) << lux << " lux, z " << z;
      if (d.FirstTracked()) sum += d.FirstTracked()->z_mm - z;
    }
    return sum / 4;
  };
  double bright_far = error_at(300, 800), bright_near = error_at(300, 300);
  double dim_far = error_at(60, 800), dim_near = error_at(60, 300);
  std::cout << "rig tracker z error (mean of 4 seeds): 60 lux " << dim_near
            << " mm at 300 mm, " << dim_far << " mm at 800 mm; 300 lux " << bright_near
            << " and " << bright_far << " mm\n";
  EXPECT_GT(bright_far, 10.0);
  EXPECT_GT(bright_far, 3 * std::abs(bright_near));
  EXPECT_GT(bright_far, dim_far + 10.0);
}

TEST(RigRender, SameSeedSameBytes) {
  RigScene scene = Scene(1280, 720);
  cv::RNG a(42), b(42), c(43);
  std::string first = Png(rig::RenderFrame(scene, {5, 5, 600}, Light{120}, a));
  EXPECT_EQ(first, Png(rig::RenderFrame(scene, {5, 5, 600}, Light{120}, b)));
  EXPECT_NE(first, Png(rig::RenderFrame(scene, {5, 5, 600}, Light{120}, c)));
}

TEST(DecodeFrame, DecodesPngAndRawAlike) {
  RigScene scene = Scene(640, 480);
  cv::RNG rng(1);
  cv::Mat image = rig::RenderFrame(scene, {0, 0, 500}, Light{150}, rng);
  std::string png = Png(image);
  vision::FrameView encoded;
  encoded.encoded = png;
  auto a = vision::DecodeFrame(encoded, {});
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(cv::norm(*a, image, cv::NORM_INF), 0);

  std::string pixels(reinterpret_cast<const char*>(image.data), image.total());
  vision::FrameView raw;
  raw.width = 640;
  raw.height = 480;
  raw.channels = 1;
  raw.pixels = pixels;
  auto b = vision::DecodeFrame(raw, {});
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ(cv::norm(*b, image, cv::NORM_INF), 0);

  cv::Mat bgr;
  cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  std::string bgr_pixels(reinterpret_cast<const char*>(bgr.data), bgr.total() * 3);
  raw.channels = 3;
  raw.pixels = bgr_pixels;
  auto c = vision::DecodeFrame(raw, {});
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_LE(cv::norm(*c, image, cv::NORM_INF), 1);
}

// A frame too small to hold a readable marker is refused with its reason, encoded or
// raw; the smallest side taken is kMinFrameSide.
TEST(DecodeFrame, RefusesAFrameTooSmallToHoldAMarker) {
  for (int side : {1, 31, 32}) {
    cv::Mat image(side, side + 1, CV_8UC1, cv::Scalar(128));
    std::string png = Png(image);
    vision::FrameView encoded;
    encoded.encoded = png;
    std::string pixels(reinterpret_cast<const char*>(image.data), image.total());
    vision::FrameView raw;
    raw.width = side + 1;
    raw.height = side;
    raw.channels = 1;
    raw.pixels = pixels;
    for (const vision::FrameView& f : {encoded, raw}) {
      auto r = vision::DecodeFrame(f, {});
      if (side >= vision::kMinFrameSide) {
        EXPECT_TRUE(r.ok()) << side << ": " << r.status().ToString();
        continue;
      }
      ASSERT_FALSE(r.ok()) << side;
      EXPECT_EQ(r.status().code(), Code::kInvalidArgument);
      EXPECT_EQ(r.status().reason(), "FRAME_TOO_SMALL");
      EXPECT_NE(r.status().message().find("at least 32 pixels each way"),
                std::string::npos)
          << r.status().message();
    }
  }
}

TEST(DecodeFrame, RefusesCorruptTruncatedAndOversizedFrames) {
  RigScene scene = Scene(640, 480);
  cv::RNG rng(1);
  std::string png = Png(rig::RenderFrame(scene, {0, 0, 500}, Light{150}, rng));
  auto code_of = [](const vision::FrameView& f, vision::FrameLimits limits = {}) {
    auto r = vision::DecodeFrame(f, limits);
    return r.ok() ? Code::kOk : r.status().code();
  };
  vision::FrameView f;
  std::string garbage = "this is not an image at all";
  f.encoded = garbage;
  EXPECT_EQ(code_of(f), Code::kInvalidArgument);
  std::string truncated = png.substr(0, png.size() / 2);
  f.encoded = truncated;
  EXPECT_EQ(code_of(f), Code::kInvalidArgument);
  std::string corrupt = png;
  for (size_t i = 100; i < corrupt.size(); i += 7)
    corrupt[i] = static_cast<char>(corrupt[i] ^ 0x5a);
  f.encoded = corrupt;
  EXPECT_EQ(code_of(f), Code::kInvalidArgument);
  f.encoded = png;
  vision::FrameLimits tiny;
  tiny.max_frame_bytes = png.size() - 1;
  EXPECT_EQ(code_of(f, tiny), Code::kResourceExhausted);
  vision::FrameLimits few_pixels;
  few_pixels.max_pixels = 640 * 480 - 1;
  EXPECT_EQ(code_of(f, few_pixels), Code::kResourceExhausted);

  vision::FrameView raw;
  std::string pixels(640 * 480 - 1, '\x80');
  raw.width = 640;
  raw.height = 480;
  raw.channels = 1;
  raw.pixels = pixels;
  auto mismatch = vision::DecodeFrame(raw, {});
  ASSERT_FALSE(mismatch.ok());
  EXPECT_NE(mismatch.status().message().find("needs 307200"), std::string::npos);
  raw.channels = 2;
  EXPECT_EQ(code_of(raw), Code::kInvalidArgument);
  EXPECT_EQ(code_of(vision::FrameView{}), Code::kInvalidArgument);
}

TEST(IntrinsicsYaml, RoundTripsAndNamesWhatIsMissing) {
  Intrinsics in{812.5, 810.25, 320.5, 241, {-0.1, 0.02, 0.001, -0.002, 0.003}, 640, 480};
  auto back = vision::ParseIntrinsicsYaml(vision::IntrinsicsToYaml(in));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->fx, in.fx);
  EXPECT_EQ(back->cy, in.cy);
  EXPECT_EQ(back->distortion, in.distortion);
  EXPECT_EQ(back->width, 640);

  auto missing = vision::ParseIntrinsicsYaml("%YAML:1.0\n---\nimage_width: 640\n");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("camera_matrix"), std::string::npos);
  EXPECT_FALSE(vision::ParseIntrinsicsYaml("not: [yaml").ok());
  EXPECT_EQ(vision::ReadIntrinsicsYaml("/nonexistent.yml").status().code(),
            Code::kNotFound);
}

vision::Detection FrameAt(double z, bool found) {
  vision::Detection d;
  d.rejected_candidates = 2;
  if (found) {
    vision::MarkerPose m;
    m.z_mm = z;
    m.x_mm = z / 100;
    m.tracked = true;
    d.markers.push_back(m);
  }
  return d;
}

TEST(AggregateStop, MedianAndSpreadOfTheFramesFound) {
  auto frame = FrameAt;
  auto s = vision::AggregateStop({frame(500, true), frame(502, true), frame(900, true),
                                  frame(0, false), frame(501, true)},
                                 7, vision::Settling::kNone);
  ASSERT_TRUE(s.ok());
  EXPECT_DOUBLE_EQ(s->z_mm,
                   501.5);  // median of 500, 501, 502, 900: the outlier is ignored
  EXPECT_DOUBLE_EQ(s->stats.z_spread_mm, 1.0);
  EXPECT_EQ(s->stats.frames, 7);
  EXPECT_EQ(s->stats.frames_used, 5);
  EXPECT_EQ(s->stats.frames_found, 4);

  auto none = vision::AggregateStop({frame(0, false), frame(0, false)}, 2,
                                    vision::Settling::kNone);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("not found in any of the 2 frames used"),
            std::string::npos);
  EXPECT_NE(none.status().message().find("4 candidates rejected"), std::string::npos);
}

// The first frames after the rail stops read far while the focus settles; then a
// detector misreads one frame. The settled tail starts where the poses agree, and the
// misread frame is left out.
TEST(AggregateStop, FindsTheSettledTailAndLeavesOutOutliers) {
  std::vector<vision::Detection> frames;
  for (double z : {531.0, 512.0, 504.2, 500.1, 499.8, 500.3, 470.0, 500.0, 499.9})
    frames.push_back(FrameAt(z, true));
  frames.push_back(FrameAt(0, false));
  auto s = vision::AggregateStop(frames, 10, vision::Settling::kFind);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->stats.frames_used, 7);  // from 500.1 on: 504.2 is 4 mm off, beyond 1 mm
  EXPECT_EQ(s->stats.frames_found, 6);
  EXPECT_EQ(s->stats.frames_outliers, 1);  // 470
  EXPECT_DOUBLE_EQ(s->z_mm, 500.0);
  // Kept as given, the same frames give the median of all nine.
  auto all = vision::AggregateStop(frames, 10, vision::Settling::kNone);
  EXPECT_DOUBLE_EQ(all->z_mm, 500.1);
  EXPECT_EQ(all->stats.frames_outliers, 0);
}

TEST(FindSettledFrames, FewFramesAreAllUsedAndAStillStopDropsNothing) {
  auto two = vision::FindSettledFrames({510, NAN, 500});
  EXPECT_EQ(two.first, 0);
  EXPECT_EQ(two.used, (std::vector<bool>{true, false, true}));
  auto still = vision::FindSettledFrames({800.2, 800.1, 799.9, 800.0});
  EXPECT_EQ(still.first, 0);
  EXPECT_EQ(still.outliers, 0);
}

}  // namespace
}  // namespace luxpose
