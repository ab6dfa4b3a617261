#include "vision/border_trace.h"

namespace luxpose::vision {
namespace {

// The eight neighbours, counter-clockwise from the right (y grows downwards), as
// findContours numbers them.
constexpr int kStepX[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kStepY[8] = {0, -1, -1, -1, 0, 1, 1, 1};

// Marks: a pixel of a followed border, and one whose right neighbour is background
// (no border starts there again).
constexpr signed char kFollowed = 2;
constexpr signed char kRightBound = static_cast<signed char>(kFollowed | -128);

}  // namespace

cv::Mat BorderTracer::Binary(cv::Size size) {
  size_ = size;
  padded_.create(size.height + 2, size.width + 2, CV_8U);
  padded_.row(0).setTo(0);
  padded_.row(size.height + 1).setTo(0);
  padded_.col(0).setTo(0);
  padded_.col(size.width + 1).setTo(0);
  return padded_(cv::Rect(1, 1, size.width, size.height));
}

size_t BorderTracer::Follow(signed char* start, cv::Point origin, bool hole,
                            size_t keep) {
  const int step = static_cast<int>(padded_.step[0]);
  int delta[16];
  for (int k = 0; k < 8; ++k) delta[k] = delta[k + 8] = kStepX[k] + kStepY[k] * step;
  points_.clear();
  size_t length = 0;
  auto add = [&](cv::Point p) {
    if (length++ < keep) points_.push_back(p);
  };

  // The first neighbour, clockwise from the left (an outer border) or the right (a hole).
  int s_end = hole ? 0 : 4, s = s_end;
  signed char* first = nullptr;
  do {
    s = (s - 1) & 7;
    first = start + delta[s];
  } while (*first == 0 && s != s_end);
  if (s == s_end) {  // a single pixel
    *start = kRightBound;
    add(origin);
    return length;
  }

  cv::Point pt = origin;
  signed char* here = start;
  for (;;) {
    // Counter-clockwise from the last direction to the next foreground neighbour.
    s_end = s;
    signed char* next = here;
    while (s < 15) {
      next = here + delta[++s];
      if (*next != 0) break;
    }
    s &= 7;
    if (static_cast<unsigned>(s - 1) < static_cast<unsigned>(s_end)) {
      *here = kRightBound;
    } else if (*here == 1) {
      *here = kFollowed;
    }
    add(pt);
    pt += cv::Point(kStepX[s], kStepY[s]);
    if (next == start && here == first) break;
    here = next;
    s = (s + 4) & 7;
  }
  return length;
}

void BorderTracer::Trace(
    size_t min_points, size_t max_points,
    const std::function<void(const std::vector<cv::Point>&)>& on_border) {
  for (int y = 1; y <= size_.height; ++y) {
    signed char* row = reinterpret_cast<signed char*>(padded_.ptr<uchar>(y));
    signed char prev = 0;
    for (int x = 1; x <= size_.width; ++x) {
      const signed char p = row[x];
      if (p == prev) continue;
      const bool outer = prev == 0 && p == 1;
      const bool hole = !outer && p == 0 && prev >= 1;
      if (outer || hole) {
        const int at = hole ? x - 1 : x;
        size_t length = Follow(row + at, cv::Point(at - 1, y - 1), hole, max_points + 1);
        if (length >= min_points && length <= max_points) on_border(points_);
      }
      prev = row[x];  // as marked: a border's right end starts no hole
    }
  }
}

}  // namespace luxpose::vision
