// AprilTag families through libapriltag, on frames the rig renders with each family's
// own tag images; OpenCV's AprilTag names must give the same detector.
#include <gtest/gtest.h>

#include <opencv2/aruco.hpp>

#include "rig/render.h"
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
