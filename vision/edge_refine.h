// Corners of a marker's square refined from its four edges: each edge is located to
// subpixel accuracy at many points along its length (the strongest intensity step
// across it), a line is fitted through them, and the corners are where adjacent lines
// meet. Unlike a corner window, which sees only the few pixels around a corner (and
// there also the marker's first bits), an edge fit uses the whole side; a blur that
// spreads the edge symmetrically does not move it.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace luxpose::vision {

// Refines `corners` (4, in order around the square) in an 8-bit gray frame in place.
// `reach_px`: how far across each edge to search, less than the marker's border width.
// Leaves the corners as they were when an edge cannot be found (fewer than half its
// samples show a step), and returns false then.
bool RefineCornersFromEdges(const cv::Mat& gray, std::vector<cv::Point2f>& corners,
                            double reach_px);

}  // namespace luxpose::vision
