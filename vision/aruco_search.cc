#include "vision/aruco_search.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "vision/border_trace.h"

namespace luxpose::vision {
namespace {

using Params = cv::aruco::DetectorParameters;

struct Candidate {
  std::vector<cv::Point2f> corners;
  int perimeter = 0;  // points of its border
};

// OpenCV's polygon rules for one border: four convex corners, no side too short for
// its perimeter, no corner near the frame's border.
bool ToQuad(const std::vector<cv::Point>& border, const Params& p, cv::Size frame,
            std::vector<cv::Point>& quad) {
  const double n = static_cast<double>(border.size());
  cv::approxPolyDP(border, quad, n * p.polygonalApproxAccuracyRate, true);
  if (quad.size() != 4 || !cv::isContourConvex(quad)) return false;
  const int longest = std::max(frame.width, frame.height);
  double min_side_sq = static_cast<double>(longest) * longest;
  for (int j = 0; j < 4; ++j) {
    const double dx = quad[j].x - quad[(j + 1) % 4].x,
                 dy = quad[j].y - quad[(j + 1) % 4].y;
    min_side_sq = std::min(min_side_sq, dx * dx + dy * dy);
  }
  const double min_side = n * p.minCornerDistanceRate;
  if (min_side_sq < min_side * min_side) return false;
  const int d = p.minDistanceToBorder;
  for (const cv::Point& c : quad) {
    if (c.x < d || c.y < d || c.x > frame.width - 1 - d || c.y > frame.height - 1 - d)
      return false;
  }
  return true;
}

// The candidates of one threshold window, in findContours' order, corners clockwise.
std::vector<Candidate> QuadsAtWindow(const cv::Mat& gray, int window, const Params& p) {
  thread_local BorderTracer tracer;  // its buffer is kept for the thread's next frame
  cv::Mat binary = tracer.Binary(gray.size());
  cv::adaptiveThreshold(gray, binary, 1, cv::ADAPTIVE_THRESH_MEAN_C,
                        cv::THRESH_BINARY_INV, window | 1, p.adaptiveThreshConstant);
  const int longest = std::max(gray.cols, gray.rows);
  const auto min_points = static_cast<unsigned>(p.minMarkerPerimeterRate * longest);
  const auto max_points = static_cast<unsigned>(p.maxMarkerPerimeterRate * longest);
  std::vector<Candidate> out;
  std::vector<cv::Point> quad;
  tracer.Trace(min_points, max_points, [&](const std::vector<cv::Point>& border) {
    if (!ToQuad(border, p, gray.size(), quad)) return;
    Candidate c{{quad.begin(), quad.end()}, static_cast<int>(border.size())};
    auto& k = c.corners;
    const double cross = (double(k[1].x) - k[0].x) * (double(k[2].y) - k[0].y) -
                         (double(k[1].y) - k[0].y) * (double(k[2].x) - k[0].x);
    if (cross < 0.0) std::swap(k[1], k[3]);
    out.push_back(std::move(c));
  });
  std::reverse(out.begin(), out.end());  // findContours lists the last border first
  return out;
}

// Every window's candidates, window after window (each window on its own thread).
std::vector<Candidate> Candidates(const cv::Mat& gray, const Params& p) {
  const int windows = (p.adaptiveThreshWinSizeMax - p.adaptiveThreshWinSizeMin) /
                          p.adaptiveThreshWinSizeStep +
                      1;
  std::vector<std::vector<Candidate>> at(windows);
  cv::parallel_for_(cv::Range(0, windows), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i)
      at[i] = QuadsAtWindow(
          gray, p.adaptiveThreshWinSizeMin + i * p.adaptiveThreshWinSizeStep, p);
  });
  std::vector<Candidate> all;
  for (auto& one : at) std::move(one.begin(), one.end(), std::back_inserter(all));
  return all;
}

// Whether a and b are "too close": the mean squared distance of their corners, in one
// of the four pairings, under (shorter perimeter x rate)^2. No pairing comes under it
// when the centres are that far apart (the mean of squares is at least the square of
// the mean), which spares most pairs the four sums.
bool TooClose(const Candidate& a, const Candidate& b, const cv::Point2f& ca,
              const cv::Point2f& cb, double rate) {
  const double limit = std::min(a.perimeter, b.perimeter) * rate;
  const double dx = ca.x - cb.x, dy = ca.y - cb.y;
  if (dx * dx + dy * dy > (limit + 0.01) * (limit + 0.01))
    return false;  // 0.01: rounding
  for (int fc = 0; fc < 4; ++fc) {
    double dist_sq = 0;
    for (int c = 0; c < 4; ++c) {
      const cv::Point2f& p = a.corners[(c + fc) % 4];
      const cv::Point2f& q = b.corners[c];
      dist_sq += (p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y);
    }
    if (dist_sq / 4. < limit * limit) return true;
  }
  return false;
}

// OpenCV's grouping of candidates too close to each other (a pair joins the group one
// of them is in; groups never merge), each group reduced to its biggest by area, later
// ones winning ties.
std::vector<std::vector<cv::Point2f>> BiggestOfCloseGroups(
    const std::vector<Candidate>& in, double rate) {
  std::vector<cv::Point2f> centre(in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    const auto& k = in[i].corners;
    centre[i] = (k[0] + k[1] + k[2] + k[3]) * 0.25f;
  }
  std::vector<int> group(in.size(), -1);
  std::vector<std::vector<size_t>> groups;
  for (size_t i = 0; i < in.size(); ++i) {
    bool single = true;
    for (size_t j = i + 1; j < in.size(); ++j) {
      if (!TooClose(in[i], in[j], centre[i], centre[j], rate)) continue;
      single = false;
      if (group[i] < 0 && group[j] < 0) {
        group[i] = group[j] = static_cast<int>(groups.size());
        groups.push_back({i, j});
      } else if (group[i] >= 0 && group[j] < 0) {
        group[j] = group[i];
        groups[group[i]].push_back(j);
      } else if (group[j] >= 0 && group[i] < 0) {
        group[i] = group[j];
        groups[group[j]].push_back(i);
      }
    }
    if (single && group[i] < 0) {
      group[i] = static_cast<int>(groups.size());
      groups.push_back({i});
    }
  }
  std::vector<std::vector<cv::Point2f>> out;
  for (const auto& g : groups) {
    size_t bigger = g[0];
    double bigger_area = cv::contourArea(in[bigger].corners);
    for (size_t j = 1; j < g.size(); ++j) {
      const double area = cv::contourArea(in[g[j]].corners);
      if (area >= bigger_area) bigger = g[j], bigger_area = area;
    }
    out.push_back(in[bigger].corners);
  }
  return out;
}

// The candidate's cells through its perspective, 1 for white: OpenCV's _extractBits.
cv::Mat Bits(const cv::Mat& gray, const std::vector<cv::Point2f>& corners,
             int marker_size, const Params& p) {
  const int n = marker_size + 2 * p.markerBorderBits;
  const int cell = p.perspectiveRemovePixelPerCell;
  const int margin = static_cast<int>(p.perspectiveRemoveIgnoredMarginPerCell * cell);
  const float last = static_cast<float>(n * cell) - 1;
  const cv::Point2f square[4] = {{0, 0}, {last, 0}, {last, last}, {0, last}};
  cv::Mat warped;
  cv::warpPerspective(gray, warped, cv::getPerspectiveTransform(corners.data(), square),
                      cv::Size(n * cell, n * cell), cv::INTER_NEAREST);
  cv::Mat bits(n, n, CV_8UC1, cv::Scalar::all(0));
  cv::Mat mean, stddev;
  cv::meanStdDev(warped.colRange(cell / 2, warped.cols - cell / 2)
                     .rowRange(cell / 2, warped.rows - cell / 2),
                 mean, stddev);
  if (stddev.at<double>(0) < p.minOtsuStdDev) {  // one colour throughout
    bits.setTo(mean.at<double>(0) > 127 ? 1 : 0);
    return bits;
  }
  cv::threshold(warped, warped, 125, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      cv::Mat c = warped(cv::Rect(x * cell + margin, y * cell + margin, cell - 2 * margin,
                                  cell - 2 * margin));
      if (static_cast<size_t>(cv::countNonZero(c)) > c.total() / 2)
        bits.at<uchar>(y, x) = 1;
    }
  }
  return bits;
}

// White cells in the border: OpenCV's _getBorderErrors.
int BorderErrors(const cv::Mat& bits, int border) {
  const int n = bits.rows;
  int errors = 0;
  for (int y = 0; y < n; ++y) {
    for (int k = 0; k < border; ++k)
      errors += (bits.at<uchar>(y, k) != 0) + (bits.at<uchar>(y, n - 1 - k) != 0);
  }
  for (int x = border; x < n - border; ++x) {
    for (int k = 0; k < border; ++k)
      errors += (bits.at<uchar>(k, x) != 0) + (bits.at<uchar>(n - 1 - k, x) != 0);
  }
  return errors;
}

// The id and rotation of a candidate, or none: OpenCV's _identifyOneCandidate.
bool Identify(const cv::Mat& gray, const std::vector<cv::Point2f>& corners,
              const cv::aruco::Dictionary& d, const Params& p, int& id, int& rotation) {
  const int b = p.markerBorderBits;
  cv::Mat bits = Bits(gray, corners, d.markerSize, p);
  const int allowed =
      static_cast<int>(d.markerSize * d.markerSize * p.maxErroneousBitsInBorderRate);
  if (BorderErrors(bits, b) > allowed) return false;
  cv::Mat inner = bits.rowRange(b, bits.rows - b).colRange(b, bits.cols - b);
  return d.identify(inner, id, rotation, p.errorCorrectionRate);
}

}  // namespace

ArucoFound SearchAruco(const cv::Mat& gray, const cv::aruco::Dictionary& dictionary,
                       const cv::aruco::DetectorParameters& params) {
  CV_Assert(gray.type() == CV_8UC1 && !gray.empty());
  std::vector<std::vector<cv::Point2f>> candidates =
      BiggestOfCloseGroups(Candidates(gray, params), params.minMarkerDistanceRate);
  const int n = static_cast<int>(candidates.size());
  std::vector<int> ids(n, -1), rotations(n, 0);
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      int id = -1;
      if (Identify(gray, candidates[i], dictionary, params, id, rotations[i]))
        ids[i] = id;
    }
  });
  ArucoFound out;
  for (int i = 0; i < n; ++i) {
    auto& c = candidates[i];
    if (ids[i] < 0) {
      out.rejected.push_back(std::move(c));
      continue;
    }
    std::rotate(c.begin(), c.begin() + 4 - rotations[i], c.end());
    out.corners.push_back(std::move(c));
    out.ids.push_back(ids[i]);
  }
  return out;
}

}  // namespace luxpose::vision
