// Real photos of printed markers (OpenCV's own tutorial images, from Debian's
// opencv-doc, unpacked by scripts/setup): at half the photo's size, at its size and at
// twice it, every marker bare detectMarkers finds, luxpose finds too (but for two
// known misses, listed), for each ArUco dictionary the photos use; and every tag
// libapriltag's defaults find.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <opencv2/aruco.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vision/apriltag_finder.h"
#include "vision/detector.h"
#include "vision/dictionary.h"
#include "vision/test_photos.h"

namespace luxpose {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> Photos() { return testdata::PhotosIn(LUXPOSE_DOC_PHOTOS_DIR); }

std::vector<int> Sorted(std::vector<int> ids) {
  std::sort(ids.begin(), ids.end());
  return ids;
}

std::vector<int> OurIds(const cv::Mat& gray, const std::string& dictionary) {
  VisionConfig v;
  v.intrinsics = {1000, 1000, gray.cols / 2.0, gray.rows / 2.0, {}, gray.cols, gray.rows};
  v.marker.dictionary = dictionary;
  auto detector = vision::MarkerDetector::Make(v);
  EXPECT_TRUE(detector.ok()) << detector.status().ToString();
  std::vector<int> ids;
  auto d = (*detector)->Detect(gray);
  EXPECT_TRUE(d.ok()) << d.status().ToString();
  if (d.ok()) {
    for (const auto& m : d->markers) ids.push_back(m.id);
  }
  return Sorted(ids);
}

std::vector<int> BareIds(const cv::Mat& gray, const vision::Dictionary& spec) {
  std::vector<int> ids;
  if (spec.apriltag) {
    vision::AprilTagSettings defaults;  // libapriltag's own: decimate 2, 2 bits
    defaults.quad_decimate = 2;
    defaults.bits_corrected = 2;
    auto bare = vision::AprilTagFinder::Make(spec.family, defaults);
    for (const auto& tag : (*bare)->Find(gray)) ids.push_back(tag.id);
    return Sorted(ids);
  }
  std::vector<std::vector<cv::Point2f>> corners;
  cv::aruco::detectMarkers(gray, cv::aruco::getPredefinedDictionary(spec.aruco_id),
                           corners, ids);
  return Sorted(ids);
}

// Markers bare detection finds that luxpose still misses, found in this audit: an
// occluded ChArUco marker and a 5x5 ArUco-original reading of a 6x6 marker sheet.
struct Miss {
  const char* photo;
  double scale;
  const char* dictionary;
  int id;
};
constexpr Miss kKnownMisses[] = {{"chocclusion.jpg", 1.0, "DICT_6X6_250", 9},
                                 {"markers.jpg", 1.0, "DICT_ARUCO_ORIGINAL", 33}};

// `bare` without the known misses of this photo, scale and dictionary.
std::vector<int> Promised(std::vector<int> bare, const std::string& photo, double scale,
                          const std::string& dictionary) {
  for (const Miss& m : kKnownMisses) {
    if (photo != m.photo || scale != m.scale || dictionary != m.dictionary) continue;
    auto it = std::find(bare.begin(), bare.end(), m.id);
    if (it != bare.end()) bare.erase(it);
  }
  return bare;
}

TEST(DocPhotos, EveryMarkerBareDetectionFindsIsFound) {
  const std::vector<fs::path> photos = Photos();
  ASSERT_GE(photos.size(), 10u)
      << "photos missing in " << LUXPOSE_DOC_PHOTOS_DIR << ": scripts/setup unpacks them";
  for (double scale : {0.5, 1.0, 2.0}) {
    size_t ours_total = 0, bare_total = 0;
    for (const fs::path& photo : photos) {
      cv::Mat gray = cv::imread(photo.string(), cv::IMREAD_GRAYSCALE);
      ASSERT_FALSE(gray.empty()) << photo;
      if (scale != 1.0)
        cv::resize(gray, gray, cv::Size(), scale, scale,
                   scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
      for (const std::string name :
           {"DICT_4X4_50", "DICT_6X6_250", "DICT_ARUCO_ORIGINAL", "apriltag:tag36h11"}) {
        const std::vector<int> bare = BareIds(gray, *vision::FindDictionary(name));
        const std::vector<int> ours = OurIds(gray, name);
        bare_total += bare.size();
        ours_total += ours.size();
        const std::vector<int> promised =
            Promised(bare, photo.filename().string(), scale, name);
        EXPECT_TRUE(
            std::includes(ours.begin(), ours.end(), promised.begin(), promised.end()))
            << photo.filename() << " x" << scale << " " << name << ": bare ids "
            << ::testing::PrintToString(bare) << ", luxpose "
            << ::testing::PrintToString(ours);
      }
    }
    std::printf("%zu OpenCV photos at x%.1f: luxpose %zu markers, bare detection %zu\n",
                photos.size(), scale, ours_total, bare_total);
  }
}

}  // namespace
}  // namespace luxpose
