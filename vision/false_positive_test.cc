// Marker-free natural photos (Debian's python3-skimage sample images, unpacked by
// scripts/setup) must yield no marker for any dictionary. Bare ArUco finds 4x4 markers
// in two of them (a starfield, a cup of coffee); the border check must not.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/aruco.hpp>
#include <opencv2/imgcodecs.hpp>

#include "vision/detector.h"
#include "vision/dictionary.h"
#include "vision/test_photos.h"

namespace luxpose {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> Photos() { return testdata::PhotosIn(LUXPOSE_PHOTOS_DIR); }

TEST(FalsePositives, NaturalPhotosHoldNoMarkerOfAnyDictionary) {
  std::vector<fs::path> photos = Photos();
  ASSERT_GE(photos.size(), 15u)
      << "photos missing in " << LUXPOSE_PHOTOS_DIR << ": scripts/setup unpacks them";
  int bare_hits = 0;
  for (const fs::path& photo : photos) {
    cv::Mat gray = cv::imread(photo.string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(gray.empty()) << photo;
    for (const std::string& name : vision::DictionaryNames()) {
      VisionConfig v;
      v.intrinsics = {1000, 1000,      gray.cols / 2.0, gray.rows / 2.0,
                      {},   gray.cols, gray.rows};
      v.marker.dictionary = name;
      auto detector = vision::MarkerDetector::Make(v);
      ASSERT_TRUE(detector.ok()) << detector.status().ToString();
      auto d = (*detector)->Detect(gray);
      ASSERT_TRUE(d.ok());
      EXPECT_TRUE(d->markers.empty())
          << photo.filename() << ", " << name << ": id " << d->markers[0].id;
      auto spec = vision::FindDictionary(name);
      if (spec->apriltag) continue;
      std::vector<std::vector<cv::Point2f>> corners;
      std::vector<int> ids;
      cv::aruco::detectMarkers(gray, cv::aruco::getPredefinedDictionary(spec->aruco_id),
                               corners, ids);
      bare_hits += static_cast<int>(ids.size());
    }
  }
  std::cout << photos.size() << " photos x " << vision::DictionaryNames().size()
            << " dictionaries: no marker found; bare ArUco found " << bare_hits << "\n";
}

}  // namespace
}  // namespace luxpose
