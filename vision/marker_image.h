// The printable image of one marker: what an operator prints and the rig renders.
#pragma once

#include <opencv2/core.hpp>

#include "common/status.h"
#include "vision/dictionary.h"

namespace luxpose::vision {

// Marker `id` of `dictionary` as an 8-bit image of dictionary.total_cells cells of
// `px_per_cell` pixels each way (black 0, white 255). ArUco markers end at their black
// border; AprilTags include the white ring libapriltag draws around theirs. No quiet
// zone beyond that. INVALID_ARGUMENT for an id outside the dictionary.
Result<cv::Mat> DrawMarkerImage(const Dictionary& dictionary, int id, int px_per_cell);

}  // namespace luxpose::vision
