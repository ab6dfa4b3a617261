#include "vision/border_check.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace luxpose::vision {
namespace {

constexpr int kPxPerCell = 10;
// The strip just outside the quad, in the canonical patch's pixels (kPxPerCell a cell)
// past its edge: the first 0.3 cell, clear of the border's own blur on a marker of many
// pixels per cell. On a small or blurred marker that strip lies within a pixel of the
// border and takes its darkness (a 20 px DICT_6X6_250 marker in OpenCV's ChArUco
// photo was lost so), so there it runs from 1 to 2.5 image pixels out instead, never
// past one cell (the narrowest quiet zone printed).
struct Strip {
  int from = 0, to = 3;
};

Strip StripFor(double cell_px) {
  constexpr double kCells = 0.3, kFromPx = 1.0, kToPx = 2.5;
  if (kCells * cell_px >= kToPx) return Strip{};
  auto canonical = [&](double px) {
    return static_cast<int>(std::lround(std::min(1.0, px / cell_px) * kPxPerCell));
  };
  Strip s{canonical(kFromPx), canonical(kToPx)};
  s.from = std::min(s.from, kPxPerCell - 2);
  s.to = std::max(s.to, s.from + 2);
  return s;
}

double MeanOf(const cv::Mat& patch, cv::Rect r) {
  return cv::mean(patch(r & cv::Rect(0, 0, patch.cols, patch.rows)))[0];
}

double SidePx(const std::vector<cv::Point2f>& c) {
  double side = 0;
  for (int k = 0; k < 4; ++k) side += cv::norm(c[k] - c[(k + 1) % 4]) / 4;
  return side;
}

}  // namespace

bool HasMarkerBorder(const cv::Mat& gray, const std::vector<cv::Point2f>& corners,
                     int border_cells) {
  if (corners.size() != 4 || border_cells < 3) return false;
  const Strip strip = StripFor(std::max(SidePx(corners) / border_cells, 0.1));
  const int pad = strip.to + 1;
  int side = border_cells * kPxPerCell;
  float lo = static_cast<float>(pad), hi = static_cast<float>(pad + side);
  std::vector<cv::Point2f> square = {{lo, lo}, {hi, lo}, {hi, hi}, {lo, hi}};
  cv::Mat h = cv::getPerspectiveTransform(corners, square);
  cv::Mat patch;
  cv::warpPerspective(gray, patch, h, cv::Size(side + 2 * pad, side + 2 * pad),
                      cv::INTER_LINEAR, cv::BORDER_REPLICATE);

  // The middle half of each cell: clear of the blur at its edges.
  auto cell = [&](int row, int col) {
    return MeanOf(patch, cv::Rect(pad + col * kPxPerCell + kPxPerCell / 4,
                                  pad + row * kPxPerCell + kPxPerCell / 4, kPxPerCell / 2,
                                  kPxPerCell / 2));
  };
  std::vector<double> border, bits;
  for (int r = 0; r < border_cells; ++r) {
    for (int c = 0; c < border_cells; ++c) {
      bool ring = r == 0 || c == 0 || r == border_cells - 1 || c == border_cells - 1;
      (ring ? border : bits).push_back(cell(r, c));
    }
  }
  // The strip outside, one segment per cell along each side.
  std::vector<double> outside;
  const int depth = strip.to - strip.from, near = pad - strip.to;
  const int far = pad + side + strip.from;
  for (int k = 0; k < border_cells; ++k) {
    int along = pad + k * kPxPerCell + kPxPerCell / 4, len = kPxPerCell / 2;
    outside.push_back(MeanOf(patch, cv::Rect(along, near, len, depth)));
    outside.push_back(MeanOf(patch, cv::Rect(along, far, len, depth)));
    outside.push_back(MeanOf(patch, cv::Rect(near, along, depth, len)));
    outside.push_back(MeanOf(patch, cv::Rect(far, along, depth, len)));
  }
  std::sort(border.begin(), border.end());
  std::sort(outside.begin(), outside.end());
  double black = border[border.size() / 2];
  double bright_bits = bits.empty() ? 0 : *std::max_element(bits.begin(), bits.end());
  double white = std::max(bright_bits, outside[outside.size() * 3 / 4]);
  if (white - black < 10) return false;
  double mid = (black + white) / 2;
  // A border cell between two white bits of a small, blurred marker takes some of their
  // light: most border cells, not all, must stay dark.
  if (4 * (border.end() - std::lower_bound(border.begin(), border.end(), mid)) >
      static_cast<long>(border.size()))
    return false;
  // The surround need not be white (a marker printed with a narrow margin on a grey
  // part), but it is clearly lighter than the border.
  double lighter = black + 0.25 * (white - black);
  auto light = std::count_if(outside.begin(), outside.end(),
                             [&](double v) { return v > lighter; });
  return 4 * light >= 3 * static_cast<long>(outside.size());
}

}  // namespace luxpose::vision
