// ArucoSearch: OpenCV 4.6's cv::aruco::detectMarkers, step for step, at less cost.
//
// The same steps in the same order give the same markers, corners and rejected
// candidates: for each adaptive threshold window (in parallel), the borders of the
// thresholded frame, the convex quadrilaterals among them (OpenCV's perimeter,
// polygon, corner distance and frame border rules), corners turned clockwise, groups of
// candidates too close to each other reduced to their biggest, and each candidate's bits
// read through its perspective and looked up in the dictionary (in parallel). What
// differs is only how the borders are found: BorderTracer follows each one in a reused
// buffer and hands out only those long enough to be a marker, where findContours
// stores and copies the tens of thousands a noisy frame has (see border_trace.h).
//
// For the parameters MarkerDetector uses: no corner refinement (its own follows), no
// ArUco3 pyramid, no inverted markers; other values of those three are not supported.
// OpenCV's thread count applies, as it does to detectMarkers. Safe from many threads;
// each thread that searched keeps one buffer the size of the largest frame it searched
// (2 MB at 1080p, 8 MB at 2160p), so no frame allocates one.
#pragma once

#include <opencv2/aruco.hpp>
#include <vector>

namespace luxpose::vision {

struct ArucoFound {
  std::vector<std::vector<cv::Point2f>> corners;  // clockwise, the marker's first first
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> rejected;  // candidates the dictionary refused
};

// What detectMarkers(gray, dictionary, corners, ids, params, rejected) returns, in its
// order. `gray` is CV_8UC1.
ArucoFound SearchAruco(const cv::Mat& gray, const cv::aruco::Dictionary& dictionary,
                       const cv::aruco::DetectorParameters& params);

}  // namespace luxpose::vision
