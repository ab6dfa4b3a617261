// Markers turned away from the camera, 0 to 70 degrees: luxpose against bare OpenCV
// ArUco with its own subpixel corner refinement (the strongest of its peers at a tilt),
// on ideal 1920x1080 renders through a known camera.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <optional>

#include "rig/render.h"
#include "rig/scenes.h"
#include "vision/detector.h"

namespace luxpose {
namespace {

using rig::Light;
using rig::MarkerPlacement;
using rig::RigScene;

// Frames, the markers each detector found, and the z errors on the frames both found
// (the fair comparison of accuracy).
struct Tally {
  int frames = 0, ours = 0, subpix = 0, both = 0;
  double ours_abs_z = 0, subpix_abs_z = 0;
  void Add(std::optional<double> our_z, std::optional<double> subpix_z, double truth) {
    ++frames;
    ours += our_z.has_value();
    subpix += subpix_z.has_value();
    if (!our_z || !subpix_z) return;
    ++both;
    ours_abs_z += std::abs(*our_z - truth);
    subpix_abs_z += std::abs(*subpix_z - truth);
  }
  double OurMae() const { return both ? ours_abs_z / both : 0; }
  double SubpixMae() const { return both ? subpix_abs_z / both : 0; }
};

std::shared_ptr<const vision::MarkerDetector> Ours(const RigScene& s) {
  VisionConfig v;
  v.intrinsics = s.intrinsics;
  v.marker.dictionary = s.dictionary;
  v.marker.side_mm = s.marker_mm;
  return *vision::MarkerDetector::Make(v);
}

// Bare detectMarkers with CORNER_REFINE_SUBPIX, pose by IPPE on its corners.
std::optional<double> SubpixZ(const RigScene& s, const cv::Mat& image) {
  static const auto dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_6X6_250);
  auto params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(image, dict, corners, ids, params);
  const Intrinsics& in = s.intrinsics;
  cv::Mat camera = (cv::Mat_<double>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
  const float h = static_cast<float>(s.marker_mm / 2);
  std::vector<cv::Point3f> object = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
  for (size_t k = 0; k < ids.size(); ++k) {
    if (ids[k] != s.marker_id) continue;
    cv::Mat rvec, tvec;
    cv::solvePnP(object, corners[k], camera, cv::Mat(), rvec, tvec, false,
                 cv::SOLVEPNP_IPPE_SQUARE);
    return tvec.at<double>(2);
  }
  return std::nullopt;
}

// At every angle from 0 to 70 degrees in steps of 10 (rig::TiltedFrames: 60 frames an
// angle, turned either way): luxpose finds every marker bare ArUco subpix finds, and
// its z MAE is no larger.
TEST(Tilt, FoundAndAccurateAtEveryAngleAsArucoSubpix) {
  std::printf(
      "tilt  found: luxpose / subpix   z MAE mm (both found): luxpose / subpix\n");
  const RigScene scene = rig::TiltScene();
  auto detector = Ours(scene);
  for (int angle = 0; angle <= 70; angle += 10) {
    Tally t;
    for (const rig::TiltedFrame& f : rig::TiltedFrames(angle)) {
      auto d = detector->Detect(f.image);
      std::optional<double> z;
      if (d.ok()) {
        for (const auto& m : d->markers) z = m.id == f.id ? m.z_mm : z;
      }
      RigScene of = scene;
      of.marker_id = f.id;
      t.Add(z, SubpixZ(of, f.image), f.true_z_mm);
    }
    std::printf("%3d°  %2d / %2d of %d   %.2f / %.2f (%d found by both)\n", angle, t.ours,
                t.subpix, t.frames, t.OurMae(), t.SubpixMae(), t.both);
    EXPECT_GE(t.ours, t.subpix) << angle << " degrees";
    EXPECT_LE(t.OurMae(), t.SubpixMae()) << angle << " degrees";
  }
}

}  // namespace
}  // namespace luxpose
