// SearchAruco against cv::aruco::detectMarkers on the same images: OpenCV's tutorial
// photos at three scales, noisy rig frames from near to far, natural photos without a
// marker. Same ids, same corners and same rejected candidates, in the same order, with
// OpenCV's default parameters and with MarkerDetector's.
#include "vision/aruco_search.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rig/render.h"
#include "vision/test_photos.h"

namespace luxpose::vision {
namespace {

using Quads = std::vector<std::vector<cv::Point2f>>;

cv::Ptr<cv::aruco::DetectorParameters> Defaults() {
  return cv::aruco::DetectorParameters::create();
}

cv::Ptr<cv::aruco::DetectorParameters> Detectors() {
  auto p = cv::aruco::DetectorParameters::create();
  p->minMarkerDistanceRate = 0.01;  // as MarkerDetector::Make sets it
  return p;
}

// Returns the number of markers both found.
size_t ExpectSame(const cv::Mat& gray, int dictionary,
                  const cv::Ptr<cv::aruco::DetectorParameters>& params,
                  const std::string& what) {
  auto dict = cv::aruco::getPredefinedDictionary(dictionary);
  Quads corners, rejected;
  std::vector<int> ids;
  cv::aruco::detectMarkers(gray, dict, corners, ids, params, rejected);
  ArucoFound ours = SearchAruco(gray, *dict, *params);
  EXPECT_EQ(ours.ids, ids) << what;
  EXPECT_EQ(ours.corners, corners) << what;
  EXPECT_EQ(ours.rejected, rejected) << what;
  return ids.size();
}

TEST(ArucoSearch, TutorialPhotosGiveDetectMarkersResultsAtEveryScale) {
  auto photos = testdata::PhotosIn(LUXPOSE_DOC_PHOTOS_DIR);
  ASSERT_GE(photos.size(), 10u) << "scripts/setup unpacks them";
  size_t found = 0;
  for (double scale : {0.5, 1.0, 2.0}) {
    for (const auto& photo : photos) {
      cv::Mat gray = cv::imread(photo.string(), cv::IMREAD_GRAYSCALE);
      ASSERT_FALSE(gray.empty()) << photo;
      if (scale != 1.0)
        cv::resize(gray, gray, cv::Size(), scale, scale,
                   scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
      const std::string what = photo.filename().string() + " x" + std::to_string(scale);
      for (int dictionary : {cv::aruco::DICT_4X4_50, cv::aruco::DICT_6X6_250,
                             cv::aruco::DICT_ARUCO_ORIGINAL}) {
        found += ExpectSame(gray, dictionary, Defaults(), what);
        found += ExpectSame(gray, dictionary, Detectors(), what);
      }
    }
  }
  EXPECT_GT(found, 500u);  // the photos hold markers: the comparison is not of nothing
}

TEST(ArucoSearch, RigFramesGiveDetectMarkersResultsFromNearToFar) {
  cv::RNG rng(11);
  for (auto [w, h, f] : {std::tuple{1280, 720, 1000.0}, {1920, 1080, 1000.0}}) {
    rig::RigScene scene;
    scene.intrinsics = {f, f, w / 2.0, h / 2.0, {}, w, h};
    size_t found = 0;
    for (double z : {220.0, 400.0, 700.0, 1060.0, 1600.0}) {
      cv::Mat frame = rig::RenderFrame(scene, {25, -15, z}, {150, false}, rng);
      const std::string what = std::to_string(w) + " z " + std::to_string(z);
      found += ExpectSame(frame, cv::aruco::DICT_6X6_250, Detectors(), what);
      found += ExpectSame(frame, cv::aruco::DICT_6X6_250, Defaults(), what);
    }
    EXPECT_GE(found, 8u) << w;
  }
}

TEST(ArucoSearch, PhotosWithoutMarkersGiveTheSameRejectedCandidates) {
  auto photos = testdata::PhotosIn(LUXPOSE_PHOTOS_DIR);
  ASSERT_GE(photos.size(), 5u) << "scripts/setup unpacks them";
  for (const auto& photo : photos) {
    cv::Mat gray = cv::imread(photo.string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(gray.empty()) << photo;
    ExpectSame(gray, cv::aruco::DICT_6X6_250, Detectors(), photo.filename().string());
  }
}

}  // namespace
}  // namespace luxpose::vision
