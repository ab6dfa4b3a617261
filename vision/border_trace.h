// BorderTracer: the borders of a binary image, as cv::findContours(RETR_LIST,
// CHAIN_APPROX_NONE) finds them (Suzuki and Abe's border following, 8-connected), but
// only those of a wanted length are handed out, and none is allocated.
//
// A thresholded camera frame holds tens of thousands of borders around sensor noise,
// each a few points long; findContours stores and copies every one of them, and that is
// most of what a marker search costs. Here every border is followed in one reused
// buffer, and only the ones between min and max points reach the caller: the same
// points, in the same order, from the same starting point, as findContours gives.
//
// One tracer per thread; not safe for concurrent use.
#pragma once

#include <cstddef>
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

namespace luxpose::vision {

class BorderTracer {
 public:
  // The image to trace: width x height, CV_8U, every pixel 0 or 1, written by the
  // caller into Binary() (a view into a buffer one pixel wider on every side, kept at
  // 0), e.g. as cv::adaptiveThreshold's destination with maxValue 1.
  cv::Mat Binary(cv::Size size);

  // Follows every border of Binary() in findContours' order and calls `on_border`
  // with the ones of min_points..max_points points (image coordinates). Marks the
  // buffer as it goes: call Binary() again before the next image.
  void Trace(size_t min_points, size_t max_points,
             const std::function<void(const std::vector<cv::Point>&)>& on_border);

 private:
  // Follows the border starting at `start` (a hole's when `hole`), marking it; its
  // points go to points_ while there are at most `keep` of them. The border's length.
  size_t Follow(signed char* start, cv::Point origin, bool hole, size_t keep);

  cv::Mat padded_;  // CV_8U, the image with a zero frame of one pixel (read as signed)
  cv::Size size_;
  std::vector<cv::Point> points_;
};

}  // namespace luxpose::vision
