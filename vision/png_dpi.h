// PNG files that carry their print resolution: a pHYs chunk (pixels per metre), which
// viewers and printers read to print the image at its true size instead of assuming
// 72 or 96 dpi.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "common/status.h"

namespace luxpose::vision {

// `image` (8-bit) as PNG bytes at `dpi`: OpenCV's encoding with a pHYs chunk inserted
// after IHDR. INTERNAL when OpenCV cannot encode it.
Result<std::string> EncodePngWithDpi(const cv::Mat& image, double dpi);

// The resolution a PNG's pHYs chunk gives, in dpi; 0 when it has none.
double PngDpi(const std::string& png);

}  // namespace luxpose::vision
