// AprilTag families through libapriltag, on frames the rig renders with each family's
// own tag images; OpenCV's AprilTag names must give the same detector.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>

#include "rig/render.h"
#include "rig/scenes.h"
#include "vision/detector.h"
#include "vision/dictionary.h"
#include "vision/marker_image.h"

namespace luxpose {
namespace {

using rig::Light;
using rig::MarkerPlacement;
using rig::RigScene;

RigScene TagScene(const std::string& dictionary, int id, int width, int height) {
  RigScene s;
  s.intrinsics = {1000, 1000, width / 2.0, height / 2.0, {}, width, height};
  s.dictionary = dictionary;
  s.marker_id = id;
  return s;
}

std::shared_ptr<const vision::MarkerDetector> DetectorFor(const RigScene& s) {
  VisionConfig v;
  v.intrinsics = s.intrinsics;
  v.marker.dictionary = s.dictionary;
  v.marker.side_mm = s.marker_mm;
  auto d = vision::MarkerDetector::Make(v);
  EXPECT_TRUE(d.ok()) << d.status().ToString();
  return d.ok() ? *d : nullptr;
}

// Every family libapriltag ships, with an id near the end of the family: found once,
// with the right id, and its pose within 1% in z and 1 mm laterally, at 720p and 1080p
// (which searches quads on a decimated frame).
TEST(AprilTag, EveryFamilyGivesTheTruePoseOfAnIdealFrame) {
  for (const std::string& name : vision::DictionaryNames()) {
    auto dict = vision::FindDictionary(name);
    ASSERT_TRUE(dict.ok());
    if (!dict->apriltag) continue;
    for (auto [w, h] : {std::pair{1280, 720}, {1920, 1080}}) {
      RigScene scene = TagScene(name, dict->size - 3, w, h);
      auto detector = DetectorFor(scene);
      ASSERT_NE(detector, nullptr);
      for (MarkerPlacement where : {MarkerPlacement{0, 0, 400}, {30, -20, 900}}) {
        cv::RNG rng(5);
        cv::Mat image = rig::RenderFrame(scene, where, Light{150, true}, rng);
        auto d = detector->Detect(image);
        ASSERT_TRUE(d.ok()) << d.status().ToString();
        ASSERT_EQ(d->markers.size(), 1u) << name << " " << w << " z " << where.z_mm;
        const vision::MarkerPose& m = d->markers[0];
        EXPECT_EQ(m.id, scene.marker_id) << name;
        EXPECT_TRUE(m.tracked);
        EXPECT_NEAR(m.z_mm, where.z_mm, 0.01 * where.z_mm) << name << " " << w;
        EXPECT_NEAR(m.x_mm, where.x_mm, 1.0) << name << " " << w;
        EXPECT_NEAR(m.y_mm, where.y_mm, 1.0) << name << " " << w;
        EXPECT_LT(m.reprojection_px, 0.5) << name;
      }
    }
  }
}

// OpenCV's DICT_APRILTAG_36h11 codes are libapriltag's tag36h11, turned 180 degrees:
// OpenCV's aruco reads libapriltag's tag 123 as 123, starting from the drawn
// bottom-right corner. Ours start from the drawn top-left, as for ArUco markers.
TEST(AprilTag, OpenCvNamesGoToLibapriltagWithArucoCornerOrder) {
  RigScene scene = TagScene("DICT_APRILTAG_36h11", 123, 1280, 720);
  cv::RNG rng(9);
  cv::Mat image = rig::RenderFrame(scene, {20, 10, 500}, Light{150, true}, rng);
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(
      image, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11), corners,
      ids);
  ASSERT_EQ(ids, std::vector<int>{123});

  auto spec = vision::FindDictionary("DICT_APRILTAG_36h11");
  ASSERT_TRUE(spec.ok());
  EXPECT_TRUE(spec->apriltag);
  EXPECT_EQ(spec->family, "tag36h11");
  EXPECT_EQ(spec->size, 587);
  auto finder = vision::AprilTagFinder::Make(
      "tag36h11", vision::DefaultAprilTagSettings(*spec, 1280));
  ASSERT_TRUE(finder.ok());
  auto tags = (*finder)->Find(image);
  ASSERT_EQ(tags.size(), 1u);
  EXPECT_EQ(tags[0].id, 123);
  // The tag's centre projects to (680, 380) and it is 80 px wide.
  EXPECT_LT(cv::norm(tags[0].corners[0] - cv::Point2f(640, 340)), 1.0);
  for (int k = 0; k < 4; ++k) {
    EXPECT_LT(cv::norm(tags[0].corners[k] - corners[0][(k + 2) % 4]), 1.5) << k;
  }
}

// Every camera of a family decodes with one table (tag36h11's is about 35 MB): asked
// twice, the same; a camera's detector gone, the others still decode.
TEST(AprilTag, CamerasOfAFamilyShareOneDecodeTable) {
  auto a = vision::SharedAprilTagFamily::Get("tag36h11", 2);
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(vision::SharedAprilTagFamily::Get("tag36h11", 2), a);
  EXPECT_NE(vision::SharedAprilTagFamily::Get("tag36h11", 1), a);
  EXPECT_EQ(vision::SharedAprilTagFamily::Get("tag99h1", 2), nullptr);

  RigScene scene = TagScene("apriltag:tag36h11", 42, 1280, 720);
  auto first = DetectorFor(scene);
  auto second = DetectorFor(scene);
  ASSERT_NE(second, nullptr);
  cv::RNG rng(6);
  cv::Mat image = rig::RenderFrame(scene, {-30, 20, 600}, Light{150, true}, rng);
  ASSERT_EQ(first->Detect(image)->markers.size(), 1u);
  first.reset();
  a.reset();
  for (int round = 0; round < 2; ++round) {
    auto d = second->Detect(image);
    ASSERT_TRUE(d.ok()) << d.status().ToString();
    ASSERT_EQ(d->markers.size(), 1u);
    EXPECT_EQ(d->markers[0].id, 42);
  }
}

// Where a fronto-parallel square's diagonals cross, on the plane z = `z_mm`: the
// projection of its centre, whichever of the two poses a solver would pick.
cv::Point2d CentreOnPlane(const vision::MarkerPose& m, const Intrinsics& in,
                          double z_mm) {
  const cv::Point2d a = m.corners[0], b = m.corners[1], c = m.corners[2],
                    d = m.corners[3];
  const cv::Point2d r = c - a, s = d - b;
  const double t = ((b - a).x * s.y - (b - a).y * s.x) / (r.x * s.y - r.y * s.x);
  const cv::Point2d px = a + t * r;
  return {(px.x - in.cx) * z_mm / in.fx, (px.y - in.cy) * z_mm / in.fy};
}

// Corners in OpenCV's pixel convention (a pixel's centre at whole coordinates), as for
// ArUco markers: tags at 400 mm, nine places across the view and five ids, facing the
// camera and turned 25 degrees, their centres within 0.02 mm laterally on average (a
// half-pixel offset would be 0.2 mm) and within 0.1 mm each, at 1280x720 and
// 1920x1080 (quads decimated by 2). Turned (a pose without the ambiguity of a square
// seen face on), the tag at (43.750, 77.316, 400) reads x and y within 0.02 mm.
TEST(AprilTag, LateralPositionHasNoHalfPixelOffset) {
  for (auto [w, h] : {std::pair{1280, 720}, {1920, 1080}}) {
    double sum_x = 0, sum_y = 0, worst = 0;
    int n = 0;
    for (int id : {3, 17, 42, 99, 123}) {
      for (double yaw : {0.0, 25.0}) {
        RigScene scene = TagScene("apriltag:tag36h11", id, w, h);
        scene.yaw_deg = yaw;
        auto detector = DetectorFor(scene);
        for (double u : {-0.25, 0.0, 0.25}) {
          for (double v : {-0.4, -0.2, 0.0}) {
            MarkerPlacement where{43.750 + u * 400, 77.316 + v * 400, 400};
            cv::RNG rng(id);
            cv::Mat image = rig::RenderFrame(scene, where, Light{150, true}, rng);
            auto d = detector->Detect(image);
            ASSERT_TRUE(d.ok() && d->FirstTracked()) << id << " at " << where.x_mm;
            const vision::MarkerPose& m = *d->FirstTracked();
            const cv::Point2d c = CentreOnPlane(m, scene.intrinsics, where.z_mm);
            const double dx = c.x - where.x_mm, dy = c.y - where.y_mm;
            sum_x += dx, sum_y += dy, ++n;
            worst = std::max({worst, std::abs(dx), std::abs(dy)});
            if (u == 0 && v == 0 && yaw > 0) {
              EXPECT_NEAR(m.x_mm, where.x_mm, 0.02) << id << " " << w;
              EXPECT_NEAR(m.y_mm, where.y_mm, 0.02) << id << " " << w;
            }
          }
        }
      }
    }
    std::printf(
        "tag36h11 at 400 mm, %dx%d, %d tags: centre mean x %+.3f mm, y %+.3f mm, "
        "worst %.3f mm\n",
        w, h, n, sum_x / n, sum_y / n, worst);
    EXPECT_LT(std::abs(sum_x / n), 0.02) << w;
    EXPECT_LT(std::abs(sum_y / n), 0.02) << w;
    EXPECT_LT(worst, 0.1) << w;
  }
}

// libapriltag with its own defaults (quads on a frame decimated by 2, two bits
// corrected): the peer luxpose must find at least what it finds.
std::vector<int> BareIds(const cv::Mat& image) {
  vision::AprilTagSettings defaults;
  defaults.quad_decimate = 2;
  defaults.bits_corrected = 2;
  auto bare = vision::AprilTagFinder::Make("tag36h11", defaults);
  std::vector<int> ids;
  for (const auto& tag : (*bare)->Find(image)) ids.push_back(tag.id);
  std::sort(ids.begin(), ids.end());
  return ids;
}

std::vector<int> OurIds(const RigScene& scene, const cv::Mat& image) {
  std::vector<int> ids;
  auto d = DetectorFor(scene)->Detect(image);
  EXPECT_TRUE(d.ok()) << d.status().ToString();
  if (d.ok()) {
    for (const auto& m : d->markers) ids.push_back(m.id);
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

// Small tags at 1080p: every one libapriltag's defaults find is found, at 16 to 24 px
// (quads searched on a frame decimated by 2 at most; a camera listing its ids has the
// frame searched again at full resolution when one is missing).
TEST(AprilTag, SmallTagsAreFoundAsLibapriltagsDefaultsFindThem) {
  for (double side : {16.0, 18.0, 20.0, 24.0}) {
    RigScene scene = TagScene("apriltag:tag36h11", 1, 1920, 1080);
    cv::Mat frame = rig::EightMarkersOfSide(scene, side);
    const std::vector<int> bare = BareIds(frame);
    const std::vector<int> ours = OurIds(scene, frame);
    EXPECT_TRUE(std::includes(ours.begin(), ours.end(), bare.begin(), bare.end()))
        << side << " px: ours " << ours.size() << ", bare " << bare.size();
    std::printf(
        "%4.0f px tags at 1920x1080: luxpose %zu of 8, libapriltag defaults %zu\n", side,
        ours.size(), bare.size());
    if (side >= 20) {
      EXPECT_EQ(ours.size(), 8u) << side << " px";
    }
  }
}

// A tag whose border lies 2 or 3 px from the frame's edge, on every side: found
// wherever libapriltag's defaults find it.
TEST(AprilTag, TagsAtTheFramesEdgeAreFoundAsLibapriltagsDefaultsFindThem) {
  RigScene scene = TagScene("apriltag:tag36h11", 5, 1920, 1080);
  const double z = 1000, half = scene.marker_mm / 2;  // 40 px tags
  const Intrinsics& in = scene.intrinsics;
  int ours = 0, bare = 0;
  for (double gap : {2.0, 3.0}) {
    const double left = (gap - in.cx) * z / in.fx + half;
    const double right = (in.width - 1 - gap - in.cx) * z / in.fx - half;
    const double top = (gap - in.cy) * z / in.fy + half;
    const double bottom = (in.height - 1 - gap - in.cy) * z / in.fy - half;
    for (rig::MarkerPlacement where :
         {rig::MarkerPlacement{left, 0, z}, {right, 0, z}, {0, top, z}, {0, bottom, z}}) {
      cv::RNG rng(8);
      cv::Mat frame = rig::RenderFrame(scene, where, Light{150, true}, rng);
      const bool found_bare = !BareIds(frame).empty();
      const bool found_ours = !OurIds(scene, frame).empty();
      EXPECT_TRUE(found_ours || !found_bare) << gap << " px from the edge";
      ours += found_ours, bare += found_bare;
    }
  }
  std::printf("tags 2-3 px from the edge: luxpose %d of 8, libapriltag defaults %d\n",
              ours, bare);
}

TEST(AprilTag, UnknownFamilyIsRefusedWithTheList) {
  auto d = vision::FindDictionary("apriltag:tag99h1");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code(), Code::kInvalidArgument);
  EXPECT_NE(d.status().message().find("apriltag:tagCircle49h12"), std::string::npos);
  EXPECT_FALSE(vision::DictionaryId("apriltag:tag36h11").ok());
  EXPECT_EQ(*vision::DictionarySize("apriltag:tagStandard41h12"), 2115);
}

// The images operators print: the right size, black and white only, and an id beyond
// the family refused.
TEST(AprilTag, MarkerImagesHaveTheFamilysCells) {
  auto dict = vision::FindDictionary("apriltag:tagStandard41h12");
  ASSERT_TRUE(dict.ok());
  EXPECT_EQ(dict->total_cells, 9);
  EXPECT_EQ(dict->border_cells, 5);
  auto image = vision::DrawMarkerImage(*dict, 7, 10);
  ASSERT_TRUE(image.ok());
  EXPECT_EQ(image->cols, 90);
  EXPECT_EQ(image->rows, 90);
  double lo, hi;
  cv::minMaxLoc(*image, &lo, &hi);
  EXPECT_EQ(lo, 0);
  EXPECT_EQ(hi, 255);
  EXPECT_EQ(vision::DrawMarkerImage(*dict, 2115, 10).status().code(),
            Code::kInvalidArgument);
}

}  // namespace
}  // namespace luxpose
