// BorderTracer against cv::findContours(RETR_LIST, CHAIN_APPROX_NONE) on the binary
// images a marker search makes: OpenCV's tutorial photos and noisy rig frames under
// the adaptive thresholds ArUco uses, and random pixels. Every border of the wanted
// lengths must come out the same: same points, same order, same start.
#include "vision/border_trace.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rig/render.h"
#include "vision/test_photos.h"

namespace luxpose::vision {
namespace {

using Contours = std::vector<std::vector<cv::Point>>;

Contours OpenCvBorders(const cv::Mat& binary, size_t lo, size_t hi) {
  Contours all, out;
  cv::findContours(binary, all, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  for (auto& c : all)
    if (c.size() >= lo && c.size() <= hi) out.push_back(std::move(c));
  return out;
}

Contours TracedBorders(const cv::Mat& binary, size_t lo, size_t hi) {
  BorderTracer tracer;
  cv::Mat into = tracer.Binary(binary.size());
  into.setTo(0);
  into.setTo(1, binary != 0);
  Contours out;
  tracer.Trace(lo, hi, [&](const std::vector<cv::Point>& c) { out.push_back(c); });
  return out;
}

// findContours lists borders last found first; the tracer hands them out in scan order.
void ExpectSameBorders(const cv::Mat& binary, size_t lo, size_t hi,
                       const std::string& what) {
  Contours theirs = OpenCvBorders(binary, lo, hi);
  Contours ours = TracedBorders(binary, lo, hi);
  std::reverse(theirs.begin(), theirs.end());
  ASSERT_EQ(ours.size(), theirs.size()) << what;
  for (size_t i = 0; i < ours.size(); ++i)
    ASSERT_EQ(ours[i], theirs[i]) << what << " #" << i;
}

cv::Mat Thresholded(const cv::Mat& gray, int window) {
  cv::Mat out;
  cv::adaptiveThreshold(gray, out, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY_INV,
                        window, 7);
  return out;
}

TEST(BorderTracer, RandomPixelsGiveFindContoursBordersOfEveryLength) {
  cv::RNG rng(3);
  for (int k = 0; k < 20; ++k) {
    cv::Mat noise(37 + k, 53 - k, CV_8U);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 2);
    ExpectSameBorders(noise * 255, 1, 100000, "random " + std::to_string(k));
  }
}

TEST(BorderTracer, RigFramesGiveFindContoursBordersAtEveryWindow) {
  rig::RigScene scene;
  cv::RNG rng(5);
  for (double z : {250.0, 600.0, 1000.0}) {
    cv::Mat frame = rig::RenderFrame(scene, {20, -10, z}, {150, false}, rng);
    for (int window : {3, 13, 23}) {
      ExpectSameBorders(Thresholded(frame, window), 1, 100000,
                        "z " + std::to_string(z) + " window " + std::to_string(window));
      ExpectSameBorders(Thresholded(frame, window), 38, 5120, "long only");
    }
  }
}

TEST(BorderTracer, TutorialPhotosGiveFindContoursBorders) {
  auto photos = testdata::PhotosIn(LUXPOSE_DOC_PHOTOS_DIR);
  ASSERT_GE(photos.size(), 10u) << "scripts/setup unpacks them";
  for (const auto& photo : photos) {
    cv::Mat gray = cv::imread(photo.string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(gray.empty()) << photo;
    for (int window : {3, 23})
      ExpectSameBorders(Thresholded(gray, window), 20, 100000, photo.filename().string());
  }
}

}  // namespace
}  // namespace luxpose::vision
