#include "vision/border_check.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace luxpose::vision {
namespace {

constexpr int kPxPerCell = 10;
constexpr int kPadPx = 4;  // the strip outside: 1 to 3.5 px of 10 per cell

double MeanOf(const cv::Mat& patch, cv::Rect r) {
  return cv::mean(patch(r & cv::Rect(0, 0, patch.cols, patch.rows)))[0];
}

}  // namespace

bool HasMarkerBorder(const cv::Mat& gray, const std::vector<cv::Point2f>& corners,
                     int border_cells) {
  if (corners.size() != 4 || border_cells < 3) return false;
  int side = border_cells * kPxPerCell;
  float lo = kPadPx, hi = static_cast<float>(kPadPx + side);
  std::vector<cv::Point2f> square = {{lo, lo}, {hi, lo}, {hi, hi}, {lo, hi}};
  cv::Mat h = cv::getPerspectiveTransform(corners, square);
  cv::Mat patch;
  cv::warpPerspective(gray, patch, h, cv::Size(side + 2 * kPadPx, side + 2 * kPadPx),
                      cv::INTER_LINEAR, cv::BORDER_REPLICATE);

  // The middle half of each cell: clear of the blur at its edges.
  auto cell = [&](int row, int col) {
    return MeanOf(patch, cv::Rect(kPadPx + col * kPxPerCell + kPxPerCell / 4,
                                  kPadPx + row * kPxPerCell + kPxPerCell / 4,
                                  kPxPerCell / 2, kPxPerCell / 2));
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
  for (int k = 0; k < border_cells; ++k) {
    int along = kPadPx + k * kPxPerCell + kPxPerCell / 4, len = kPxPerCell / 2;
    outside.push_back(MeanOf(patch, cv::Rect(along, 1, len, kPadPx - 1)));
    outside.push_back(MeanOf(patch, cv::Rect(along, kPadPx + side, len, kPadPx - 1)));
    outside.push_back(MeanOf(patch, cv::Rect(1, along, kPadPx - 1, len)));
    outside.push_back(MeanOf(patch, cv::Rect(kPadPx + side, along, kPadPx - 1, len)));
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
