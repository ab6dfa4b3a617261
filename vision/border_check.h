// Whether a decoded quad is a printed marker: a black border ring, lighter just outside
// it. OpenCV's aruco accepts a candidate whose border bits are up to 35% wrong and never
// looks outside the border, so texture in a natural photo (a starfield, a tiled wall)
// decodes as a 4x4 marker now and then; this check sees that the surround is as dark as
// the border there.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace luxpose::vision {

// `corners`: the quad's outer corners in ArUco's order, in an 8-bit gray frame;
// `border_cells`: cells across the quad, border included (6 for a 4x4 marker). True
// when at least three quarters of the border cells are darker than the midpoint between
// the border and the light level (the brighter of the bits and the surround), and at
// least three quarters of a
// thin strip just outside the quad (0.1 to 0.35 cell out) is lighter than the border by
// a quarter of that contrast.
bool HasMarkerBorder(const cv::Mat& gray, const std::vector<cv::Point2f>& corners,
                     int border_cells);

}  // namespace luxpose::vision
